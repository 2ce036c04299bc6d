// The robot's watchdog: closed loop -> grace -> stopping -> stopped, and back when the
// inputs are on time again.
#include <gtest/gtest.h>

#include "core/base/config_error.hpp"
#include "core/safety/watchdog.hpp"

namespace ddmr::core {
namespace {

constexpr TimeNs kMs = 1'000'000;
constexpr TimeNs kTau = 300 * kMs;

// The loop-back heading's newest sample is stamped `heading` (hold tau), the newest
// command `command` (hold 0); the operator's uplink is on time.
Lateness late_by(TimeNs now, std::optional<TimeNs> heading, std::optional<TimeNs> command) {
  return Lateness{lateness(now, heading, kTau), lateness(now, command, 0), 0};
}

TEST(Lateness, is_the_time_past_the_due_instant_of_the_newest_sample) {
  EXPECT_EQ(lateness(1'000 * kMs, 700 * kMs, kTau), 0);
  EXPECT_EQ(lateness(1'001 * kMs, 700 * kMs, kTau), kMs);
  EXPECT_EQ(lateness(100 * kMs, std::nullopt, kTau), -200 * kMs);  // the first is due at tau
}

TEST(Watchdog, stays_in_closed_loop_while_samples_come_due_in_time) {
  Watchdog w(WatchdogParams{});
  for (TimeNs now = 0; now < 2'000 * kMs; now += kMs) {
    EXPECT_FALSE(w.update(now, late_by(now, now - kTau, now), false).has_value()) << now;
  }
  EXPECT_EQ(w.mode(), RobotMode::kClosedLoop);
}

TEST(Watchdog, before_the_first_sample_is_due_nothing_is_overdue) {
  Watchdog w(WatchdogParams{});
  const TimeNs at_bound = kTau + 50 * kMs;
  EXPECT_FALSE(w.update(at_bound, late_by(at_bound, std::nullopt, at_bound), false).has_value());
  const auto t = w.update(at_bound + kMs, late_by(at_bound + kMs, std::nullopt, at_bound + kMs), false);
  ASSERT_TRUE(t.has_value());
  EXPECT_EQ(t->to, RobotMode::kGrace);
}

TEST(Watchdog, overdue_data_leads_through_grace_to_a_controlled_stop_and_back) {
  WatchdogParams p;  // overdue after 50 ms, grace 200 ms, recover after 200 ms
  Watchdog w(p);
  const TimeNs cut = 1'000 * kMs;  // the last heading sample is stamped at cut - tau, the link then dies
  const auto feed = [&](TimeNs now, TimeNs heading, bool stopped = false) {
    return w.update(now, late_by(now, heading, now), stopped);
  };
  EXPECT_FALSE(feed(cut + 50 * kMs, cut - kTau));
  auto t = feed(cut + 51 * kMs, cut - kTau);
  ASSERT_TRUE(t);
  EXPECT_EQ(t->from, RobotMode::kClosedLoop);
  EXPECT_EQ(t->to, RobotMode::kGrace);
  EXPECT_NE(t->cause.find("delayed heading 0.051 s overdue"), std::string::npos) << t->cause;
  EXPECT_FALSE(feed(cut + 250 * kMs, cut - kTau));  // grace not over yet
  t = feed(cut + 251 * kMs, cut - kTau);
  ASSERT_TRUE(t);
  EXPECT_EQ(t->to, RobotMode::kStopping);
  EXPECT_FALSE(feed(cut + 300 * kMs, cut - kTau, false));  // still ramping down
  t = feed(cut + 400 * kMs, cut - kTau, /*stopped=*/true);
  ASSERT_TRUE(t);
  EXPECT_EQ(t->to, RobotMode::kStopped);
  // The link returns at 2 s: re-engage only after 200 ms on time.
  const TimeNs back = 2'000 * kMs;
  EXPECT_FALSE(feed(back, back - kTau, true));
  EXPECT_FALSE(feed(back + 199 * kMs, back + 199 * kMs - kTau, true));
  t = feed(back + 200 * kMs, back + 200 * kMs - kTau, true);
  ASSERT_TRUE(t);
  EXPECT_EQ(t->from, RobotMode::kStopped);
  EXPECT_EQ(t->to, RobotMode::kClosedLoop);
}

TEST(Watchdog, a_late_input_in_recovery_restarts_the_recovery_time) {
  Watchdog w(WatchdogParams{}, RobotMode::kStopped, 0);
  EXPECT_FALSE(w.update(0, Lateness{}, true));
  EXPECT_FALSE(w.update(150 * kMs, Lateness{}, true));
  EXPECT_FALSE(w.update(160 * kMs, Lateness{0, 60 * kMs, 0}, true));  // a hiccup
  EXPECT_FALSE(w.update(170 * kMs, Lateness{}, true));
  EXPECT_FALSE(w.update(369 * kMs, Lateness{}, true));
  const auto t = w.update(370 * kMs, Lateness{}, true);
  ASSERT_TRUE(t);
  EXPECT_EQ(t->to, RobotMode::kClosedLoop);
}

TEST(Watchdog, names_the_latest_input_in_the_cause) {
  Watchdog w(WatchdogParams{});
  auto t = w.update(kMs, Lateness{0, 55 * kMs, 0}, false);
  ASSERT_TRUE(t);
  EXPECT_NE(t->cause.find("commands 0.055 s overdue"), std::string::npos) << t->cause;
  Watchdog u(WatchdogParams{});
  t = u.update(kMs, Lateness{10 * kMs, 0, 70 * kMs}, false);
  ASSERT_TRUE(t);
  EXPECT_NE(t->cause.find("the operator's heading (uplink) 0.070 s overdue"), std::string::npos) << t->cause;
}

TEST(Watchdog, fresh_data_within_the_grace_period_resumes_closed_loop_at_once) {
  Watchdog w(WatchdogParams{});
  const TimeNs now = 1'000 * kMs;
  auto t = w.update(now, Lateness{0, 55 * kMs, 0}, false);
  ASSERT_TRUE(t);
  t = w.update(now + 10 * kMs, Lateness{}, false);
  ASSERT_TRUE(t);
  EXPECT_EQ(t->to, RobotMode::kClosedLoop);
}

TEST(Watchdog, a_joining_robot_starts_stopping_and_engages_once_on_time) {
  const TimeNs join = 5'000 * kMs;
  Watchdog w(WatchdogParams{}, RobotMode::kStopping, join);
  EXPECT_EQ(w.mode(), RobotMode::kStopping);
  const Lateness waiting{kNoSampleSinceJoining, 0, 0};  // no heading of its own yet
  auto t = w.update(join + 10 * kMs, waiting, /*stopped=*/true);
  ASSERT_TRUE(t);
  EXPECT_EQ(t->to, RobotMode::kStopped);
  EXPECT_FALSE(w.update(join + 299 * kMs, waiting, true));
  EXPECT_FALSE(w.update(join + 400 * kMs, Lateness{}, true));  // its own samples came due at join + tau
  t = w.update(join + 600 * kMs, Lateness{}, true);
  ASSERT_TRUE(t);
  EXPECT_EQ(t->to, RobotMode::kClosedLoop);
}

TEST(WatchdogParams, each_rule_names_its_field) {
  for (const char* field : {"overdue_after", "grace", "recover_after"}) {
    WatchdogParams p;
    const std::string f = field;
    (f == "overdue_after" ? p.overdue_after : f == "grace" ? p.grace : p.recover_after) = 0.0;
    try {
      p.validate();
      ADD_FAILURE() << field << ": no error";
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.field(), f);
    }
  }
}

}  // namespace
}  // namespace ddmr::core
