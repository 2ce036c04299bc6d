#include "run_summary.hpp"

#include <fmt/format.h>

#include <algorithm>

#include "app/summary_json.hpp"
#include "core/design/design.hpp"
#include "dds/conversions.hpp"

namespace ddmr::op {

namespace {
void print_timing(const char* who, double period_ns, std::uint64_t samples, std::uint64_t missed, double min,
                  double mean, double sd, double p99, double max) {
  fmt::print("  {:<8} loop timing (period {:.0f} us): min {:.1f} us, mean {:.1f} us, sd {:.1f} us, p99 {:.1f} us, "
             "max {:.1f} us, missed {} of {} deadlines\n",
             who, period_ns / 1e3, min / 1e3, mean / 1e3, sd / 1e3, p99 / 1e3, max / 1e3, missed, samples);
}

// The netem's statistics as the recorder last received them, under summary_json.hpp's
// keys; the wire carries no late_copies, duplicate_offers nor release_errors. Null if none came.
nlohmann::json link_stats_json(const ::ddmr::LinkStats* st) {
  if (st == nullptr) return nullptr;
  return {{"received", st->received()},
          {"delivered", st->delivered()},
          {"lost", st->lost()},
          {"late", st->late()},
          {"duplicated", st->duplicated()},
          {"reordered", st->reordered()},
          {"truncated", st->truncated()},
          {"release_error_min_ns", st->release_error_min_ns()},
          {"release_error_mean_ns", st->release_error_mean_ns()},
          {"release_error_p99_ns", st->release_error_p99_ns()},
          {"release_error_max_ns", st->release_error_max_ns()}};
}

// summary.json: the run's figures (the recorder's) at top level, the operator's own report,
// the netem's latest link statistics and both loops' timing (null in lockstep).
void write_summary_json(const core::Scenario& s, const Recorder& rec, const core::OperatorSummary& own,
                        double wall_seconds) {
  const core::SimulationSummary& r = rec.summary();
  nlohmann::json j;
  j["scenario"] = s.name;
  j["clock"] = s.run.clock == core::ClockMode::kLockstep ? "lockstep" : "real time";
  j["duration"] = s.duration;
  j["tau"] = s.links.total();
  j["tau_up"] = s.links.tau_up;
  j["tau_down"] = s.links.tau_down;
  j["tau_max"] = core::tau_max(s.design);
  j["max_abs_err_y1"] = r.max_abs_err_y1;
  j["max_abs_err_y2"] = r.max_abs_err_y2;
  j["peak_voltage"] = r.peak_voltage;
  j["peak_current"] = r.peak_current;
  j["robot_rows"] = rec.robot_rows();
  j["wall_seconds"] = wall_seconds;
  j["missed_deadlines_operator"] = own.loop_timing ? own.loop_timing->missed : 0;
  j["operator"] = own;
  j["links"] = {{"uplink", link_stats_json(rec.latest_stats(0))},
                {"loopback", link_stats_json(rec.latest_stats(1))},
                {"downlink", link_stats_json(rec.latest_stats(2))}};
  std::optional<core::LoopTiming::Report> robot_timing;
  for (const auto& t : rec.timings()) {
    if (t.node() == static_cast<std::uint8_t>(dds::TimingNode::kRobot)) robot_timing = dds::from_wire(t);  // the latest
  }
  j["loop_timing"] = {{"operator", app::or_null(own.loop_timing)}, {"robot", app::or_null(robot_timing)}};
  app::write_json_file(app::operator_summary_path(s.output), j);
}
}  // namespace

void write_summary(const core::Scenario& s, const Recorder& rec, const core::OperatorSummary& own,
                   double wall_seconds) {
  const core::SimulationSummary& r = rec.summary();
  const char* clock = s.run.clock == core::ClockMode::kLockstep ? "lockstep" : "real time";
  fmt::print("operator: {}, {}, {:.3f} s in {:.3f} s wall ({:.1f}x real time)\n", s.name, clock, s.duration,
             wall_seconds, s.duration / std::max(wall_seconds, 1e-9));
  fmt::print("  tau = {:.4f} s (up {:.4f}, down {:.4f}), tau_max = {:.6f} s\n", s.links.total(), s.links.tau_up,
             s.links.tau_down, core::tau_max(s.design));
  fmt::print("  max |y2 - y_m|      = {:.3e} rad\n", r.max_abs_err_y2);
  fmt::print("  max |y1 - y1_model| = {:.3e} m/s\n", r.max_abs_err_y1);
  fmt::print("  peak |V| = {:.3f} V   peak |i| = {:.3f} A   ({} robot rows recorded)\n", r.peak_voltage,
             r.peak_current, rec.robot_rows());
  const char* names[] = {"uplink", "loopback", "downlink"};
  for (std::uint8_t link = 0; link < 3; ++link) {
    if (const ::ddmr::LinkStats* st = rec.latest_stats(link)) {
      fmt::print("  {:<8} received {} delivered {} lost {} late {} duplicated {} reordered {}", names[link],
                 st->received(), st->delivered(), st->lost(), st->late(), st->duplicated(), st->reordered());
      if (st->delivered() > 0 && s.run.clock == core::ClockMode::kRealTime) {
        fmt::print("; release error p99 {:.1f} us max {:.1f} us", static_cast<double>(st->release_error_p99_ns()) / 1e3,
                   static_cast<double>(st->release_error_max_ns()) / 1e3);
      }
      fmt::print("\n");
    }
  }
  const core::LoopTiming::Report timing = own.loop_timing.value_or(core::LoopTiming::Report{});
  if (timing.samples > 0) {
    print_timing("operator", static_cast<double>(timing.period), timing.samples, timing.missed, timing.min_ns,
                 timing.mean_ns, timing.stddev_ns, timing.p99_ns, timing.max_ns);
  }
  for (const auto& t : rec.timings()) {
    print_timing(t.node() == 0 ? "robot" : "operator", static_cast<double>(t.period_ns()), t.samples(), t.missed(),
                 static_cast<double>(t.err_min_ns()), t.err_mean_ns(), t.err_stddev_ns(),
                 static_cast<double>(t.err_p99_ns()), static_cast<double>(t.err_max_ns()));
  }
  fmt::print("  uplink headings {}\n", core::describe(own.uplink_screen));
  fmt::print("  ignored {} uplink headings for other robot ids\n", own.foreign_uplink_headings);
  fmt::print("  {} uplink headings from unexpected writers ({})\n", own.unexpected_uplink_headings.samples,
             own.unexpected_uplink_headings.refused ? "refused" : "used: plain DDS");
  if (own.rebuilds.late_samples > 0) {
    fmt::print("  uplink model hold: {} headings arrived too late to rebuild from\n", own.rebuilds.late_samples);
  }
  if (own.commands_withheld > 0) {
    fmt::print("  withheld {} commands (link configuration refused)\n", own.commands_withheld);
  }
  std::fflush(stdout);
  write_summary_json(s, rec, own, wall_seconds);
}

}  // namespace ddmr::op
