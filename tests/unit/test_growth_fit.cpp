#include <gtest/gtest.h>

#include <cmath>

#include "core/math/growth_fit.hpp"

namespace ddmr::core {
namespace {

std::vector<double> times(double end, double dt) {
  std::vector<double> t;
  for (double s = 0; s <= end; s += dt) t.push_back(s);
  return t;
}

TEST(GrowthFit, finds_the_rate_of_a_growing_oscillation_from_its_envelope) {
  const auto t = times(30.0, 1e-3);
  std::vector<double> e;
  for (double s : t) e.push_back(0.01 * std::exp(0.1215 * s) * std::cos(3.1 * s + 0.4));
  const GrowthFit f = fit_growth_rate(t, e, 2.0, 1e-9);
  ASSERT_TRUE(f.ok);
  EXPECT_NEAR(f.rate, 0.1215, 1e-4);
  EXPECT_GT(f.points, 10);
}

TEST(GrowthFit, finds_the_rate_of_a_monotone_decay_and_stops_at_the_floor) {
  const auto t = times(30.0, 1e-3);
  std::vector<double> e;
  for (double s : t) e.push_back(-0.01 * std::exp(-1.4266 * s) + 1e-12 * std::sin(1000.0 * s));
  const GrowthFit f = fit_growth_rate(t, e, 1.0, 1e-9);
  ASSERT_TRUE(f.ok);
  EXPECT_NEAR(f.rate, -1.4266, 1e-3);
  EXPECT_LT(f.t_last, 12.0);  // below 1e-9 from about t = 11.3 s on
}

TEST(GrowthFit, reports_failure_when_nothing_is_above_the_floor) {
  const auto t = times(1.0, 1e-3);
  const std::vector<double> e(t.size(), 1e-12);
  EXPECT_FALSE(fit_growth_rate(t, e, 0.0, 1e-9).ok);
}

}  // namespace
}  // namespace ddmr::core
