#include "run_summary.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <fstream>

#include "core/design/design.hpp"

namespace ddmr::op {

namespace {
void print_timing(const char* who, double period_ns, std::uint64_t samples, std::uint64_t missed, double min,
                  double mean, double sd, double p99, double max) {
  fmt::print("  {:<8} loop timing (period {:.0f} us): min {:.1f} us, mean {:.1f} us, sd {:.1f} us, p99 {:.1f} us, "
             "max {:.1f} us, missed {} of {} deadlines\n",
             who, period_ns / 1e3, min / 1e3, mean / 1e3, sd / 1e3, p99 / 1e3, max / 1e3, missed, samples);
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
  if (own.commands_withheld > 0) {
    fmt::print("  withheld {} commands (link configuration refused)\n", own.commands_withheld);
  }
  std::fflush(stdout);
  std::ofstream out(s.output + "/summary.json");
  out.precision(17);
  out << "{\n  \"scenario\": \"" << s.name << "\",\n  \"clock\": \"" << clock << "\",\n  \"duration\": " << s.duration
      << ",\n  \"tau\": " << s.links.total() << ",\n  \"tau_up\": " << s.links.tau_up << ",\n  \"tau_down\": "
      << s.links.tau_down << ",\n  \"tau_max\": " << core::tau_max(s.design) << ",\n  \"max_abs_err_y1\": "
      << r.max_abs_err_y1 << ",\n  \"max_abs_err_y2\": " << r.max_abs_err_y2 << ",\n  \"peak_voltage\": "
      << r.peak_voltage << ",\n  \"peak_current\": " << r.peak_current << ",\n  \"robot_rows\": " << rec.robot_rows()
      << ",\n  \"wall_seconds\": " << wall_seconds << ",\n  \"missed_deadlines_operator\": " << timing.missed << "\n}\n";
}

}  // namespace ddmr::op
