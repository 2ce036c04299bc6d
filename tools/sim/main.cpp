// ddmr-sim: the whole remote loop in one process, no middleware.
//
//   scenario.yaml -> [plant + robot station] <-ideal links (tau_up, tau, tau_down)-> [operator station]
//                 -> run.csv, summary.json, scenario.yaml (resolved)      or, with --sweep-tau,
//                 -> sweep.csv (fitted rate vs rightmost root per tau), roots.csv, errors_tau_*.csv
//
// It is the reference the three-process run is compared with.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <fmt/core.h>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "app/node_app.hpp"
#include "app/summary_json.hpp"
#include "core/base/config_error.hpp"
#include "core/record/csv_writer.hpp"
#include "core/config/scenario_yaml.hpp"
#include "core/nodes/simulation.hpp"
#include "sweep.hpp"

namespace {

using namespace ddmr;

void write_summary_json(const std::string& path, const core::Scenario& s, const core::SimulationSummary& r,
                        double wall_seconds) {
  nlohmann::json j = r;  // its figures at top level (summary_json.hpp), and the run's own:
  j["scenario"] = s.name;
  j["tau_up"] = s.links.tau_up;
  j["tau_down"] = s.links.tau_down;
  j["wall_seconds"] = wall_seconds;
  app::write_json_file(path, j);
}

void print_summary(const core::Scenario& s, const core::SimulationSummary& r, double wall_seconds) {
  const core::StabilityReport& st = r.stability;
  fmt::print("ddmr-sim: {}, {:.3f} s simulated in {:.3f} s wall ({:.0f}x real time), {} inner steps\n", s.name,
             r.duration, wall_seconds, r.duration / std::max(wall_seconds, 1e-9), r.inner_steps);
  fmt::print("  tau = {:.4f} s (up {:.4f}, down {:.4f})   tau_max = {:.6f} s   delay margin {:.6f} s at {:.4f} rad/s\n",
             st.tau, s.links.tau_up, s.links.tau_down, st.tau_max, st.margin.tau, st.margin.frequency);
  fmt::print("  rightmost root of p_a at tau: {:.5f} {:+.5f}i 1/s{}\n", st.rightmost_root.real(),
             st.rightmost_root.imag(),
             st.tau >= st.tau_max ? "   (tau >= tau_max: unstable, the mode is hidden from r)" : "");
  fmt::print("  max |y2 - y_m|      = {:.3e} rad\n", r.max_abs_err_y2);
  fmt::print("  max |y1 - y1_model| = {:.3e} m/s\n", r.max_abs_err_y1);
  fmt::print("  peak |V| = {:.3f} V   peak |i| = {:.3f} A   peak |omega| = {:.3f} rad/s{}\n", r.peak_voltage,
             r.peak_current, r.peak_wheel_speed,
             r.all_finite ? "" : "   NOT FINITE (NaN or Inf in the state or run.csv)");
  fmt::print("  largest voltage step between inner periods {:.4f} V", r.max_voltage_step);
  if (r.reengagements > 0) fmt::print(", at re-engagement {:.4f} V", r.max_reengage_voltage_step);
  fmt::print("\n  safe mode: {} mode changes, {} re-engagements, final mode {}\n", r.mode_changes, r.reengagements,
             core::to_string(r.final_mode));
  // The processes' final lines, by the same screens (stations.hpp).
  fmt::print("  robot: loop-back headings {}\n", core::describe(r.loopback_screen));
  fmt::print("  robot: commands {}\n", core::describe(r.downlink_screen));
  fmt::print("  operator: uplink headings {}\n", core::describe(r.uplink_screen));
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"ddmr-sim: the remote differential-drive loop in one process (no DDS)"};
  std::string scenario_path;
  std::vector<std::string> overrides;
  std::string output;
  double duration = 0.0;
  std::string sweep;
  bool print_scenario = false;
  bool quiet = false;
  bool progress = false;
  bool force = false;
  bool no_voltage_limit = false;
  ddmr::sim::SweepOptions sweep_options;
  app.add_option("--scenario", scenario_path, "scenario YAML file")->required();
  app.add_option("--set", overrides, "override one value, KEY=VALUE (dotted key, e.g. links.tau_up=0.45)");
  app.add_option("--duration", duration, "simulated duration [s] (overrides the scenario)");
  app.add_option("--output", output, "output folder (overrides the scenario)");
  app.add_option("--sweep-tau", sweep, "sweep the loop delay FIRST:LAST:STEP [s] (e.g. 0:0.8:0.01)");
  app.add_option("--fit-start", sweep_options.fit_start, "sweep: fit the rate from this time on [s]");
  app.add_option("--fit-floor", sweep_options.fit_floor, "sweep: ignore |y2 - y_m| below this [rad]");
  app.add_flag("--force", force,
               "run even when tau >= tau_max (the loop is then unstable); a --sweep-tau may cross tau_max without it");
  app.add_flag("--no-voltage-limit", no_voltage_limit,
               "study the unsaturated loop: the drives never clip (safety.voltage_limit = the largest double); "
               "excludes --set safety.voltage_limit");
  app.add_flag("--print-scenario", print_scenario, "print the resolved scenario and exit");
  app.add_flag("--quiet", quiet, "no progress output");
  app.add_flag("--progress", progress, "show progress even when stderr is not a terminal");
  // --help exits 0; every bad command line exits 2 with one line, like a bad scenario.
  if (const std::optional<int> done = ddmr::app::parse_command_line(app, argc, argv, "ddmr-sim")) return *done;

