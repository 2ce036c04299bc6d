#include "app/summary_json.hpp"

#include <fstream>
#include <stdexcept>

namespace ddmr::core {

using nlohmann::json;

void to_json(json& j, RobotMode m) { j = to_string(m); }

void to_json(json& j, const ScreenCounts& c) {
  j = json{{"accepted", c.accepted}, {"rejected", c.rejected()}, {"non_finite", c.non_finite},
           {"out_of_range", c.out_of_range}, {"future", c.future}, {"stale", c.stale},
           {"duplicate", c.duplicate}};
}

void to_json(json& j, const LinkStats& s) {
  j = json{{"received", s.received},
           {"delivered", s.delivered},
           {"lost", s.lost},
           {"late", s.late},
           {"late_copies", s.late_copies},
           {"duplicated", s.duplicated},
           {"duplicate_offers", s.duplicate_offers},
           {"reordered", s.reordered},
           {"truncated", s.truncated},
           {"release_errors", s.release_errors},
           {"release_error_min_ns", s.release_error_min},
           {"release_error_mean_ns", s.release_error_mean},
           {"release_error_p99_ns", s.release_error_p99},
           {"release_error_max_ns", s.release_error_max},
           {"released_past_gate", s.released_past_gate},
           {"past_gate_came_in_late", s.past_gate_came_in_late}};
}

void to_json(json& j, const PastGateRelease& r) {
  j = json{{"stamp_ns", r.stamp},
           {"scheduled_ns", r.scheduled},
           {"actual_ns", r.actual},
           {"came_in_late", r.came_in_late}};
}

void to_json(json& j, const SlowRelease& r) { j = json{{"scheduled_ns", r.scheduled}, {"error_ns", r.error}}; }

void to_json(json& j, const LoopTiming::Report& r) {
  j = json{{"period_ns", r.period}, {"samples", r.samples},     {"missed", r.missed},
           {"min_ns", r.min_ns},    {"mean_ns", r.mean_ns},     {"stddev_ns", r.stddev_ns},
           {"p99_ns", r.p99_ns},    {"max_ns", r.max_ns}};
}

void to_json(json& j, const ClockOffset& o) {
  j = json{{"n", o.n}, {"min_ns", o.min}, {"mean_ns", o.mean}, {"max_ns", o.max}};
}

void to_json(json& j, const UnexpectedWriters& u) { j = json{{"samples", u.samples}, {"refused", u.refused}}; }

void to_json(json& j, const StreamHealth& h) {
  j = json{{"deadlines_missed", h.deadlines_missed}, {"writers_lost", h.writers_lost},
           {"samples_lost", h.samples_lost}};
}

void to_json(json& j, const RebuildCounts& n) {
  j = json{{"late_samples", n.late_samples}, {"late_commands", n.late_commands}, {"foreign_models", n.foreign_models}};
}

void to_json(json& j, const RobotSummary& s) {
  j = json{{"robot_id", s.robot_id},
           {"clock", s.clock},
           {"heading_samples_sent", s.heading_samples_sent},
           {"telemetry_rows", s.telemetry_rows},
           {"telemetry_samples", s.telemetry_samples},
           {"non_finite_steps", s.non_finite_steps},
           {"lockstep_waits", s.lockstep_waits},
           {"saturated_steps", s.saturated_steps},
           {"voltage_limit", s.voltage_limit},
           {"loopback_screen", s.loopback_screen},
           {"downlink_screen", s.downlink_screen},
           {"foreign_loopback_headings", s.foreign_loopback_headings},
           {"foreign_commands", s.foreign_commands},
           {"joined_at", app::or_null(s.joined_at)},
           {"ignored_before_join", s.ignored_before_join},
           {"mode_changes", s.mode_changes},
           {"stops", s.stops},
           {"reengagements", s.reengagements},
           {"final_mode", s.final_mode},
           {"config_refusals", s.config_refusals},
           {"rebuilds", s.rebuilds},
           {"loop_timing", app::or_null(s.loop_timing)},
           {"dds", s.dds},
           {"unexpected_loopback_headings", s.unexpected_loopback_headings},
           {"unexpected_commands", s.unexpected_commands}};
}

void to_json(json& j, const NetemSummary& s) {
  j = json{{"robot_id", s.robot_id},
           {"clock", s.clock},
           {"uplink", s.uplink},
           {"loopback", s.loopback},
           {"downlink", s.downlink},
           {"past_gate",
            {{"uplink", s.uplink_past_gate}, {"loopback", s.loopback_past_gate}, {"downlink", s.downlink_past_gate}}},
           {"slowest_releases",
            {{"uplink", s.uplink_slowest}, {"loopback", s.loopback_slowest}, {"downlink", s.downlink_slowest}}},
           {"epoch_steady_ns", app::or_null(s.epoch)},
           {"clock_offset", s.clock_offset},
           {"joined_at", app::or_null(s.joined_at)},
           {"foreign_samples", s.foreign_samples},
           {"unexpected_raw_headings", s.unexpected_raw_headings},
           {"unexpected_raw_commands", s.unexpected_raw_commands}};
}

void to_json(json& j, const OperatorSummary& s) {
  j = json{{"robot_id", s.robot_id},
           {"clock", s.clock},
           {"uplink_screen", s.uplink_screen},
           {"foreign_uplink_headings", s.foreign_uplink_headings},
           {"commands_sent", s.commands_sent},
           {"commands_withheld", s.commands_withheld},
           {"joined_at", app::or_null(s.joined_at)},
           {"forced_beyond_tau_max", s.forced_beyond_tau_max},
           {"rebuilds", s.rebuilds},
           {"loop_timing", app::or_null(s.loop_timing)},
           {"unexpected_uplink_headings", s.unexpected_uplink_headings}};
}

void to_json(json& j, const SimulationSummary& s) {
  const StabilityReport& st = s.stability;
  j = json{{"duration", s.duration},
           {"inner_steps", s.inner_steps},
           {"tau", st.tau},
           {"tau_max", st.tau_max},
           {"delay_margin", st.margin.tau},  // null when infinite (no crossing at any delay)
           {"crossing_frequency", st.margin.frequency},
           {"rightmost_root_real", st.rightmost_root.real()},
           {"rightmost_root_imag", st.rightmost_root.imag()},
           {"max_abs_err_y1", s.max_abs_err_y1},
           {"max_abs_err_y2", s.max_abs_err_y2},
           {"peak_voltage", s.peak_voltage},
           {"peak_current", s.peak_current},
           {"peak_wheel_speed", s.peak_wheel_speed},
           {"all_finite", s.all_finite},
           {"saturated_steps", s.saturated_steps},
           {"mode_changes", s.mode_changes},
           {"reengagements", s.reengagements},
           {"final_mode", s.final_mode},
           {"max_voltage_step", s.max_voltage_step},
           {"max_reengage_voltage_step", s.max_reengage_voltage_step},
           {"uplink_screen", s.uplink_screen},
           {"loopback_screen", s.loopback_screen},
           {"downlink_screen", s.downlink_screen},
           {"uplink", s.uplink},
           {"loopback", s.loopback},
           {"downlink", s.downlink}};
}

}  // namespace ddmr::core

namespace ddmr::app {

void write_json_file(const std::string& path, const nlohmann::json& j) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error("cannot open " + path + " for writing");
  out << j.dump(2) << '\n';
  out.close();
  if (!out) throw std::runtime_error("writing " + path + " failed");
}

std::string robot_summary_path(const std::string& output, core::TimeNs join) {
  if (join == 0) return output + "/robot_summary.json";
  return output + "/robot_summary.joined-" + std::to_string(join / 1'000'000) + "ms.json";
}

std::string netem_summary_path(const std::string& output) { return output + "/netem_summary.json"; }

std::string operator_summary_path(const std::string& output) { return output + "/summary.json"; }

}  // namespace ddmr::app
