// Faults in the in-process closed loop: scheduled link outages and late bursts drive the
// robot's safe mode (stop, hold, bumpless re-engagement), and the loop tracks its model
// again afterwards. The same episodes drive the netem process (integration tests).
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "core/config/scenario_yaml.hpp"
#include "core/nodes/simulation.hpp"

namespace ddmr::core {
namespace {

Scenario paper() { return load_scenario(DDMR_SOURCE_DIR "/deploy/scenarios/paper.yaml"); }

struct FaultRun {
  SimulationSummary summary;
  std::vector<RecordRow> rows;
  std::vector<std::pair<double, Watchdog::Transition>> changes;
  // max |f(row)| over rows with a <= time < b
  template <typename F>
  double max_over(double a, double b, F f) const {
    double m = 0.0;
    for (const RecordRow& r : rows) {
      if (r.time >= a && r.time < b) m = std::max(m, std::abs(f(r)));
    }
    return m;
  }
};

FaultRun run(const Scenario& s) {
  FaultRun r;
  SimulationHooks hooks;
  hooks.on_record = [&r](const RecordRow& row) { r.rows.push_back(row); };
  hooks.on_mode_change = [&r](TimeNs t, const Watchdog::Transition& c) { r.changes.emplace_back(to_seconds(t), c); };
  r.summary = simulate(s, hooks);
  return r;
}

// The paper scenario over 20 s with a 1 s outage of `link` from 3 s, and a heading step
// at 3.6 s that the operator makes while the robot is stopped.
Scenario outage_of(ImpairmentParams LinkDelays::*link) {
  Scenario s = paper();
  s.duration = 20.0;
  LinkEpisode e;
  e.kind = LinkEpisode::Kind::kOutage;
  e.start = 3.0;
  e.duration = 1.0;
  (s.links.*link).episodes.push_back(e);
  s.commands.heading.steps.push_back({3.6, 1.5});
  s.validate();
  return s;
}

std::string sequence(const FaultRun& r) {
  std::string out;
  for (const auto& [t, c] : r.changes) out += std::string(out.empty() ? "" : " ") + to_string(c.to);
  return out;
}

TEST(FaultsClosedLoop, no_fault_no_mode_change_even_with_loss_and_jitter) {
  Scenario s = paper();
  s.links.uplink.delay = 0.1;
  s.links.uplink.jitter = 0.08;
  s.links.uplink.loss_model = LossModel::kBernoulli;
  s.links.uplink.loss = 0.01;
  s.links.loopback = s.links.uplink;
  const FaultRun r = run(s);
  EXPECT_EQ(r.summary.mode_changes, 0);
  EXPECT_LT(r.summary.max_abs_err_y2, 1e-4);
}

TEST(FaultsClosedLoop, an_uplink_outage_stops_the_robot_and_it_re_engages_bumplessly_and_tracks_again) {
  const Scenario s = outage_of(&LinkDelays::uplink);
  const FaultRun r = run(s);
  ASSERT_TRUE(r.summary.all_finite);
  EXPECT_EQ(sequence(r), "grace stopping stopped closed_loop");
  ASSERT_EQ(r.changes.size(), 4u);
  // The operator's last heading (stamped 3.0 s - 1 ms) is due at 3.3 s; its commands say so
  // at once (tau_down = 0): late by more than 50 ms from 3.350 s.
  EXPECT_NEAR(r.changes[0].first, 3.350, 0.002);
  EXPECT_NE(r.changes[0].second.cause.find("uplink"), std::string::npos) << r.changes[0].second.cause;
  EXPECT_NEAR(r.changes[1].first, 3.550, 0.002);  // grace 0.2 s
  EXPECT_NEAR(r.changes[2].first, 4.100, 0.002);  // 0.55 m/s at 1 m/s^2
  // Back: the heading stamped 4.0 s reaches the operator at 4.3 s; on time for 0.2 s.
  EXPECT_NEAR(r.changes[3].first, 4.500, 0.002);

  // Nearly at rest when it re-engages (the velocity loop lags the ramp by 0.2 s).
  EXPECT_LT(r.max_over(4.45, 4.5, [](const RecordRow& x) { return x.y1; }), 0.03);
  EXPECT_LE(r.summary.peak_voltage, s.safety.voltage_limit);
  EXPECT_EQ(r.summary.reengagements, 1);
  // The stated bound: at most 0.01 V per inner period through the transfer (measured
  // 0.0009 V; the paper's own command step takes 0.17 V in one period).
  EXPECT_LT(r.summary.max_reengage_voltage_step, 0.01);
  // Then the loop's own modes (rightmost root -1.17 1/s at tau = 0.3 s) close the 0.3 rad
  // gap the operator's step opened: 1e-4 rad within 6 to 16 s after re-engaging.
  EXPECT_GT(r.max_over(4.5, 5.0, [](const RecordRow& x) { return x.err_y2; }), 0.2);
  EXPECT_LT(r.max_over(12.0, 20.0, [](const RecordRow& x) { return x.err_y2; }), 2e-3);
  EXPECT_LT(r.max_over(16.0, 20.0, [](const RecordRow& x) { return x.err_y2; }), 3e-4);
  EXPECT_LT(r.max_over(16.0, 20.0, [](const RecordRow& x) { return x.err_y1; }), 1e-6);
}

TEST(FaultsClosedLoop, without_the_bumpless_transfer_the_same_re_engagement_breaks_the_voltage_bound) {
  Scenario s = outage_of(&LinkDelays::uplink);
  s.safety.reengage_time = 1e-4;  // one inner period: a plain switch
  const FaultRun r = run(s);
  EXPECT_GT(r.summary.max_reengage_voltage_step, 0.01);
}

TEST(FaultsClosedLoop, loop_back_and_downlink_outages_are_each_named_as_the_cause) {
  const FaultRun loopback = run(outage_of(&LinkDelays::loopback));
  ASSERT_FALSE(loopback.changes.empty());
  EXPECT_NE(loopback.changes[0].second.cause.find("delayed heading"), std::string::npos);
  EXPECT_NEAR(loopback.changes[0].first, 3.350, 0.002);
  EXPECT_EQ(sequence(loopback), "grace stopping stopped closed_loop");

  const FaultRun downlink = run(outage_of(&LinkDelays::downlink));
  ASSERT_FALSE(downlink.changes.empty());
  EXPECT_NE(downlink.changes[0].second.cause.find("commands"), std::string::npos);
  EXPECT_NEAR(downlink.changes[0].first, 3.051, 0.002);
  EXPECT_EQ(sequence(downlink), "grace stopping stopped closed_loop");
  for (const FaultRun* r : {&loopback, &downlink}) {
    EXPECT_LT(r->summary.max_reengage_voltage_step, 0.01);
    EXPECT_LT(r->max_over(16.0, 20.0, [](const RecordRow& x) { return x.err_y2; }), 3e-4);
  }
}

TEST(FaultsClosedLoop, a_short_gap_is_bridged_by_the_grace_period_without_a_stop) {
  Scenario s = paper();
  LinkEpisode e;
  e.start = 2.0;
  e.duration = 0.15;  // late by up to 150 ms: grace, then on time again
  s.links.uplink.episodes.push_back(e);
  const FaultRun r = run(s);
  EXPECT_EQ(sequence(r), "grace closed_loop");
  EXPECT_LT(r.summary.max_abs_err_y2, 1e-4);  // at rest, extrapolation holds
}

TEST(FaultsClosedLoop, a_late_burst_drops_exactly_the_samples_it_delays_beyond_the_hold) {
  Scenario s = paper();
  LinkEpisode e;
  e.kind = LinkEpisode::Kind::kDelay;
  e.start = 2.0;
  e.duration = 0.5;
  e.extra_delay = 0.4;  // beyond the uplink's 0.3 s hold: every sample of the burst is late
  s.links.uplink.episodes.push_back(e);
  const FaultRun r = run(s);
  EXPECT_EQ(r.summary.uplink.late, 500u);  // the samples stamped in [2.0, 2.5) at 1 kHz
  EXPECT_EQ(r.summary.uplink.lost, 0u);
  EXPECT_EQ(r.summary.loopback.late, 0u);
  ASSERT_TRUE(r.summary.all_finite);
  // The operator's heading is late from 2.35 s: the stop begins at 2.55 s and is cut short
  // at 3.0 s (on time again from 2.8 s), before the robot is at rest.
  EXPECT_EQ(sequence(r), "grace stopping closed_loop");
  EXPECT_LE(r.summary.peak_voltage, s.safety.voltage_limit);
  EXPECT_LT(r.summary.max_reengage_voltage_step, 0.01);
}

// The simulator screens what it delivers exactly as the processes do (stations.hpp):
// a bound that every command breaks starves the robot of commands, and it stops, as
// the robot process does.
TEST(FaultsClosedLoop, the_simulator_rejects_the_samples_the_robot_process_rejects) {
  Scenario s = paper();
  s.duration = 1.0;
  const FaultRun clean = run(s);
  for (const ScreenCounts* c :
       {&clean.summary.uplink_screen, &clean.summary.loopback_screen, &clean.summary.downlink_screen}) {
    EXPECT_EQ(c->rejected(), 0u);
    EXPECT_GT(c->accepted, 0u);
  }
  EXPECT_EQ(clean.summary.downlink_screen.accepted, 1000u);  // one command per ms

  ASSERT_GT(std::abs(clean.rows.front().w2_tilde), 1e-3);
  s.safety.screen.max_abs_heading_command = 1e-3;  // [rad] below every command of the run
  const FaultRun starved = run(s);
  EXPECT_EQ(starved.summary.downlink_screen.accepted, 0u);
  EXPECT_EQ(starved.summary.downlink_screen.out_of_range, 1000u);
  EXPECT_EQ(starved.summary.loopback_screen.rejected(), 0u);
  EXPECT_EQ(starved.summary.final_mode, RobotMode::kStopped);
  EXPECT_TRUE(starved.summary.all_finite);
}

}  // namespace
}  // namespace ddmr::core
