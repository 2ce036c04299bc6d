// When the node cores act: a robot or operator joining a run in progress, the real-time
// netem's release at stamp + hold - lead and its late drop, and the robot's safe mode
// driven by loop-back headings that stop coming and come back.
#include <gtest/gtest.h>

#include <functional>

#include "node_fakes.hpp"

namespace ddmr::core {
namespace {

using testing::count_kind;
using testing::DirectLoop;
using testing::kMs;
using testing::kSecond;

// ---- joining a run in progress ------------------------------------------------------

TEST(RobotJoin, a_joined_robot_takes_its_first_step_at_join_and_starts_stopped) {
  const Scenario s = testing::paper(2.0);
  const TimeNs join = 500 * kMs;
  testing::RecordingRobotPorts ports;
  RobotNode robot(s, ports, join);
  EXPECT_EQ(robot.first_step(), join);
  EXPECT_NE(robot.summary().final_mode, RobotMode::kClosedLoop);
  ASSERT_TRUE(robot.summary().joined_at.has_value());
  EXPECT_DOUBLE_EQ(*robot.summary().joined_at, 0.5);
  robot.announce_engagement();
  ASSERT_EQ(ports.events.size(), 1u);
  EXPECT_EQ(ports.events[0].kind, "joined");
  EXPECT_EQ(ports.events[0].t, join);

  LockstepStepper stepper(robot);
  EXPECT_FALSE(stepper.advance()) << "no netem markers: it must wait after its first heading";
  ASSERT_EQ(ports.headings.size(), 1u);
  EXPECT_EQ(ports.headings[0].stamp, join);
  EXPECT_EQ(ports.headings[0].seq, 1u);
  const StepPromise p = robot.promise();
  EXPECT_EQ(p.time, join + kMs - 1);
  EXPECT_EQ(p.sent, 1u);
}

TEST(RobotJoin, loopback_headings_stamped_before_join_are_ignored_and_counted) {
  const Scenario s = testing::paper(2.0);
  const TimeNs join = 500 * kMs;
  testing::RecordingRobotPorts ports;
  RobotNode robot(s, ports, join);
  // The previous incarnation's headings, still in the loop-back's hold.
  for (TimeNs t = 200 * kMs; t < join; t += kMs) robot.on_loopback_heading(HeadingMessage{1, 1, t, {1.0, 0.0}}, join);
  robot.on_loopback_heading(HeadingMessage{1, 1, join, {1.0, 0.0}}, join);  // its own
  EXPECT_EQ(robot.summary().ignored_before_join, 300u);
  EXPECT_EQ(robot.summary().loopback_screen.accepted, 301u) << "they passed the screen; the station ignores them";
}

TEST(RobotJoin, a_joined_robot_engages_only_once_its_own_inputs_have_been_on_time) {
  const Scenario s = testing::paper(1.6);
  const TimeNs join = 500 * kMs;
  DirectLoop loop(s, join, join);
  loop.realtime = true;
  loop.run_until(1600 * kMs);
  ASSERT_FALSE(loop.robot_ports.telemetry_rows.empty());
  EXPECT_EQ(loop.robot_ports.telemetry_rows.front().t, join);
  // Its own first heading is due at join + tau; then recover_after (0.2 s) on time.
  const TimeNs engaged = loop.first_in(RobotMode::kClosedLoop);
  EXPECT_GE(engaged, join + 300 * kMs + 200 * kMs);
  EXPECT_LT(engaged, join + 300 * kMs + 200 * kMs + 10 * kMs);
  EXPECT_EQ(loop.mode(), RobotMode::kClosedLoop);
  EXPECT_EQ(loop.robot.summary().reengagements, 1u);
}

TEST(OperatorJoin, catch_up_ticks_the_model_to_join_and_sends_no_command_before_it) {
  const Scenario s = testing::paper(1.0);
  const TimeNs join = 200 * kMs;
  testing::RecordingOperatorPorts ports;
  OperatorNode op(s, ports, join);
  EXPECT_EQ(op.first_step(), join);
  op.catch_up();
  ASSERT_EQ(ports.model_ticks.size(), 200u);
  EXPECT_EQ(ports.model_ticks.front(), 0);
  EXPECT_EQ(ports.model_ticks.back(), join - kMs);
  EXPECT_TRUE(ports.commands.empty());
  EXPECT_TRUE(ports.telemetry_ticks.empty());
  EXPECT_TRUE(ports.markers.empty());

  op.end_step(join);
  ASSERT_EQ(ports.commands.size(), 1u);
  EXPECT_EQ(ports.commands[0].stamp, join);
  EXPECT_EQ(ports.commands[0].seq, 1u);
  ASSERT_TRUE(op.summary().joined_at.has_value());
  EXPECT_DOUBLE_EQ(*op.summary().joined_at, 0.2);
}

TEST(OperatorJoin, a_caught_up_operator_commands_as_one_that_ran_from_the_start) {
  // The model's state is all a command depends on besides the headings: a restarted
  // operator's first command equals the uninterrupted one's when no heading arrived.
  const Scenario s = testing::paper(1.0);
  const TimeNs join = 200 * kMs;
  testing::RecordingOperatorPorts joined_ports, from_start_ports;
  OperatorNode joined(s, joined_ports, join), from_start(s, from_start_ports);
  joined.catch_up();
  for (TimeNs t = 0; t <= join; t += kMs) from_start.end_step(t);
  joined.end_step(join);
  ASSERT_EQ(joined_ports.commands.size(), 1u);
  const CommandMessage& a = joined_ports.commands[0];
  const CommandMessage& b = from_start_ports.commands.back();
  EXPECT_EQ(a.stamp, b.stamp);
  EXPECT_DOUBLE_EQ(a.y_m, b.y_m);
  EXPECT_DOUBLE_EQ(a.command.w2_tilde, b.command.w2_tilde);
}

// ---- the real-time netem: release at stamp + hold - lead (less its link's stagger), and
// the late drop ---------------------------------------------------------------------

class RealtimeNetem : public ::testing::Test {
 protected:
  RealtimeNetem() : scenario(realtime_scenario()), netem(scenario, ports) {}