  try {
    // Configuration phase: every error here names what is wrong and exits 2.
    core::Scenario scenario = core::load_scenario(scenario_path);
    app::apply_set_options(scenario, overrides);
    if (app.count("--duration") > 0) core::apply_override(scenario, "duration", std::to_string(duration));
    if (app.count("--output") > 0) scenario.output = output;  // "" too: validate() refuses it
    if (no_voltage_limit) {
      for (const std::string& kv : overrides) {
        if (kv.rfind("safety.voltage_limit=", 0) == 0 || kv.rfind("safety=", 0) == 0) {
          throw core::ConfigError("--no-voltage-limit", "cannot be combined with --set " + kv.substr(0, kv.find('=')) +
                                                            ": both set the voltage limit");
        }
      }
      // Finite, so the scenario stays valid and its resolved file says what was run; no
      // finite voltage of the law reaches it (a non-finite one is still held at 0 V).
      scenario.safety.voltage_limit = std::numeric_limits<double>::max();
    }
    scenario.validate();
    if (print_scenario) {
      std::fputs(core::to_yaml(scenario).c_str(), stdout);
      return 0;
    }
    // As the operator: an unstable loop only on request. A sweep sets its own delays.
    if (sweep.empty() && !force) {
      core::refuse_tau_beyond_tau_max(scenario, "the scenario's",
                                      "use --force to run anyway; --sweep-tau may cross tau_max without it");
    }
    if (!sweep.empty()) {
      if (!(sweep_options.fit_start >= 0.0 && sweep_options.fit_start < scenario.duration)) {
        std::ostringstream rule;
        rule.precision(10);
        rule << "must be a time in [0, duration = " << scenario.duration
             << " s): the rate is fitted from there to the run's end (got " << sweep_options.fit_start << ")";
        throw core::ConfigError("--fit-start", rule.str());
      }
      if (!(std::isfinite(sweep_options.fit_floor) && sweep_options.fit_floor > 0.0)) {
        std::ostringstream rule;
        rule << "must be a finite error > 0 rad (got " << sweep_options.fit_floor << ")";
        throw core::ConfigError("--fit-floor", rule.str());
      }
    }
    core::require_writable_folder(scenario.output, "output");
    {
      std::ofstream resolved(scenario.output + "/scenario.yaml");
      resolved << core::to_yaml(scenario);
    }

    if (!sweep.empty()) {
      sim::SweepRange range{};
      try {
        range = sim::parse_sweep_range(sweep);
      } catch (const std::invalid_argument& e) {
        throw core::ConfigError("--sweep-tau", e.what());
      }
      sweep_options.progress = !quiet;
      const std::string dir = scenario.output + "/sweep";
      std::filesystem::create_directories(dir);
      sim::run_sweep(scenario, range, sweep_options, dir);
      return 0;
    }

    std::vector<std::string> columns(core::record_columns().begin(), core::record_columns().end());
    core::CsvWriter csv(scenario.output + "/run.csv", columns);
    core::SimulationHooks hooks;
    hooks.on_record = [&csv](const core::RecordRow& row) { csv.row(core::record_values(row)); };
    hooks.on_mode_change = [quiet](core::TimeNs t, const core::Watchdog::Transition& change) {
      if (!quiet) {
        fmt::print("  t = {:.4f} s: {} -> {} ({})\n", core::to_seconds(t), core::to_string(change.from),
                   core::to_string(change.to), change.cause);
      }
    };
    // Progress on stderr for long runs, only where someone watches it.
    if (!quiet && scenario.duration > 20.0 && (progress || isatty(STDERR_FILENO))) {
      hooks.on_progress = [](double f) { fmt::print(stderr, "\r  simulating {:3.0f} %", 100.0 * f); };
    }
    const auto start = std::chrono::steady_clock::now();
    const core::SimulationSummary summary = core::simulate(scenario, hooks);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (hooks.on_progress) fmt::print(stderr, "\n");
    csv.close();
    write_summary_json(scenario.output + "/summary.json", scenario, summary, wall);
    print_summary(scenario, summary, wall);
    fmt::print("  wrote {}/run.csv, summary.json, scenario.yaml\n", scenario.output);
    return summary.all_finite ? 0 : 3;
  } catch (const core::ConfigError& e) {
    std::fprintf(stderr, "ddmr-sim: configuration error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ddmr-sim: error: %s\n", e.what());
    return 1;
  }
}
