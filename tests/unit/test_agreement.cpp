// The rules the three processes agree by before and during a run: the netem's delays
// adopted (or refused), the robot's RunStart checked by the operator, and the instants a
// restarted robot or operator joins a run in progress at.
#include <gtest/gtest.h>

#include "core/design/design.hpp"
#include "core/nodes/agreement.hpp"
#include "node_fakes.hpp"

namespace ddmr::core {
namespace {

using testing::kMs;
using testing::kSecond;

// The netem's announcement for the paper scenario, as version 2 of a run that started
// at `epoch` on the steady clock.
LinkConfig run_in_progress(const Scenario& s, TimeNs epoch) {
  LinkConfig c = announce_links(s, NetemLinks(s));
  c.version = 2;
  c.run_epoch = epoch;
  c.run_duration = resolve_timing(s).end;
  return c;
}

template <typename F>
ConfigError config_error_of(F&& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e;
  }
  ADD_FAILURE() << "no ConfigError thrown";
  return ConfigError("none", "none");
}

// ---- robot_start: a robot restarted during the run joins it -----------------------

TEST(RobotStart, a_new_run_starts_start_delay_after_now_and_joins_nothing) {
  const Scenario s = testing::paper(2.0);
  const LinkConfig before_run = announce_links(s, NetemLinks(s));  // run_epoch -1
  const RobotStart start = robot_start(s, before_run, 5 * kSecond);
  EXPECT_EQ(start.join, 0);
  EXPECT_EQ(start.epoch, 5 * kSecond + 200 * kMs);  // run.start_delay 0.2 s
}

TEST(RobotStart, a_run_in_progress_is_joined_at_the_next_sensor_period_at_least_10_ms_ahead) {
  const Scenario s = testing::paper(2.0);
  const TimeNs epoch = 40 * kSecond;
  for (const TimeNs elapsed : {TimeNs{123'456'789}, TimeNs{990 * kMs}, TimeNs{990 * kMs + 1}, TimeNs{0}}) {
    const RobotStart start = robot_start(s, run_in_progress(s, epoch), epoch + elapsed);
    EXPECT_EQ(start.epoch, epoch) << "the run's own t = 0";
    EXPECT_GE(start.join, elapsed + 10 * kMs) << "elapsed " << elapsed;
    EXPECT_LT(start.join, elapsed + 10 * kMs + kMs) << "not a period later than needed";
    EXPECT_EQ(start.join % kMs, 0) << "on the sensor grid";
  }
  EXPECT_EQ(robot_start(s, run_in_progress(s, epoch), epoch + 123'456'789).join, 134 * kMs);
}

TEST(RobotStart, a_robot_restarted_before_the_announced_t0_joins_at_the_first_sensor_period_not_at_0) {
  // join 0 would mean a new run of its own; a run already announced is joined stopped.
  const Scenario s = testing::paper(2.0);
  const TimeNs epoch = 40 * kSecond;
  const RobotStart start = robot_start(s, run_in_progress(s, epoch), epoch - kSecond);
  EXPECT_EQ(start.epoch, epoch);
  EXPECT_EQ(start.join, kMs);
}

TEST(RobotStart, a_run_in_progress_of_another_duration_is_refused_naming_duration) {
  const Scenario s = testing::paper(2.0);
  LinkConfig c = run_in_progress(s, 0);
  c.run_duration = 3 * kSecond;
  const ConfigError e = config_error_of([&] { robot_start(s, c, kSecond); });
  EXPECT_EQ(e.field(), "duration");
  EXPECT_NE(e.rule().find("lasts 3.000000 s"), std::string::npos) << e.what();
  EXPECT_NE(e.rule().find("scenario 2.000000 s"), std::string::npos) << e.what();
}

TEST(RobotStart, a_run_that_is_over_or_ends_within_the_join_margin_cannot_be_joined) {
  const Scenario s = testing::paper(2.0);
  const LinkConfig c = run_in_progress(s, 0);
  EXPECT_THROW(robot_start(s, c, 5 * kSecond), std::runtime_error);
  EXPECT_THROW(robot_start(s, c, 2 * kSecond - 10 * kMs), std::runtime_error);
  EXPECT_EQ(robot_start(s, c, 2 * kSecond - 11 * kMs).join, 2 * kSecond - kMs);  // the last period
}

// ---- operator_join ----------------------------------------------------------------

TEST(OperatorJoin, an_operator_before_t0_starts_from_the_start_and_a_late_one_at_its_next_tick_10_ms_ahead) {
  const RunStart start{1, 40 * kSecond, 2 * kSecond, 300 * kMs, 0};
  EXPECT_EQ(operator_join(start, 39 * kSecond, kMs), 0);
  EXPECT_EQ(operator_join(start, 40 * kSecond, kMs), 0);
  EXPECT_EQ(operator_join(start, 40 * kSecond + 123'456'789, kMs), 134 * kMs);
  EXPECT_EQ(operator_join(start, 40 * kSecond + 990 * kMs, kMs), 1000 * kMs);
  EXPECT_EQ(operator_join(start, 40 * kSecond + 1, 4 * kMs), 12 * kMs);
}

// ---- check_run_start: the robot's delays against the operator's -------------------

TEST(CheckRunStart, the_robots_delays_equal_to_the_adopted_ones_pass) {
  const Scenario s = testing::paper(2.0);
  EXPECT_NO_THROW(check_run_start(s, RunStart{1, 0, 2 * kSecond, 300 * kMs, 0}));
}

TEST(CheckRunStart, a_robot_running_with_other_delays_is_refused_naming_both) {
  const Scenario s = testing::paper(2.0);  // adopted: tau_up 0.3 s, tau_down 0
  const RunStart other_up{1, 0, 2 * kSecond, 250 * kMs, 0}, other_down{1, 0, 2 * kSecond, 300 * kMs, 20 * kMs};
  for (const RunStart& robot : {other_up, other_down}) {
    const ConfigError e = config_error_of([&] { check_run_start(s, robot); });
    EXPECT_EQ(e.field(), "links");
    EXPECT_NE(e.rule().find("the robot runs with tau_up " + std::to_string(to_seconds(robot.tau_up)) + " s, tau_down " +
                            std::to_string(to_seconds(robot.tau_down)) + " s"),
              std::string::npos)
        << e.what();
    EXPECT_NE(e.rule().find("the operator adopted tau_up 0.300000 s, tau_down 0.000000 s"), std::string::npos)
        << e.what();
  }
}

// ---- adopting the netem's delays --------------------------------------------------

TEST(AdoptLinks, the_robot_and_the_operator_adopt_the_netems_delays) {
  Scenario netem_side = testing::paper(2.0);
  netem_side.links.tau_up = 0.2;
  netem_side.links.tau_down = 0.05;
  const LinkConfig c = announce_links(netem_side, NetemLinks(netem_side));
  Scenario robot = testing::paper(2.0), op = testing::paper(2.0);
  adopt_links_as_robot(robot, c);
  adopt_links_as_operator(op, c, false);
  for (const Scenario* s : {&robot, &op}) {
    EXPECT_DOUBLE_EQ(s->links.tau_up, 0.2);
    EXPECT_DOUBLE_EQ(s->links.tau_down, 0.05);
  }
}

TEST(AdoptLinks, the_operator_refuses_tau_at_or_beyond_tau_max_unless_forced) {
  Scenario netem_side = testing::paper(2.0);
  netem_side.links.tau_up = 0.5;  // tau_max of the paper's design is 0.49999999 s
  ASSERT_GE(netem_side.links.total(), tau_max(netem_side.design));
  const LinkConfig c = announce_links(netem_side, NetemLinks(netem_side));

  Scenario op = testing::paper(2.0);
  const ConfigError e = config_error_of([&] { adopt_links_as_operator(op, c, false); });
  EXPECT_EQ(e.field(), "links");
  EXPECT_NE(e.rule().find("tau_max"), std::string::npos) << e.what();
  EXPECT_NE(e.rule().find("--force"), std::string::npos) << e.what();

  Scenario forced = testing::paper(2.0);
  EXPECT_NO_THROW(adopt_links_as_operator(forced, c, true));
  EXPECT_DOUBLE_EQ(forced.links.tau_up, 0.5);

  // Just below tau_max needs no force.
  netem_side.links.tau_up = 0.49;
  Scenario below = testing::paper(2.0);
  EXPECT_NO_THROW(adopt_links_as_operator(below, announce_links(netem_side, NetemLinks(netem_side)), false));
}

TEST(AdoptLinks, a_netem_expecting_another_sensor_period_is_refused_by_the_robot) {
  Scenario netem_side = testing::paper(2.0);
  netem_side.rates.sensor = 500.0;
  const LinkConfig c = announce_links(netem_side, NetemLinks(netem_side));
  Scenario robot = testing::paper(2.0);
  const ConfigError e = config_error_of([&] { adopt_links_as_robot(robot, c); });
  EXPECT_EQ(e.field(), "rates.sensor");
  EXPECT_NE(e.rule().find("2000000 ns"), std::string::npos) << e.what();
  EXPECT_NE(e.rule().find("1000000 ns"), std::string::npos) << e.what();
  // The operator does not care about the sensor period.
  Scenario op = testing::paper(2.0);
  EXPECT_NO_THROW(adopt_links_as_operator(op, c, false));
}

TEST(AdoptLinks, a_netem_expecting_another_operator_period_is_refused_by_the_operator) {
  Scenario netem_side = testing::paper(2.0);
  netem_side.rates.outer = 500.0;
  const LinkConfig c = announce_links(netem_side, NetemLinks(netem_side));
  Scenario op = testing::paper(2.0);
  const ConfigError e = config_error_of([&] { adopt_links_as_operator(op, c, true); });  // force does not help
  EXPECT_EQ(e.field(), "rates.operator");
  EXPECT_NE(e.rule().find("2000000 ns"), std::string::npos) << e.what();
  Scenario robot = testing::paper(2.0);
  EXPECT_NO_THROW(adopt_links_as_robot(robot, c));
}

// ---- link_change and design_mismatch, the run-time rules --------------------------

TEST(LinkChange, the_same_delays_are_no_change_and_other_ones_are_named_with_both_values) {
  const Scenario s = testing::paper(2.0);
  EXPECT_FALSE(link_change(s, announce_links(s, NetemLinks(s))).has_value());
  Scenario other = s;
  other.links.tau_up = 0.25;
  const auto change = link_change(s, announce_links(other, NetemLinks(other)));
  ASSERT_TRUE(change.has_value());
  EXPECT_NE(change->find("tau_up 0.250000 s"), std::string::npos) << *change;
  EXPECT_NE(change->find("tau_up 0.300000 s"), std::string::npos) << *change;
}

TEST(DesignMismatch, the_operators_own_design_matches_and_a_changed_k2_is_named) {
  const Scenario s = testing::paper(2.0);
  EXPECT_FALSE(design_mismatch(s, announce_design(s)).has_value());
  Scenario other = s;
  other.design.k2 = 0.11;
  const auto mismatch = design_mismatch(s, announce_design(other));
  ASSERT_TRUE(mismatch.has_value());
  EXPECT_EQ(mismatch->field(), "design.k2");
  EXPECT_NE(mismatch->rule().find("k2 = 0.11"), std::string::npos) << mismatch->what();
  EXPECT_NE(mismatch->rule().find("(operator) vs 0.1"), std::string::npos) << mismatch->what();
}

}  // namespace
}  // namespace ddmr::core
