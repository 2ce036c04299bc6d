#pragma once
// The exponential rate of a decaying or growing error signal e(t) ~ A exp(alpha t)
// (possibly oscillating): a least-squares line through log|e| at the local maxima of
// |e| (its envelope), or through every point when |e| has no interior maxima
// (a real, monotone mode).
#include <vector>

namespace ddmr::core {

struct GrowthFit {
  bool ok = false;      // false when too few usable points
  double rate = 0.0;    // alpha [1/s]
  int points = 0;       // points used by the fit
  double t_first = 0.0; // [s] span of the points used
  double t_last = 0.0;
  double residual = 0.0;  // rms of the log residuals
};

// Uses samples with t >= t_start and |e| >= floor (below it round-off or the loop's
// discretisation error, not the mode, dominates).
GrowthFit fit_growth_rate(const std::vector<double>& t, const std::vector<double>& e, double t_start,
                          double floor);

}  // namespace ddmr::core
