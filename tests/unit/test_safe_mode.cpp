// The robot's safe mode (pure): the stop ramp, the held heading, and bumpless switching
// both ways.
#include <gtest/gtest.h>

#include <cmath>

#include "core/base/config_error.hpp"
#include "core/safety/safe_mode.hpp"

namespace ddmr::core {
namespace {

constexpr TimeNs kH = 100'000;  // inner period [ns]
constexpr TimeNs kMs = 1'000'000;

HeadingLayerGains paper_layer2() { return derive_gains(DesignParams{}).layer2; }

TEST(HoldGains, place_the_stop_heading_loop_at_a_double_pole_p_and_lambda12_minus_2p) {
  const HeadingLayerGains g = paper_layer2();
  SafetyParams p;
  p.heading_hold_rate = 2.0;
  const HoldGains h = hold_gains(p, g);
  // s^3 + lambda12 s^2 + lambda02 (1 + r1) s + lambda02 r0 at s = -p: double root.
  const auto poly = [&](double s) { return s * s * s + g.lambda12 * s * s + g.lambda02 * (1 + h.r1) * s + g.lambda02 * h.r0; };
  const auto slope = [&](double s) { return 3 * s * s + 2 * g.lambda12 * s + g.lambda02 * (1 + h.r1); };
  EXPECT_NEAR(poly(-2.0), 0.0, 1e-9 * g.lambda02);
  EXPECT_NEAR(slope(-2.0), 0.0, 1e-9 * g.lambda02);
  EXPECT_NEAR(poly(-(g.lambda12 - 4.0)), 0.0, 1e-6 * g.lambda02 * g.lambda12);
}

TEST(HoldGains, a_rate_beyond_half_lambda12_is_refused_with_the_bound) {
  const HeadingLayerGains g = paper_layer2();
  SafetyParams p;
  p.heading_hold_rate = g.lambda12;
  try {
    hold_gains(p, g);
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), "safety.heading_hold_rate");
    EXPECT_NE(std::string(e.what()).find("lambda12 / 2"), std::string::npos) << e.what();
  }
}

TEST(SafetyParams, each_rule_names_its_field) {
  const auto field_of = [](SafetyParams p) {
    try {
      p.validate();
    } catch (const ConfigError& e) {
      return e.field();
    }
    return std::string("(none)");
  };
  SafetyParams p;
  EXPECT_EQ(field_of(p), "(none)");
  p.stop_deceleration = 0.0;
  EXPECT_EQ(field_of(p), "stop_deceleration");
  p = SafetyParams{};
  p.reengage_time = -1.0;
  EXPECT_EQ(field_of(p), "reengage_time");
  p = SafetyParams{};
  p.heading_hold_rate = NAN;
  EXPECT_EQ(field_of(p), "heading_hold_rate");
  p = SafetyParams{};
  p.watchdog.grace = 0.0;
  EXPECT_EQ(field_of(p), "watchdog.grace");
}

// A robot driving at 0.5 m/s, heading 1 rad, whose inputs go late at t = 1 s.
struct Drive {
  SafeMode mode{SafetyParams{}, paper_layer2()};
  double phi = 1.0;
  SafeMode::Output step(TimeNs t, bool late, double w1 = 0.5, double w2 = 0.0) {
    const Lateness l{late ? t - kMs * 1000 : 0, 0, 0};
    return mode.step(t, SafeMode::Inputs{w1, w2, 0.5, phi, 0.0, l});
  }
};

