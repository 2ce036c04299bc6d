#include "core/math/growth_fit.hpp"

#include <cmath>
#include <stdexcept>

namespace ddmr::core {

namespace {
GrowthFit least_squares(const std::vector<double>& x, const std::vector<double>& y) {
  GrowthFit f;
  const std::size_t n = x.size();
  f.points = static_cast<int>(n);
  if (n < 3) return f;
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < n; ++i) {
    sx += x[i];
    sy += y[i];
    sxx += x[i] * x[i];
    sxy += x[i] * y[i];
  }
  const double dn = static_cast<double>(n);
  const double denom = dn * sxx - sx * sx;
  if (!(denom > 0.0)) return f;
  f.rate = (dn * sxy - sx * sy) / denom;
  const double intercept = (sy - f.rate * sx) / dn;
  double ss = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double r = y[i] - (intercept + f.rate * x[i]);
    ss += r * r;
  }
  f.residual = std::sqrt(ss / dn);
  f.t_first = x.front();
  f.t_last = x.back();
  f.ok = true;
  return f;
}
}  // namespace

GrowthFit fit_growth_rate(const std::vector<double>& t, const std::vector<double>& e, double t_start,
                          double floor) {
  if (t.size() != e.size()) throw std::invalid_argument("fit_growth_rate: t and e differ in length");
  std::vector<double> peak_t, peak_log, all_t, all_log;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const double a = std::abs(e[i]);
    if (t[i] < t_start || !(a >= floor) || !std::isfinite(a)) continue;
    all_t.push_back(t[i]);
    all_log.push_back(std::log(a));
    if (i > 0 && i + 1 < t.size() && a > std::abs(e[i - 1]) && a >= std::abs(e[i + 1])) {
      peak_t.push_back(t[i]);
      peak_log.push_back(std::log(a));
    }
  }
  // An oscillating mode has a maximum every half period; a monotone one only at the ends.
  if (peak_t.size() >= 3) return least_squares(peak_t, peak_log);
  return least_squares(all_t, all_log);
}

}  // namespace ddmr::core
