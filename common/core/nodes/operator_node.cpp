#include "core/nodes/operator_node.hpp"

#include "core/design/design.hpp"
#include "core/nodes/agreement.hpp"

namespace ddmr::core {

OperatorNode::OperatorNode(const Scenario& scenario, OperatorPorts& ports, TimeNs join)
    : scenario_(scenario),
      timing_(resolve_timing(scenario)),
      ports_(ports),
      station_(scenario_),
      join_(join),
      uplink_screen_(core::uplink_screen(scenario)) {
  summary_.robot_id = scenario.run.robot_id;
  summary_.clock = scenario.run.clock == ClockMode::kLockstep ? "lockstep" : "realtime";
  summary_.forced_beyond_tau_max = scenario.links.total() >= tau_max(scenario.design);
  if (join > 0) summary_.joined_at = to_seconds(join);
}

void OperatorNode::emit(TimeNs t, Severity severity, const char* kind, const std::string& message) {
  ports_.event(Event{t, severity, kind, message});
}

void OperatorNode::announce_forced_engagement() {
  if (!summary_.forced_beyond_tau_max) return;
  emit(0, Severity::kWarning, "forced_beyond_tau_max",
       "engaging with tau = " + std::to_string(scenario_.links.total()) + " s >= tau_max = " +
           std::to_string(tau_max(scenario_.design)) + " s (--force): the loop is unstable");
}

void OperatorNode::on_uplink_heading(const HeadingMessage& m, std::optional<TimeNs> now) {
  if (m.robot_id != summary_.robot_id) {
    ++summary_.foreign_uplink_headings;
    return;
  }
  uplink_.on_samples(1);
  const Rejection verdict = uplink_screen_.check(m.stamp, m.sample, now);
  if (verdict == Rejection::kNone) {
    station_.receive_heading(m.stamp, m.sample);
    return;
  }
  // Counted by the screen; reported the first time and then every 1000th.
  const std::uint64_t n = uplink_screen_.counts().rejected();
  if (n == 1 || n % 1000 == 0) {
    emit(m.stamp, Severity::kWarning, "sample_rejected",
         "uplink heading stamped " + std::to_string(to_seconds(m.stamp)) + " s rejected (" + to_string(verdict) +
             "); " + std::to_string(n) + " rejected so far");
  }
}

void OperatorNode::on_marker(const MarkerMessage& m) {
  if (m.robot_id == summary_.robot_id && m.source == MarkerSource::kUplink) uplink_.on_promise(m.promise);
}

// A netem restarted with other delays would break the loop the design was checked for.
void OperatorNode::on_link_config(const LinkConfig& c, TimeNs t) {
  if (c.robot_id != summary_.robot_id) return;
  if (auto change = link_change(scenario_, c)) {
    refusal_ = std::move(change);
    emit(t, Severity::kError, "config_mismatch", *refusal_ + "; withholding commands");
  } else if (refusal_) {
    refusal_.reset();
    emit(t, Severity::kInfo, "config_mismatch", "the netem's delays are the engaged ones again; sending commands");
  }
}

void OperatorNode::catch_up() {
  for (TimeNs t = 0; t < join_; t += timing_.outer) ports_.model_tick(t, station_.tick(t));
}

void OperatorNode::end_step(TimeNs t) {
  const OuterLayerOutput out = station_.tick(t);
  if (refusal_) {
    ++summary_.commands_withheld;
  } else {
    ports_.command(CommandMessage{summary_.robot_id, ++command_seq_, t, out.command, out.r, out.y_m, out.g});
  }
  ports_.telemetry(t, out, station_.last_heading());
  promise_ = StepPromise{t + timing_.outer - 1, command_seq_, t + timing_.outer >= timing_.end};
}

OperatorSummary OperatorNode::summary() const {
  OperatorSummary s = summary_;
  s.uplink_screen = uplink_screen_.counts();
  s.commands_sent = command_seq_;
  s.rebuilds = station_.rebuild_counts();
  return s;
}

}  // namespace ddmr::core
