// Exact matching at the rates real links use: the fourth-order holds against the bounds
// 1e-5 rad at 250 Hz and 1e-4 rad at 100 Hz (sensor and operator at the same rate), and
// no worse than the second-order holds at 1 kHz.
#include <gtest/gtest.h>

#include <string>

#include "closed_loop_runs.hpp"

namespace ddmr::core {
namespace {

using testing_runs::paper;

// max |y2 - y_m| of the paper scenario with heading samples and commands at `rate` [Hz]
// and both holds of `order`; `loss`: Bernoulli loss on each of the three links.
double max_error(double rate, HoldOrder order, double loss = 0.0) {
  Scenario s = paper();
  s.rates.sensor = s.rates.outer = s.rates.record = rate;
  s.schemes.heading_hold = s.schemes.command_hold = order;
  for (ImpairmentParams* link : {&s.links.uplink, &s.links.loopback, &s.links.downlink}) {
    if (loss > 0.0) {
      link->loss_model = LossModel::kBernoulli;
      link->loss = loss;
    }
  }
  s.validate();
  return simulate(s).max_abs_err_y2;
}

struct RateBound {
  double rate;   // [Hz]
  double bound;  // [rad]
};

class FourthOrderHolds : public ::testing::TestWithParam<RateBound> {};

TEST_P(FourthOrderHolds, keep_the_heading_within_the_bound_at_this_rate) {
  const RateBound c = GetParam();
  const double fourth = max_error(c.rate, HoldOrder::kFourth);
  EXPECT_LE(fourth, c.bound) << c.rate << " Hz";
  // And they are what makes it: the second-order holds miss it (at these rates).
  EXPECT_GT(max_error(c.rate, HoldOrder::kSecond), 2.0 * fourth) << c.rate << " Hz";
}

INSTANTIATE_TEST_SUITE_P(Rates, FourthOrderHolds,
                         ::testing::Values(RateBound{250.0, 1e-5}, RateBound{100.0, 1e-4}),
                         [](const ::testing::TestParamInfo<RateBound>& p) {
                           return "at_" + std::to_string(static_cast<int>(p.param.rate)) + "_hz";
                         });

TEST(FourthOrderHolds, are_no_worse_than_the_second_order_ones_at_1_khz) {
  EXPECT_LE(max_error(1000.0, HoldOrder::kFourth), max_error(1000.0, HoldOrder::kSecond));
}

TEST(FourthOrderHolds, keep_the_250_hz_bound_with_10_percent_loss_on_each_link) {
  EXPECT_LE(max_error(250.0, HoldOrder::kFourth, 0.1), 1e-5);
}

}  // namespace
}  // namespace ddmr::core
