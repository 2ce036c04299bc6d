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
double max_error(double rate, HoldOrder order, double loss = 0.0,
                 LoopbackHold loopback = LoopbackHold::kHeadingHold, bool loopback_loss_only = false) {
  Scenario s = paper();
  s.rates.sensor = s.rates.outer = s.rates.record = rate;
  s.schemes.heading_hold = s.schemes.command_hold = order;
  s.schemes.loopback_hold = loopback;
  for (ImpairmentParams* link : {&s.links.uplink, &s.links.loopback, &s.links.downlink}) {
    if (loss > 0.0 && (!loopback_loss_only || link == &s.links.loopback)) {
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

// The model-based loop-back (schemes.loopback_hold: model): the robot moves the newest
// loop-back sample forward with its own w2, so a lost loop-back sample costs nothing,
// where the polynomial hold loses the 100 Hz bound tenfold.
TEST(ModelLoopback, makes_loop_back_loss_cost_nothing_at_100_hz) {
  const double exact = max_error(100.0, HoldOrder::kFourth, 0.0, LoopbackHold::kModel);
  const double lossy = max_error(100.0, HoldOrder::kFourth, 0.1, LoopbackHold::kModel, true);
  EXPECT_LE(exact, 3e-5);
  EXPECT_LE(lossy, 1.2 * exact);
  EXPECT_GT(max_error(100.0, HoldOrder::kFourth, 0.1, LoopbackHold::kHeadingHold, true), 1e-3);
}

// The model-based holds on all three links (schemes.loopback_hold, downlink_hold and
// uplink_hold: model): each consumer moves the newest sample forward through what it knows
// of the loop, so neither the rate nor loss on any link costs anything beyond the robot's
// own discretisation (about 1.5e-6 rad, the 1 kHz figure).
enum class Lossy { kNone, kUplink, kLoopback, kDownlink, kAll };

double model_holds_error(double rate, Lossy lossy, double loss = 0.1) {
  Scenario s = paper();
  s.rates.sensor = s.rates.outer = s.rates.record = rate;
  s.schemes.loopback_hold = LoopbackHold::kModel;
  s.schemes.downlink_hold = DownlinkHold::kModel;
  s.schemes.uplink_hold = UplinkHold::kModel;
  const std::pair<ImpairmentParams*, Lossy> links[] = {
      {&s.links.uplink, Lossy::kUplink}, {&s.links.loopback, Lossy::kLoopback}, {&s.links.downlink, Lossy::kDownlink}};
  for (const auto& [link, which] : links) {
    if (lossy == Lossy::kAll || lossy == which) {
      link->loss_model = LossModel::kBernoulli;
      link->loss = loss;
    }
  }
  s.validate();
  return simulate(s).max_abs_err_y2;
}

// The bound achieved at every rate, with a margin of two over the measured 1.5e-6 rad
// (the targets, 1e-5 at 250 Hz and 1e-4 at 100 Hz, are far looser).
constexpr double kModelHoldsBound = 3e-6;

class ModelHolds : public ::testing::TestWithParam<double> {};

TEST_P(ModelHolds, keep_the_heading_within_the_bound_without_loss_and_with_10_percent_loss_on_each_link) {
  const double rate = GetParam();
  for (const Lossy lossy : {Lossy::kNone, Lossy::kUplink, Lossy::kLoopback, Lossy::kDownlink, Lossy::kAll}) {
    EXPECT_LE(model_holds_error(rate, lossy), kModelHoldsBound) << rate << " Hz, lossy link " << static_cast<int>(lossy);
  }
}

INSTANTIATE_TEST_SUITE_P(Rates, ModelHolds, ::testing::Values(50.0, 100.0, 250.0, 500.0, 1000.0),
                         [](const ::testing::TestParamInfo<double>& p) {
                           return "at_" + std::to_string(static_cast<int>(p.param)) + "_hz";
                         });

TEST(ModelHolds, are_what_makes_it_the_polynomial_holds_miss_the_bound_with_loss) {
  // At 100 Hz with 10 % loss on each link the fourth-order holds with the model loop-back
  // reach 3.3e-4 rad, and the model loop-back and downlink without the model uplink
  // still lose 1e-4 to uplink loss alone.
  EXPECT_GT(max_error(100.0, HoldOrder::kFourth, 0.1, LoopbackHold::kModel), 1e-4);
  Scenario s = paper();
  s.rates.sensor = s.rates.outer = s.rates.record = 100.0;
  s.schemes.heading_hold = s.schemes.command_hold = HoldOrder::kFourth;
  s.schemes.loopback_hold = LoopbackHold::kModel;
  s.schemes.downlink_hold = DownlinkHold::kModel;
  s.links.uplink.loss_model = LossModel::kBernoulli;
  s.links.uplink.loss = 0.1;
  s.validate();
  EXPECT_GT(simulate(s).max_abs_err_y2, 3e-5);
}

TEST(ModelHolds, hold_with_30_percent_loss_on_each_link_at_100_hz) {
  EXPECT_LE(model_holds_error(100.0, Lossy::kAll, 0.3), kModelHoldsBound);
}

// A burst of lost or late commands across the step of r (a stalled operator or netem in
// real time): the commands before it announced the step, as far ahead as the robot may
// rebuild from them, so the burst costs nothing while the watchdog stays in closed loop
// (overdue after 50 ms). Announcing only four periods ahead cost 0.048 rad at 30 ms.
TEST(ModelHolds, bridge_a_downlink_outage_across_the_step_of_r_at_250_hz) {
  for (const double outage : {0.03, 0.038}) {  // the newest command then ages to 46 ms
    Scenario s = paper();
    s.rates.sensor = s.rates.outer = s.rates.record = 250.0;
    s.links.tau_up = 0.296;
    s.links.tau_down = 0.004;
    s.schemes.loopback_hold = LoopbackHold::kModel;
    s.schemes.downlink_hold = DownlinkHold::kModel;
    s.schemes.uplink_hold = UplinkHold::kModel;
    s.links.downlink.episodes = {LinkEpisode{LinkEpisode::Kind::kOutage, 0.48, outage, 0.0}};
    s.validate();
    const SimulationSummary r = simulate(s);
    EXPECT_EQ(r.mode_changes, 0) << outage << " s";
    EXPECT_LE(r.max_abs_err_y2, kModelHoldsBound) << outage << " s outage";
  }
}

// The goal's third part: at 1 kHz the three model holds are no worse than the default
// schemes (1.5e-6 against 2.2e-6 rad).
TEST(ModelHolds, are_no_worse_than_the_default_schemes_at_1_khz) {
  Scenario s = paper();
  s.validate();
  EXPECT_LE(model_holds_error(1000.0, Lossy::kNone), simulate(s).max_abs_err_y2);
}

TEST(ModelLoopback, is_no_worse_than_the_polynomial_hold_at_1_khz) {
  EXPECT_LE(max_error(1000.0, HoldOrder::kSecond, 0.0, LoopbackHold::kModel),
            max_error(1000.0, HoldOrder::kSecond, 0.0, LoopbackHold::kHeadingHold));
}

}  // namespace
}  // namespace ddmr::core
