#pragma once
// Recording ports for the node cores (every message, event and marker kept in order),
// the paper scenario shortened, and a direct wiring of one robot and one operator with
// ideal links (each consumer holds by stamp itself, as it does behind the netem).
#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/config/run_timing.hpp"
#include "core/config/scenario_yaml.hpp"
#include "core/nodes/netem_node.hpp"
#include "core/nodes/operator_node.hpp"
#include "core/nodes/robot_node.hpp"

namespace ddmr::core::testing {

constexpr TimeNs kMs = 1'000'000;
constexpr TimeNs kSecond = 1'000 * kMs;

// The paper scenario (tau_up 0.3 s, tau_down 0, 1 kHz sensor and operator, 10 kHz
// inner loop), `duration` long.
inline Scenario paper(double duration = 0.5) {
  Scenario s = load_scenario(DDMR_SOURCE_DIR "/deploy/scenarios/paper.yaml");
  s.duration = duration;
  return s;
}

inline std::size_t count_kind(const std::vector<Event>& events, const std::string& kind) {
  std::size_t n = 0;
  for (const Event& e : events) n += e.kind == kind ? 1 : 0;
  return n;
}

inline bool any_event_says(const std::vector<Event>& events, const std::string& kind, const std::string& text) {
  for (const Event& e : events) {
    if (e.kind == kind && e.message.find(text) != std::string::npos) return true;
  }
  return false;
}

struct RecordingRobotPorts final : RobotPorts {
  struct Telemetry {
    TimeNs t;
    RobotMode mode;
    double w1;   // [m/s] in use
    double phi;  // [rad] the plant's heading
    bool operator==(const Telemetry& o) const { return t == o.t && mode == o.mode && w1 == o.w1 && phi == o.phi; }
  };
  std::vector<HeadingMessage> headings;
  std::vector<Telemetry> telemetry_rows;
  std::vector<StepPromise> markers;
  std::vector<Event> events;
  std::vector<std::pair<TimeNs, Watchdog::Transition>> mode_changes;

  void heading(const HeadingMessage& m) override { headings.push_back(m); }
  void telemetry(const RobotReport& r, const DelayedHeading&) override {
    telemetry_rows.push_back({r.t, r.mode, r.w1, r.phi});
  }
  void marker(const StepPromise& p) override { markers.push_back(p); }
  void event(const Event& e) override { events.push_back(e); }
  void mode_changed(TimeNs t, const Watchdog::Transition& c) override { mode_changes.emplace_back(t, c); }
};

struct RecordingOperatorPorts final : OperatorPorts {
  std::vector<CommandMessage> commands;
  std::vector<TimeNs> telemetry_ticks, model_ticks;
  std::vector<StepPromise> markers;
  std::vector<Event> events;

  void command(const CommandMessage& c) override { commands.push_back(c); }
  void telemetry(TimeNs t, const OuterLayerOutput&, const DelayedHeading&) override { telemetry_ticks.push_back(t); }
  void model_tick(TimeNs t, const OuterLayerOutput&) override { model_ticks.push_back(t); }
  void marker(const StepPromise& p) override { markers.push_back(p); }
  void event(const Event& e) override { events.push_back(e); }
};

struct RecordingNetemPorts final : NetemPorts {
  std::vector<HeadingMessage> uplinks, loopbacks;
  std::vector<CommandMessage> downlinks;
  std::vector<std::pair<MarkerSource, StepPromise>> markers;
  std::vector<LinkConfig> link_configs;
  std::vector<Event> events;
  std::size_t stats_rows = 0, offers = 0;

  void uplink(const HeadingMessage& m) override { uplinks.push_back(m); }
  void loopback(const HeadingMessage& m) override { loopbacks.push_back(m); }
  void downlink(const CommandMessage& c) override { downlinks.push_back(c); }
  void marker(MarkerSource link, const StepPromise& p) override { markers.emplace_back(link, p); }
  void link_config(const LinkConfig& c) override { link_configs.push_back(c); }
  void stats(LinkId, TimeNs, const LinkStats&) override { ++stats_rows; }
  void event(const Event& e) override { events.push_back(e); }
  void offered(TimeNs, LinkId, int, TimeNs) override { ++offers; }

  std::vector<StepPromise> markers_of(MarkerSource link) const {
    std::vector<StepPromise> out;
    for (const auto& [l, p] : markers) {
      if (l == link) out.push_back(p);
    }
    return out;
  }
};

// One robot and one operator wired directly, step by step on their common 1 ms period:
// the robot's heading of t to both, the operator's tick of t, then the robot's inner
// steps of [t, t + 1 ms). Both consumers hold each sample until stamp + its tau, so
// this is the loop behind a perfect netem. `feed_loopback(t)` decides whether the
// heading of t reaches the robot (a loop-back that stops and comes back).
struct DirectLoop {
  explicit DirectLoop(const Scenario& s, TimeNs robot_join = 0, TimeNs operator_join = 0)
      : scenario(s),
        timing(resolve_timing(s)),
        robot(s, robot_ports, robot_join),
        op(s, operator_ports, operator_join) {
    EXPECT_EQ(timing.sensor, timing.outer) << "DirectLoop steps robot and operator together";
    next = std::max(robot_join, operator_join);
    if (operator_join > 0) op.catch_up();
  }

  // Steps every period with t < until (and < the run's end).
  void run_until(TimeNs until) {
    for (; next < until && next < timing.end; next += timing.sensor) step(next);
  }

  void step(TimeNs t) {
    const std::size_t before = robot_ports.headings.size();
    robot.begin_step(t);
    for (std::size_t i = before; i < robot_ports.headings.size(); ++i) {
      const HeadingMessage& h = robot_ports.headings[i];
      op.on_uplink_heading(h, now_of(t));
      if (!feed_loopback || feed_loopback(h.stamp)) robot.on_loopback_heading(h, now_of(t));
    }
    const std::size_t commands = operator_ports.commands.size();
    op.end_step(t);
    for (std::size_t i = commands; i < operator_ports.commands.size(); ++i) {
      robot.on_command(operator_ports.commands[i], now_of(t));
    }
    robot.end_step(t);
  }

  RobotMode mode() const { return robot.summary().final_mode; }
  // The mode in the telemetry row of t (the record rate is the sensor rate here).
  RobotMode mode_at(TimeNs t) const {
    for (const auto& row : robot_ports.telemetry_rows) {
      if (row.t == t) return row.mode;
    }
    ADD_FAILURE() << "no telemetry row at t = " << t;
    return RobotMode::kClosedLoop;
  }
  // The first telemetry row at or after `from` in `mode`, or -1.
  TimeNs first_in(RobotMode mode, TimeNs from = 0) const {
    for (const auto& row : robot_ports.telemetry_rows) {
      if (row.t >= from && row.mode == mode) return row.t;
    }
    return -1;
  }
  std::optional<TimeNs> now_of(TimeNs t) const { return realtime ? std::optional<TimeNs>(t) : std::nullopt; }

  Scenario scenario;
  RunTiming timing;
  RecordingRobotPorts robot_ports;
  RecordingOperatorPorts operator_ports;
  RobotNode robot;
  OperatorNode op;
  TimeNs next = 0;
  bool realtime = false;  // pass `now` to the screens (the samples are received at once)
  std::function<bool(TimeNs stamp)> feed_loopback;
};

}  // namespace ddmr::core::testing
