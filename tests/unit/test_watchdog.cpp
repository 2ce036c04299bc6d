// The robot's watchdog: closed loop -> grace -> stopping -> stopped, and back on fresh data.
#include <gtest/gtest.h>

#include "core/config_error.hpp"
#include "core/watchdog.hpp"

namespace ddmr::core {
namespace {

constexpr TimeNs kMs = 1'000'000;
constexpr TimeNs kTau = 300 * kMs;

// Both links deliver a sample every ms up to `last`, the watchdog looks at `now`.
std::optional<Watchdog::Transition> feed(Watchdog& w, TimeNs now, TimeNs last_heading, TimeNs last_command,
                                         bool stopped = false) {
  return w.update(now, last_heading, last_command, stopped);
}

TEST(Watchdog, stays_in_closed_loop_while_samples_come_due_in_time) {
  Watchdog w(WatchdogParams{}, kTau, 0);
  for (TimeNs now = 0; now < 2'000 * kMs; now += kMs) {
    // newest heading usable at now: stamped now - tau; newest command stamped now.
    EXPECT_FALSE(feed(w, now, now - kTau, now).has_value()) << now;
  }
  EXPECT_EQ(w.mode(), RobotMode::kClosedLoop);
}

TEST(Watchdog, before_the_first_sample_is_due_nothing_is_overdue) {
  Watchdog w(WatchdogParams{}, kTau, 0);
  // No heading sample yet; commands fresh. The first heading is due at tau.
  EXPECT_FALSE(w.update(kTau + 50 * kMs, std::nullopt, kTau + 50 * kMs, false).has_value());  // at the bound
  const auto t = w.update(kTau + 51 * kMs, std::nullopt, kTau + 51 * kMs, false);
  ASSERT_TRUE(t.has_value());
  EXPECT_EQ(t->to, RobotMode::kGrace);
}

TEST(Watchdog, overdue_data_leads_through_grace_to_a_controlled_stop_and_back) {
  WatchdogParams p;  // overdue after 50 ms, grace 200 ms, recover after 100 ms
  Watchdog w(p, kTau, 0);
  const TimeNs cut = 1'000 * kMs;  // the last heading sample is stamped at cut - tau, the link then dies
  EXPECT_FALSE(feed(w, cut + 50 * kMs, cut - kTau, cut + 50 * kMs));
  auto t = feed(w, cut + 51 * kMs, cut - kTau, cut + 51 * kMs);
  ASSERT_TRUE(t);
  EXPECT_EQ(t->from, RobotMode::kClosedLoop);
  EXPECT_EQ(t->to, RobotMode::kGrace);
  EXPECT_NE(t->cause.find("delayed heading overdue"), std::string::npos) << t->cause;
  EXPECT_FALSE(feed(w, cut + 250 * kMs, cut - kTau, cut + 250 * kMs));  // grace not over yet
  t = feed(w, cut + 251 * kMs, cut - kTau, cut + 251 * kMs);
  ASSERT_TRUE(t);
  EXPECT_EQ(t->to, RobotMode::kStopping);
  t = feed(w, cut + 400 * kMs, cut - kTau, cut + 400 * kMs, /*stopped=*/true);
  ASSERT_TRUE(t);
  EXPECT_EQ(t->to, RobotMode::kStopped);
  // The link returns at 2 s: re-engage only after 100 ms of fresh data.
  const TimeNs back = 2'000 * kMs;
  EXPECT_FALSE(feed(w, back, back - kTau, back, true));
  EXPECT_FALSE(feed(w, back + 99 * kMs, back + 99 * kMs - kTau, back + 99 * kMs, true));
  t = feed(w, back + 100 * kMs, back + 100 * kMs - kTau, back + 100 * kMs, true);
  ASSERT_TRUE(t);
  EXPECT_EQ(t->from, RobotMode::kStopped);
  EXPECT_EQ(t->to, RobotMode::kClosedLoop);
}

TEST(Watchdog, fresh_data_within_the_grace_period_resumes_closed_loop_at_once) {
  Watchdog w(WatchdogParams{}, kTau, 5 * kMs);
  const TimeNs now = 1'000 * kMs;
  auto t = feed(w, now, now - kTau, now - 60 * kMs);  // commands 55 ms overdue
  ASSERT_TRUE(t);
  EXPECT_NE(t->cause.find("commands overdue"), std::string::npos) << t->cause;
  t = feed(w, now + 10 * kMs, now + 10 * kMs - kTau, now + 5 * kMs);
  ASSERT_TRUE(t);
  EXPECT_EQ(t->to, RobotMode::kClosedLoop);
}

TEST(WatchdogParams, each_rule_names_its_field) {
  WatchdogParams p;
  p.grace = 0.0;
  try {
    p.validate();
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), "grace");
  }
}

}  // namespace
}  // namespace ddmr::core
