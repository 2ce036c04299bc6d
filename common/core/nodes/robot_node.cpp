#include "core/nodes/robot_node.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/nodes/agreement.hpp"

namespace ddmr::core {

namespace {
// The bumpless transfer is over, to 0.7 %, after 5 of its time constants.
constexpr TimeNs kTransferSpan = 5;
}  // namespace

RobotNode::RobotNode(const Scenario& scenario, RobotPorts& ports, TimeNs join)
    : scenario_(scenario),
      timing_(resolve_timing(scenario)),
      ports_(ports),
      robot_(scenario_, join),
      join_(join),
      loopback_screen_(core::loopback_screen(scenario)),
      downlink_screen_(core::downlink_screen(scenario)),
      previous_voltages_(robot_.station().control_voltages()),
      transfer_end_(std::numeric_limits<TimeNs>::min()) {
  summary_.robot_id = scenario.run.robot_id;
  summary_.clock = scenario.run.clock == ClockMode::kLockstep ? "lockstep" : "realtime";
  summary_.voltage_limit = scenario.safety.voltage_limit;
  if (join > 0) summary_.joined_at = to_seconds(join);
}

void RobotNode::announce_engagement() {
  const std::string delays = "tau_up " + std::to_string(scenario_.links.tau_up) + " s, tau_down " +
                             std::to_string(scenario_.links.tau_down) + " s, design matches the operator's";
  if (join_ > 0) {
    emit(join_, Severity::kWarning, "joined",
         "joined the run in progress at t = " + std::to_string(to_seconds(join_)) +
             " s, stopped until its inputs are on time; " + delays);
  } else {
    emit(0, Severity::kInfo, "engaged", delays);
  }
}

void RobotNode::emit(TimeNs t, Severity severity, const char* kind, const std::string& message) {
  ports_.event(Event{t, severity, kind, message});
}

// A rejected sample is already counted by its screen; it is reported as an event, the
// first one and then every 1000th, so that a flood of bad samples does not flood the log.
bool RobotNode::admitted(const SampleScreen& screen, Rejection verdict, TimeNs stamp, const char* what) {
  if (verdict == Rejection::kNone) return true;
  const std::uint64_t n = screen.counts().rejected();
  if (n == 1 || n % 1000 == 0) {
    emit(stamp, Severity::kWarning, "sample_rejected",
         std::string(what) + " stamped " + std::to_string(to_seconds(stamp)) + " s rejected (" + to_string(verdict) +
             "); " + std::to_string(n) + " rejected so far");
  }
  return false;
}

void RobotNode::on_loopback_heading(const HeadingMessage& m, std::optional<TimeNs> now) {
  if (m.robot_id != summary_.robot_id) {
    ++summary_.foreign_loopback_headings;
    return;
  }
  loopback_.on_samples(1);
  if (admitted(loopback_screen_, loopback_screen_.check(m.stamp, m.sample, now), m.stamp, "loop-back heading")) {
    robot_.station().receive_heading(m.stamp, m.sample);
  }
}

void RobotNode::on_command(const CommandMessage& m, std::optional<TimeNs> now) {
  if (m.robot_id != summary_.robot_id) {
    ++summary_.foreign_commands;
    return;
  }
  downlink_.on_samples(1);
  if (admitted(downlink_screen_, downlink_screen_.check(m.stamp, m.command, now), m.stamp, "command")) {
    robot_.station().receive_command(m.stamp, m.command);
  }
}

void RobotNode::on_marker(const MarkerMessage& m) {
  if (m.robot_id != summary_.robot_id) return;
  if (m.source == MarkerSource::kLoopback) loopback_.on_promise(m.promise);
  if (m.source == MarkerSource::kDownlink) downlink_.on_promise(m.promise);
}

void RobotNode::on_link_config(const LinkConfig& c, TimeNs t) {
  if (c.robot_id != summary_.robot_id) return;
  link_refusal_ = link_change(scenario_, c);
  if (link_refusal_) {
    ++summary_.config_refusals;
    emit(t, Severity::kError, "config_mismatch", *link_refusal_ + "; refusing it: stopping");
  }
  apply_refusals(t);
}

void RobotNode::on_design(const DesignAnnouncement& d, TimeNs t) {
  if (d.robot_id != summary_.robot_id) return;
  const auto mismatch = design_mismatch(scenario_, d);
  design_refusal_ = mismatch ? std::optional<std::string>(mismatch->what()) : std::nullopt;
  if (design_refusal_) {
    ++summary_.config_refusals;
    emit(t, Severity::kError, "config_mismatch", *design_refusal_ + "; stopping");
  }
  apply_refusals(t);
}

void RobotNode::apply_refusals(TimeNs t) {
  RobotStation& station = robot_.station();
  if (link_refusal_ || design_refusal_) {
    station.refuse(link_refusal_ ? *link_refusal_ : *design_refusal_);
  } else if (station.refused()) {
    station.lift_refusal();
    emit(t, Severity::kInfo, "config_mismatch", "the configuration in force matches again");
  }
}

void RobotNode::begin_step(TimeNs t0) {
  ports_.heading(HeadingMessage{summary_.robot_id, ++heading_seq_, t0, robot_.sense(t0)});
}

StepPromise RobotNode::promise() const {
  // After the heading of t0 the next one is at t0 + period: everything before it is sent.
  if (heading_seq_ == 0) return StepPromise{};
  const TimeNs last = join_ + static_cast<TimeNs>(heading_seq_ - 1) * timing_.sensor;
  return StepPromise{last + timing_.sensor - 1, heading_seq_, last + timing_.sensor >= timing_.end};
}

bool RobotNode::inputs_cover(TimeNs t0) const {
  // The inputs of every inner step of [t0, t1) are evaluated up to the last step (+ h/2
  // with the midpoint prediction).
  const TimeNs h = timing_.inner;
  const TimeNs t1 = std::min(t0 + timing_.sensor, timing_.end);
  const TimeNs half = scenario_.schemes.inner_loop == InnerLoopScheme::kMidpointPrediction ? h / 2 : 0;
  const TimeNs need = t0 + ((t1 - t0 - 1) / h) * h + half;
  return loopback_.covers(need) && downlink_.covers(need);
}

void RobotNode::end_step(TimeNs t0) {
  const TimeNs t1 = std::min(t0 + timing_.sensor, timing_.end);
  for (TimeNs t = t0; t < t1; t += timing_.inner) inner_step(t);
}

void RobotNode::inner_step(TimeNs t) {
  const SimulatedRobot::Step step = robot_.step(t);
  ++inner_steps_;
  if (!step.state.allFinite() || !robot_.state().allFinite() || !std::isfinite(step.control.voltages.left) ||
      !std::isfinite(step.control.voltages.right)) {
    ++summary_.non_finite_steps;
  }
  const double voltage_step = std::max(std::abs(step.control.voltages.left - previous_voltages_.left),
                                       std::abs(step.control.voltages.right - previous_voltages_.right));
  previous_voltages_ = step.control.voltages;
  max_voltage_step_ = std::max(max_voltage_step_, voltage_step);
  if (step.control.transition) report_mode_change(t, *step.control.transition);
  if (t < transfer_end_) max_reengage_voltage_step_ = std::max(max_reengage_voltage_step_, voltage_step);
  if (t % timing_.record == 0) {
    ports_.telemetry(robot_report(t, robot_.plant(), step.state, step.control), step.control.psi);
    ++summary_.telemetry_rows;
  }
}

// Every mode change is reported, with its cause.
void RobotNode::report_mode_change(TimeNs t, const Watchdog::Transition& change) {
  ++summary_.mode_changes;
  const bool to_stop = change.to == RobotMode::kStopping;
  const bool back = change.to == RobotMode::kClosedLoop && change.from != RobotMode::kGrace;
  summary_.stops += to_stop ? 1 : 0;
  if (back) {
    ++summary_.reengagements;
    transfer_end_ = t + kTransferSpan * timing_.reengage_time;
  }
  const Severity severity = change.to == RobotMode::kClosedLoop ? Severity::kInfo
                            : to_stop                           ? Severity::kError
                                                                : Severity::kWarning;
  emit(t, severity, "mode_change",
       std::string(to_string(change.from)) + " -> " + to_string(change.to) + " at t = " +
           std::to_string(to_seconds(t)) + " s: " + change.cause);
  ports_.mode_changed(t, change);
}

void RobotNode::finish() { ports_.marker(StepPromise{timing_.end, heading_seq_, true}); }

RobotSummary RobotNode::summary() const {
  RobotSummary s = summary_;
  s.heading_samples_sent = heading_seq_;
  s.saturated_steps = robot_.station().saturated_steps();
  s.rebuilds = robot_.station().rebuild_counts();
  s.loopback_screen = loopback_screen_.counts();
  s.downlink_screen = downlink_screen_.counts();
  s.ignored_before_join = robot_.station().ignored_before_join();
  s.final_mode = robot_.station().mode();
  return s;
}

}  // namespace ddmr::core
