// What the node cores refuse during a run: a design or delays other than the ones the
// robot engaged with stop it until they are undone; the operator withholds its commands
// under a netem restarted with another tau; and whatever names another robot_id
// changes nothing and is counted.
#include <gtest/gtest.h>

#include <functional>
#include <string>

#include "core/nodes/agreement.hpp"
#include "node_fakes.hpp"

namespace ddmr::core {
namespace {

using testing::any_event_says;
using testing::count_kind;
using testing::DirectLoop;
using testing::kMs;

LinkConfig links_of(const Scenario& s) { return announce_links(s, NetemLinks(s)); }

Scenario with_tau_up(Scenario s, double tau_up) {
  s.links.tau_up = tau_up;
  return s;
}

Scenario with_k2(Scenario s, double k2) {
  s.design.k2 = k2;
  return s;
}

// The course of a refusal at the robot, from closed loop: `refuse` at 0.2 s stops it at
// once and for good, whatever the data (which stay on time), the stop ramping w1 to 0;
// `lift` at 1.0 s lets it re-engage recover_after (0.2 s) later, a refusal counting as
// stale data. `named`: what the refusal's event must say.
void expect_refused_then_lifted(const std::function<void(RobotNode&, TimeNs)>& refuse,
                                const std::function<void(RobotNode&, TimeNs)>& lift, const std::string& named) {
  DirectLoop loop(testing::paper(1.6));
  loop.run_until(200 * kMs);
  ASSERT_EQ(loop.mode(), RobotMode::kClosedLoop);
  ASSERT_EQ(count_kind(loop.robot_ports.events, "config_mismatch"), 0u);

  refuse(loop.robot, 200 * kMs);
  EXPECT_TRUE(any_event_says(loop.robot_ports.events, "config_mismatch", named));
  EXPECT_EQ(loop.robot.summary().config_refusals, 1u);
  loop.run_until(1000 * kMs);
  EXPECT_EQ(loop.mode_at(200 * kMs), RobotMode::kStopping);
  EXPECT_EQ(loop.first_in(RobotMode::kClosedLoop, 200 * kMs), -1);
  EXPECT_EQ(loop.mode(), RobotMode::kStopped);
  EXPECT_EQ(loop.robot_ports.telemetry_rows.back().w1, 0.0);
  EXPECT_TRUE(any_event_says(loop.robot_ports.events, "mode_change", "closed_loop -> stopping"));

  lift(loop.robot, 1000 * kMs);
  EXPECT_TRUE(any_event_says(loop.robot_ports.events, "config_mismatch", "matches again"));
  loop.run_until(1600 * kMs);
  EXPECT_EQ(loop.mode(), RobotMode::kClosedLoop);
  EXPECT_EQ(loop.first_in(RobotMode::kClosedLoop, 1000 * kMs), 1200 * kMs);
  EXPECT_EQ(loop.robot.summary().reengagements, 1u);
  EXPECT_EQ(loop.robot.summary().config_refusals, 1u);
}

// ---- a design changed during the run ------------------------------------------------

TEST(DesignChange, another_design_stops_the_robot_and_the_same_one_again_reengages_it) {
  const Scenario s = testing::paper(1.6);
  expect_refused_then_lifted([&](RobotNode& r, TimeNs t) { r.on_design(announce_design(with_k2(s, 0.11)), t); },
                             [&](RobotNode& r, TimeNs t) { r.on_design(announce_design(s), t); }, "k2 = 0.11");
}

TEST(DesignChange, the_same_design_announced_again_is_no_event_and_no_stop) {
  const Scenario s = testing::paper(0.4);
  DirectLoop loop(s);
  loop.run_until(100 * kMs);
  loop.robot.on_design(announce_design(s), 100 * kMs);
  loop.run_until(400 * kMs);
  EXPECT_EQ(count_kind(loop.robot_ports.events, "config_mismatch"), 0u);
  EXPECT_EQ(loop.robot.summary().mode_changes, 0u);
  EXPECT_EQ(loop.mode(), RobotMode::kClosedLoop);
}

// ---- a netem restarted with another tau ---------------------------------------------

TEST(LinkChangeAtRobot, other_delays_stop_the_robot_and_the_original_ones_lift_the_refusal) {
  const Scenario s = testing::paper(1.6);
  expect_refused_then_lifted([&](RobotNode& r, TimeNs t) { r.on_link_config(links_of(with_tau_up(s, 0.25)), t); },
                             [&](RobotNode& r, TimeNs t) { r.on_link_config(links_of(s), t); }, "tau_up 0.250000 s");
}

TEST(LinkChangeAtRobot, a_robot_refused_for_delays_and_design_stays_stopped_until_both_are_undone) {
  const Scenario s = testing::paper(1.6);
  DirectLoop loop(s);
  loop.run_until(200 * kMs);
  loop.robot.on_link_config(links_of(with_tau_up(s, 0.25)), 200 * kMs);
  loop.robot.on_design(announce_design(with_k2(s, 0.11)), 200 * kMs);
  loop.run_until(700 * kMs);
  loop.robot.on_link_config(links_of(s), 700 * kMs);  // the design is still another
  EXPECT_FALSE(any_event_says(loop.robot_ports.events, "config_mismatch", "matches again"));
  loop.run_until(1100 * kMs);
  EXPECT_EQ(loop.first_in(RobotMode::kClosedLoop, 200 * kMs), -1);
  loop.robot.on_design(announce_design(s), 1100 * kMs);
  EXPECT_TRUE(any_event_says(loop.robot_ports.events, "config_mismatch", "matches again"));
  loop.run_until(1600 * kMs);
  EXPECT_EQ(loop.mode(), RobotMode::kClosedLoop);
}

TEST(LinkChangeAtOperator, other_delays_withhold_the_commands_until_the_original_ones_are_back) {
  const Scenario s = testing::paper(0.1);
  testing::RecordingOperatorPorts ports;
  OperatorNode op(s, ports);
  for (TimeNs t = 0; t < 10 * kMs; t += kMs) op.end_step(t);
  ASSERT_EQ(ports.commands.size(), 10u);

  op.on_link_config(links_of(with_tau_up(s, 0.25)), 10 * kMs);
  EXPECT_TRUE(any_event_says(ports.events, "config_mismatch", "withholding commands"));
  for (TimeNs t = 10 * kMs; t < 20 * kMs; t += kMs) op.end_step(t);
  EXPECT_EQ(ports.commands.size(), 10u) << "no command while the delays are refused";
  EXPECT_EQ(op.summary().commands_withheld, 10u);
  EXPECT_EQ(ports.telemetry_ticks.size(), 20u) << "the ticks go on";
  EXPECT_EQ(op.promise().sent, 10u) << "the promise counts what was sent, so the netem does not wait for more";
  EXPECT_EQ(op.promise().time, 20 * kMs - 1);

  op.on_link_config(links_of(s), 20 * kMs);
  EXPECT_TRUE(any_event_says(ports.events, "config_mismatch", "engaged ones again"));
  for (TimeNs t = 20 * kMs; t < 30 * kMs; t += kMs) op.end_step(t);
  ASSERT_EQ(ports.commands.size(), 20u);
  EXPECT_EQ(ports.commands[10].stamp, 20 * kMs);
  EXPECT_EQ(ports.commands[10].seq, 11u);
  EXPECT_EQ(op.summary().commands_sent, 20u);
  EXPECT_EQ(op.summary().commands_withheld, 10u);
}

// ---- samples and announcements of another robot -------------------------------------

constexpr std::uint32_t kOtherRobot = 2;

TEST(ForeignRobot, what_names_another_robot_changes_nothing_at_the_robot_and_is_counted) {
  const Scenario s = testing::paper(0.6);
  DirectLoop clean(s), mixed(s);
  std::uint64_t foreign = 0;
  for (TimeNs t = 0; t < 600 * kMs; t += kMs) {
    clean.step(t);
    mixed.robot.on_loopback_heading(HeadingMessage{kOtherRobot, 1000 + foreign, t, {-3.0, 7.0}}, std::nullopt);
    mixed.robot.on_command(CommandMessage{kOtherRobot, 1000 + foreign, t, CommandSample{5.0, -2.0, 0.0, 0.0, {}}},
                           std::nullopt);
    mixed.robot.on_marker(MarkerMessage{kOtherRobot, MarkerSource::kLoopback, StepPromise{t, 5, false}});
    mixed.robot.on_marker(MarkerMessage{kOtherRobot, MarkerSource::kDownlink, StepPromise{t, 5, true}});
    ++foreign;
    if (t == 100 * kMs) {
      LinkConfig other_links = links_of(with_tau_up(s, 0.25));
      other_links.robot_id = kOtherRobot;
      DesignAnnouncement other_design = announce_design(with_k2(s, 0.11));
      other_design.robot_id = kOtherRobot;
      mixed.robot.on_link_config(other_links, t);
      mixed.robot.on_design(other_design, t);
    }
    mixed.step(t);
  }
  EXPECT_EQ(mixed.robot_ports.telemetry_rows, clean.robot_ports.telemetry_rows);
  const RobotSummary r = mixed.robot.summary();
  EXPECT_EQ(r.foreign_loopback_headings, foreign);
  EXPECT_EQ(r.foreign_commands, foreign);
  EXPECT_EQ(r.config_refusals, 0u);
  EXPECT_EQ(r.loopback_screen.accepted, clean.robot.summary().loopback_screen.accepted);
  EXPECT_EQ(r.downlink_screen.accepted, clean.robot.summary().downlink_screen.accepted);
  EXPECT_TRUE(mixed.robot_ports.events.empty());
  EXPECT_EQ(r.final_mode, RobotMode::kClosedLoop);
  // The lockstep view is untouched: no promise, no sample counted.
  EXPECT_EQ(mixed.robot.loopback().promise().time, StepPromise{}.time);
  EXPECT_FALSE(mixed.robot.downlink().promise().final);
  EXPECT_EQ(mixed.robot.loopback().received(), clean.robot.loopback().received());
  EXPECT_EQ(mixed.robot.downlink().received(), clean.robot.downlink().received());
}

TEST(ForeignRobot, what_names_another_robot_changes_nothing_at_the_operator_and_is_counted) {
  const Scenario s = testing::paper(0.1);
  testing::RecordingOperatorPorts ports;
  OperatorNode op(s, ports);
  op.on_uplink_heading(HeadingMessage{kOtherRobot, 1, 0, {1.0, 0.0}}, std::nullopt);
  op.on_uplink_heading(HeadingMessage{kOtherRobot, 2, kMs, {1.0, 0.0}}, std::nullopt);
  op.on_marker(MarkerMessage{kOtherRobot, MarkerSource::kUplink, StepPromise{5 * kMs, 0, true}});
  LinkConfig other_links = links_of(with_tau_up(s, 0.25));
  other_links.robot_id = kOtherRobot;
  op.on_link_config(other_links, 0);
  for (TimeNs t = 0; t < 5 * kMs; t += kMs) op.end_step(t);

  const OperatorSummary o = op.summary();
  EXPECT_EQ(o.foreign_uplink_headings, 2u);
  EXPECT_EQ(o.uplink_screen.accepted, 0u);
  EXPECT_EQ(op.uplink().received(), 0u);
  EXPECT_FALSE(op.uplink().covers(0)) << "a foreign promise must not let the operator go on";
  EXPECT_EQ(ports.commands.size(), 5u) << "a foreign link configuration withholds nothing";
  EXPECT_EQ(o.commands_withheld, 0u);
  EXPECT_TRUE(ports.events.empty());
}

TEST(ForeignRobot, what_names_another_robot_changes_nothing_at_the_netem_and_is_counted) {
  Scenario s = testing::paper(0.1);
  s.run.clock = ClockMode::kLockstep;
  testing::RecordingNetemPorts ports;
  NetemNode netem(s, ports);
  for (int k = 0; k < 10; ++k) {
    netem.on_raw_heading(HeadingMessage{kOtherRobot, static_cast<std::uint64_t>(k + 1), k * kMs, {1.0, 0.0}}, k * kMs);
    netem.on_raw_command(CommandMessage{kOtherRobot, static_cast<std::uint64_t>(k + 1), k * kMs, {}}, k * kMs);
  }
  netem.on_marker(MarkerMessage{kOtherRobot, MarkerSource::kRobot, StepPromise{10 * kMs - 1, 10, true}});
  netem.on_marker(MarkerMessage{kOtherRobot, MarkerSource::kOperator, StepPromise{10 * kMs - 1, 10, true}});
  netem.advance_lockstep();

  EXPECT_EQ(netem.foreign_samples(), 22u);
  EXPECT_EQ(netem.summary().foreign_samples, 22u);
  EXPECT_EQ(netem.summary().uplink.received, 0u);
  EXPECT_EQ(netem.summary().downlink.received, 0u);
  EXPECT_EQ(ports.offers, 0u);
  EXPECT_TRUE(ports.markers.empty());
  EXPECT_TRUE(ports.uplinks.empty() && ports.loopbacks.empty() && ports.downlinks.empty());
  EXPECT_FALSE(netem.lockstep_finished());

  // In real time, another robot's RunStart does not start the service either.
  Scenario rt = testing::paper(0.1);
  testing::RecordingNetemPorts rt_ports;
  NetemNode realtime(rt, rt_ports);
  EXPECT_FALSE(realtime.on_run_start(RunStart{kOtherRobot, 0, 100 * kMs, 300 * kMs, 0}, 0));
  EXPECT_FALSE(realtime.started());
  EXPECT_TRUE(rt_ports.link_configs.empty());
  EXPECT_EQ(realtime.foreign_samples(), 1u);
}

}  // namespace
}  // namespace ddmr::core
