// The model-based uplink hold at the operator must stand a sample it should never have
// been given: one stamped before the run began (the screens reject those; the rebuild
// must not index its ring with them all the same). Once that sample is tau and a loop
// delay in the past, the operator commands as if it had never come.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/config/scenario_yaml.hpp"
#include "core/nodes/stations.hpp"

namespace ddmr::core {
namespace {

constexpr TimeNs kMs = 1'000'000;

Scenario model_holds() {
  Scenario s = load_scenario(DDMR_SOURCE_DIR "/deploy/scenarios/paper.yaml");
  s.links.tau_up = 0.295;
  s.links.tau_down = 0.005;
  s.schemes.loopback_hold = LoopbackHold::kModel;
  s.schemes.downlink_hold = DownlinkHold::kModel;
  s.schemes.uplink_hold = UplinkHold::kModel;
  s.validate();
  return s;
}

// A heading sample per ms, off the resting heading by a slow ramp, so the rebuild has
// something to follow.
HeadingSample ramp(TimeNs stamp) {
  const double t = to_seconds(stamp);
  return HeadingSample{1.0 + 0.1 * t, 0.1, 0.0};
}

// What the rebuilds index their rings by: the grid point at or before t, also for t < 0.
TEST(FloorToGrid, rounds_down_on_both_sides_of_zero) {
  EXPECT_EQ(floor_to_grid(250, 100), 200);
  EXPECT_EQ(floor_to_grid(200, 100), 200);
  EXPECT_EQ(floor_to_grid(0, 100), 0);
  EXPECT_EQ(floor_to_grid(-1, 100), -100);
  EXPECT_EQ(floor_to_grid(-100, 100), -100);
  EXPECT_EQ(floor_to_grid(-150, 100), -200);
}

TEST(UplinkRebuild, a_sample_stamped_before_the_run_is_forgotten_once_it_is_a_loop_delay_old) {
  const Scenario s = model_holds();
  OperatorStation clean(s), given_one(s);
  given_one.receive_heading(-20 * kMs, HeadingSample{1.7, 0.0, 0.0});  // a forgery, far off
  const TimeNs end = 1'500 * kMs;
  double worst_late = 0.0, worst_early = 0.0;
  for (TimeNs t = 0; t < end; t += clean.period()) {
    clean.receive_heading(t, ramp(t));
    given_one.receive_heading(t, ramp(t));
    const double a = clean.tick(t).command.w2_tilde;
    const double b = given_one.tick(t).command.w2_tilde;
    ASSERT_TRUE(std::isfinite(b)) << "at t = " << to_seconds(t) << " s";
    // The forgery is the newest sample until the first genuine one is due (tau_up); its
    // trajectory feeds the rebuilt w2 a loop delay tau later, and that trajectory is
    // itself the uplink heading tau_up after that: gone by 0.3 + 0.3 + 0.3 s.
    double& worst = t < 900 * kMs ? worst_early : worst_late;
    worst = std::max(worst, std::abs(a - b));
  }
  EXPECT_GT(worst_early, 1e-3) << "the forged sample was never used: the test tests nothing";
  EXPECT_LT(worst_late, 1e-12);
}

}  // namespace
}  // namespace ddmr::core