  static Scenario realtime_scenario() {
    Scenario s = testing::paper(2.0);
    s.run.clock = ClockMode::kRealTime;
    s.links.tau_down = 0.05;  // uplink hold 0.3 s, loop-back 0.35 s, downlink 0.05 s
    validate_for_realtime(s);
    return s;
  }
  void start() {
    ASSERT_TRUE(netem.on_run_start(RunStart{1, 7 * kSecond, 2 * kSecond, 300 * kMs, 50 * kMs}, 0));
  }
  void advance(TimeNs t) {
    now = t;
    netem.advance_realtime(t, clock);
  }
  static HeadingMessage heading(TimeNs stamp) { return HeadingMessage{1, 1, stamp, {1.0, 0.0}}; }

  Scenario scenario;
  testing::RecordingNetemPorts ports;
  NetemNode netem;
  TimeNs now = 0;
  std::function<TimeNs()> clock = [this] { return now; };
  static constexpr TimeNs kLead = 2 * kMs;  // run.release_lead
};

TEST_F(RealtimeNetem, nothing_is_served_before_the_robots_run_start) {
  netem.on_raw_heading(heading(5 * kMs), 6 * kMs);
  EXPECT_EQ(netem.summary().uplink.received, 0u);
  EXPECT_FALSE(netem.next_wake(0).has_value());
  start();
  ASSERT_EQ(ports.link_configs.size(), 1u);
  EXPECT_EQ(ports.link_configs[0].version, 2u);
  EXPECT_EQ(ports.link_configs[0].run_epoch, 7 * kSecond);
  EXPECT_EQ(ports.link_configs[0].run_duration, 2 * kSecond);
  EXPECT_FALSE(netem.on_run_start(RunStart{1, 9, 2 * kSecond, 300 * kMs, 50 * kMs}, 0)) << "the first one stands";
  EXPECT_EQ(netem.epoch(), 7 * kSecond);
}

TEST_F(RealtimeNetem, a_release_that_leaves_after_its_gate_is_in_the_summary_with_the_run_epoch) {
  start();
  const TimeNs stamp = 10 * kMs, gate = stamp + 50 * kMs;  // the downlink's hold
  netem.on_raw_command(CommandMessage{1, 1, stamp, CommandSample{0.5, 1.0, 0.0, 0.0, {}}}, stamp + kMs);
  netem.on_raw_command(CommandMessage{1, 2, stamp + kMs, CommandSample{0.5, 1.0, 0.0, 0.0, {}}}, stamp + 2 * kMs);
  // The loop wakes at the first one's release (58 ms) and each write takes 1.5 ms: the
  // first leaves at 59.5 ms, before its gate at 60 ms; the second at 61.001 ms, 1 us
  // after its gate at 61 ms.
  now = gate - kLead;
  std::function<TimeNs()> slow_writes = [this] { return now += 3 * kLead / 4 + 500; };
  netem.advance_realtime(gate, slow_writes);
  ASSERT_EQ(ports.downlinks.size(), 2u);
  const NetemSummary s = netem.summary();
  EXPECT_EQ(s.downlink.released_past_gate, 1u);
  ASSERT_EQ(s.downlink_past_gate.size(), 1u);
  EXPECT_EQ(s.downlink_past_gate[0].scheduled, gate + kMs - kLead);
  EXPECT_EQ(s.downlink_past_gate[0].actual, gate + kMs + 1000);
  EXPECT_EQ(s.downlink_past_gate[0].stamp, stamp + kMs);
  EXPECT_FALSE(s.downlink_past_gate[0].came_in_late) << "it came in 1 ms after its stamp, in time for its release";
  EXPECT_TRUE(s.uplink_past_gate.empty());
  EXPECT_EQ(s.epoch, 7 * kSecond);
}

TEST_F(RealtimeNetem, a_sample_on_time_is_released_at_stamp_plus_hold_minus_its_links_lead_and_not_a_ns_before) {
  start();
  const TimeNs stamp = 10 * kMs;
  netem.on_raw_heading(heading(stamp), stamp + kMs);
  netem.on_raw_command(CommandMessage{1, 1, stamp, CommandSample{0.5, 1.0, 0.0, 0.0, {}}}, stamp + kMs);
  // The uplink two staggers and the loop-back one before the lead's instant (kLinkStagger).
  const TimeNs down_at = stamp + 50 * kMs - kLead, up_at = stamp + 300 * kMs - kLead - 2 * kLinkStagger,
               loop_at = stamp + 350 * kMs - kLead - kLinkStagger;
  EXPECT_EQ(netem.next_wake(stamp + kMs), down_at);

  advance(down_at - 1);
  EXPECT_TRUE(ports.downlinks.empty());
  advance(down_at);
  ASSERT_EQ(ports.downlinks.size(), 1u);
  EXPECT_EQ(netem.next_wake(down_at), up_at);

  advance(up_at - 1);
  EXPECT_TRUE(ports.uplinks.empty());
  advance(up_at);
  ASSERT_EQ(ports.uplinks.size(), 1u);
  EXPECT_EQ(ports.uplinks[0].stamp, stamp);
  EXPECT_EQ(netem.next_wake(up_at), loop_at);

  advance(loop_at - 1);
  EXPECT_TRUE(ports.loopbacks.empty());
  advance(loop_at);
  ASSERT_EQ(ports.loopbacks.size(), 1u);
  EXPECT_EQ(netem.summary().uplink.release_errors, 1u);
  EXPECT_EQ(netem.summary().uplink.release_error_max, 0);
}

TEST_F(RealtimeNetem, a_sample_received_after_stamp_plus_hold_is_late_and_never_released) {
  start();
  const TimeNs stamp = 100 * kMs;
  // After the uplink's deadline (0.3 s), before the loop-back's (0.35 s).
  netem.on_raw_heading(heading(stamp), stamp + 300 * kMs + 1);
  EXPECT_EQ(netem.summary().uplink.late, 1u);
  EXPECT_EQ(netem.summary().loopback.late, 0u);
  advance(stamp + 300 * kMs + 1);
  EXPECT_EQ(netem.next_wake(now), stamp + 350 * kMs - kLead - kLinkStagger) << "only the loop-back copy is pending";
  advance(1900 * kMs);
  EXPECT_TRUE(ports.uplinks.empty());
  ASSERT_EQ(ports.loopbacks.size(), 1u);
  EXPECT_EQ(ports.loopbacks[0].stamp, stamp);
  EXPECT_EQ(netem.summary().uplink.delivered, 0u);
}

TEST_F(RealtimeNetem, a_sample_received_exactly_at_its_deadline_is_still_released_at_once) {
  start();
  const TimeNs stamp = 200 * kMs, deadline = stamp + 300 * kMs;
  netem.on_raw_heading(heading(stamp), deadline);
  EXPECT_EQ(netem.summary().uplink.late, 0u);
  EXPECT_EQ(netem.next_wake(deadline), deadline);
  advance(deadline);
  ASSERT_EQ(ports.uplinks.size(), 1u);
}

// ---- the safe mode driven through the robot node ------------------------------------

// The modes the robot went through, from its mode_change events.
std::vector<std::string> mode_change_messages(const std::vector<Event>& events) {
  std::vector<std::string> out;
  for (const Event& e : events) {
    if (e.kind == "mode_change") out.push_back(e.message.substr(0, e.message.find(" at t")));
  }
  return out;
}

TEST(SafeModeThroughTheRobot, loopback_headings_that_stop_take_the_robot_to_stopped_and_back_when_they_return) {
  const Scenario s = testing::paper(2.5);
  DirectLoop loop(s);
  loop.realtime = true;
  loop.feed_loopback = [](TimeNs stamp) { return stamp < 400 * kMs || stamp >= 1600 * kMs; };
  loop.run_until(2500 * kMs);

  const std::vector<std::string> expected = {"closed_loop -> grace", "grace -> stopping", "stopping -> stopped",
                                             "stopped -> closed_loop"};
  EXPECT_EQ(mode_change_messages(loop.robot_ports.events), expected);
  ASSERT_EQ(loop.robot_ports.mode_changes.size(), 4u) << "RobotPorts::mode_changed once per change";
  const RobotMode to[] = {RobotMode::kGrace, RobotMode::kStopping, RobotMode::kStopped, RobotMode::kClosedLoop};
  for (std::size_t i = 0; i < 4; ++i) EXPECT_EQ(loop.robot_ports.mode_changes[i].second.to, to[i]);

  // The last heading (stamped 0.399 s) is due at 0.699 s, overdue 0.05 s later; grace
  // lasts 0.2 s; the stop ramps 0.55 m/s down at 1 m/s^2. Back: the heading stamped
  // 1.6 s is due at 1.9 s, then 0.2 s on time.
  const auto at = [&](std::size_t i) { return loop.robot_ports.mode_changes[i].first; };
  EXPECT_NEAR(to_seconds(at(0)), 0.749, 0.002);
  EXPECT_NEAR(to_seconds(at(1)), 0.949, 0.002);
  EXPECT_NEAR(to_seconds(at(2)), 0.949 + 0.55, 0.02);
  EXPECT_NEAR(to_seconds(at(3)), 2.1, 0.002);
  const RobotSummary r = loop.robot.summary();
  EXPECT_EQ(r.mode_changes, 4u);
  EXPECT_EQ(r.stops, 1u);
  EXPECT_EQ(r.reengagements, 1u);
  EXPECT_EQ(r.final_mode, RobotMode::kClosedLoop);
}

TEST(SafeModeThroughTheRobot, a_gap_shorter_than_the_grace_visits_grace_only) {
  const Scenario s = testing::paper(1.2);
  DirectLoop loop(s);
  loop.realtime = true;
  loop.feed_loopback = [](TimeNs stamp) { return stamp < 400 * kMs || stamp >= 500 * kMs; };
  loop.run_until(1200 * kMs);
  const std::vector<std::string> expected = {"closed_loop -> grace", "grace -> closed_loop"};
  EXPECT_EQ(mode_change_messages(loop.robot_ports.events), expected);
  EXPECT_EQ(loop.robot.summary().stops, 0u);
  EXPECT_EQ(loop.robot.summary().reengagements, 0u) << "back from grace is no re-engagement";
  EXPECT_EQ(count_kind(loop.robot_ports.events, "config_mismatch"), 0u);
}

}  // namespace
}  // namespace ddmr::core
