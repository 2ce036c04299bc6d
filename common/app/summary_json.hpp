#pragma once
// The end-of-run reports as JSON: <node>_summary.json of the processes (core/nodes/
// node_reports.hpp) and the simulator's summary.json (core::SimulationSummary). Tests and
// scripts read these files, never the wording of a log line.
//
// Conventions: an empty optional is null; a non-finite double is null too (JSON has no
// infinity: an infinite delay margin is written null); modes by their to_string name;
// times in ns carry the unit in their key (min_ns, period_ns), the rest is in the units
// node_reports.hpp gives. Doubles are printed in their shortest round-trip form.
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "core/base/time.hpp"
#include "core/nodes/node_reports.hpp"
#include "core/record/run_recorder.hpp"

namespace ddmr::core {

// Found by argument-dependent lookup: `nlohmann::json j = summary;` works for each.
void to_json(nlohmann::json& j, RobotMode m);
void to_json(nlohmann::json& j, const ScreenCounts& c);  // with "rejected": the total
void to_json(nlohmann::json& j, const LinkStats& s);
void to_json(nlohmann::json& j, const LoopTiming::Report& r);
void to_json(nlohmann::json& j, const ClockOffset& o);
void to_json(nlohmann::json& j, const UnexpectedWriters& u);
void to_json(nlohmann::json& j, const StreamHealth& h);
void to_json(nlohmann::json& j, const RobotSummary& s);
void to_json(nlohmann::json& j, const NetemSummary& s);
void to_json(nlohmann::json& j, const OperatorSummary& s);
// Flat, the stability report's figures at top level (tau, tau_max, delay_margin,
// crossing_frequency, rightmost_root_real, rightmost_root_imag): summary.json's keys.
void to_json(nlohmann::json& j, const SimulationSummary& s);

}  // namespace ddmr::core

namespace ddmr::app {

// The value, or null when it is empty.
template <typename T>
nlohmann::json or_null(const std::optional<T>& v) {
  return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
}

// Writes `j` (indented, newline-terminated) to `path`; throws std::runtime_error naming
// the path when the file cannot be opened or written.
void write_json_file(const std::string& path, const nlohmann::json& j);

// Where each process writes its report. A robot that joined a run in progress at `join`
// (> 0) writes robot_summary.joined-<ms>ms.json beside its robot_log.joined-<ms>ms.csv,
// so that a restart keeps the first robot's report.
std::string robot_summary_path(const std::string& output, core::TimeNs join);
std::string netem_summary_path(const std::string& output);     // in each served robot's folder
std::string operator_summary_path(const std::string& output);  // summary.json

}  // namespace ddmr::app