TEST(SafeMode, stops_with_a_ramp_of_w1_and_without_a_jump_of_w2) {
  Drive d;
  TimeNs t = 0;
  SafeMode::Output last{};
  for (; t < 1000 * kMs; t += kH) last = d.step(t, false, 0.5, 0.3);
  EXPECT_EQ(d.mode.mode(), RobotMode::kClosedLoop);
  EXPECT_DOUBLE_EQ(last.w2, 0.3);
  // Late: grace after 50 ms (the closed-loop law goes on), the stop 200 ms later.
  bool stopping_seen = false;
  double previous_w1 = 0.5, previous_w2 = 0.3;
  for (; t < 3000 * kMs; t += kH) {
    const SafeMode::Output o = d.step(t, true, 0.5, 0.3);
    if (o.transition && o.transition->to == RobotMode::kStopping) {
      stopping_seen = true;
      EXPECT_LE(std::abs(t - 1250 * kMs), 2 * kH) << t;
    }
    // Decelerating at 1 m/s^2: w1 moves by at most 1e-4 m/s per 100 us step, w2 holds on.
    EXPECT_LE(std::abs(o.w1 - previous_w1), 1.0 * 1e-4 + 1e-12) << t;
    EXPECT_LE(std::abs(o.w2 - previous_w2), 1e-12) << t;  // phi does not move in this test
    previous_w1 = o.w1;
    previous_w2 = o.w2;
  }
  EXPECT_TRUE(stopping_seen);
  EXPECT_EQ(d.mode.mode(), RobotMode::kStopped);  // 0.5 m/s at 1 m/s^2: stopped after 0.5 s
  EXPECT_EQ(previous_w1, 0.0);
}

TEST(SafeMode, the_held_heading_law_pulls_back_towards_the_heading_of_the_stop) {
  Drive d;
  TimeNs t = 0;
  for (; t < 1000 * kMs; t += kH) d.step(t, false, 0.5, 0.0);
  for (; t < 1300 * kMs; t += kH) d.step(t, true);  // now stopping, holding phi = 1
  const HoldGains h = hold_gains(SafetyParams{}, paper_layer2());
  d.phi = 1.1;  // pushed away
  const SafeMode::Output o = d.step(t, true);
  EXPECT_NEAR(o.w2, -h.r0 * 0.1, 1e-12);  // w2 = held - r0 phi with held = r0 * 1
}

TEST(SafeMode, re_engages_without_a_jump_and_hands_over_to_the_closed_loop_within_five_time_constants) {
  Drive d;
  TimeNs t = 0;
  for (; t < 1000 * kMs; t += kH) d.step(t, false, 0.5, 0.0);
  for (; t < 2000 * kMs; t += kH) d.step(t, true);
  ASSERT_EQ(d.mode.mode(), RobotMode::kStopped);
  // On time again, with closed-loop inputs far from the safe ones (w1 0.8, w2 0.4).
  SafeMode::Output o{};
  double previous_w1 = 0.0, previous_w2 = 0.0;
  TimeNs engaged = 0;
  for (; t < 4000 * kMs; t += kH) {
    o = d.step(t, false, 0.8, 0.4);
    if (o.transition) {
      EXPECT_EQ(o.transition->to, RobotMode::kClosedLoop);
      engaged = t;
      EXPECT_NEAR(o.w1, previous_w1, 1e-12);  // continuous at the switch
      EXPECT_NEAR(o.w2, previous_w2, 1e-12);
    }
    if (engaged > 0) {
      // Then at most (difference) * h / reengage_time per step.
      EXPECT_LE(std::abs(o.w1 - previous_w1), 0.8 * 1e-4 / 0.2 + 1e-12);
      EXPECT_LE(std::abs(o.w2 - previous_w2), 0.4 * 1e-4 / 0.2 + 1e-12);
    }
    if (engaged > 0 && t >= engaged + 1000 * kMs) break;
    previous_w1 = o.w1;
    previous_w2 = o.w2;
  }
  ASSERT_GT(engaged, 0);
  EXPECT_LE(std::abs(engaged - 2200 * kMs), 2 * kH) << engaged;  // 200 ms on time
  EXPECT_NEAR(o.w1, 0.8, 1.001 * 0.8 * std::exp(-5.0));  // after five time constants
  EXPECT_NEAR(o.w2, 0.4, 1.001 * 0.4 * std::exp(-5.0));
}

TEST(SafeMode, a_joining_robot_stops_from_its_own_speed) {
  SafeMode m(SafetyParams{}, paper_layer2(), RobotMode::kStopping, 5000 * kMs);
  const Lateness none_yet{kNoSampleSinceJoining, 0, 0};
  const SafeMode::Output o = m.step(5000 * kMs, SafeMode::Inputs{0.9, 7.0, 0.5, 1.0, 0.0, none_yet});
  EXPECT_NEAR(o.w1, 0.5, 1e-4 + 1e-12);  // from the measured 0.5 m/s, not the received 0.9
  EXPECT_NEAR(o.w2, 0.0, 1e-12);         // at rest: holds the heading it has
}

}  // namespace
}  // namespace ddmr::core
