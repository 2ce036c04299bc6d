// ddmr-robust: robust stability of a scenario's loop against model error, predicted from
// the closed loop linearised at straight motion (core::linearise_loop) and, with
// --simulate, measured (docs/robustness.md, "Robust stability").
//
//   scenario.yaml (nominal robot, design, plant_error) + tau
//     -> the loop's rightmost roots for the scenario's true robot;
//        how far each parameter's error may go alone before the loop loses stability;
//        the largest error e that all of them may have at once (every vertex and face
//        centre of the box [-e, e]^n stable);
//        --simulate: the fitted rate of y2 - y_m next to the predicted root;
//        --output FILE: the per-parameter table as CSV.
//
// Exit codes: 0 done, 2 bad input (one line), 1 anything else.
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "app/node_app.hpp"
#include "core/base/config_error.hpp"
#include "core/config/scenario_yaml.hpp"
#include "core/control/linearised_loop.hpp"
#include "core/nodes/simulation.hpp"

namespace {

using namespace ddmr;

// "all", "mechanical" or a comma-separated list of robot keys, into indices.
std::vector<std::size_t> parse_parameters(const std::string& text) {
  const auto& fields = core::robot_param_fields();
  std::vector<std::size_t> out;
  if (text == "all") {
    for (std::size_t i = 0; i < fields.size(); ++i) out.push_back(i);
    return out;
  }
  if (text == "mechanical") {  // masses, inertias and geometry: what a payload changes
    for (const char* n : {"wheel_radius", "half_track", "chassis_mass", "wheel_mass", "com_offset", "chassis_inertia",
                          "wheel_axle_inertia", "wheel_diameter_inertia"}) {
      for (std::size_t i = 0; i < fields.size(); ++i) {
        if (std::string(fields[i].name) == n) out.push_back(i);
      }
    }
    return out;
  }
  std::stringstream in(text);
  for (std::string name; std::getline(in, name, ',');) {
    std::size_t i = 0;
    while (i < fields.size() && name != fields[i].name) ++i;
    if (i == fields.size()) {
      std::string valid;
      for (const auto& f : fields) valid += std::string(valid.empty() ? "" : " ") + f.name;
      throw core::ConfigError("--parameters", "no robot parameter '" + name + "' (all, mechanical, or some of: " +
                                                  valid + ")");
    }
    for (std::size_t k : out) {
      if (k == i) throw core::ConfigError("--parameters", "'" + name + "' is named twice");
    }
    out.push_back(i);
  }
  if (out.empty()) throw core::ConfigError("--parameters", "name at least one parameter");
  return out;
}

std::string root_text(core::Complex r) {
  char b[64];
  std::snprintf(b, sizeof b, "%.5f%+.5fi", r.real(), r.imag());
  return b;
}

std::string bound_text(double bound, bool capped) {
  char b[32];
  std::snprintf(b, sizeof b, "%s%.2f %%", capped ? ">= " : "", 100.0 * bound);
  return b;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"ddmr-robust: how much model error the loop tolerates, predicted (and measured with --simulate)"};
  std::string scenario_path, parameters_text = "all", output;
  std::vector<std::string> overrides;
  double tau = 0.0, cap = 0.5, fit_start = 2.0, fit_floor = 1e-9;
  int grid = 50;
  bool simulate = false, no_uniform = false;
  app.add_option("--scenario", scenario_path, "scenario YAML file (nominal robot, design, plant_error)")->required();
  app.add_option("--set", overrides, "override one scenario value, KEY=VALUE (dotted key)");
  auto* tau_opt = app.add_option("--tau", tau, "loop delay tau = tau_up + tau_down [s] (default: the scenario's)");
  app.add_option("--parameters", parameters_text, "all | mechanical | KEY,KEY,... (robot keys)")
      ->capture_default_str();
  app.add_option("--cap", cap, "search relative errors up to this [-]")->capture_default_str();
  app.add_option("--grid", grid, "grid steps up to the cap before bisection")->capture_default_str();
  app.add_flag("--no-uniform", no_uniform, "skip the joint bound (2^n vertices per radius)");
  app.add_flag("--simulate", simulate, "run the scenario at tau: fitted rate of y2 - y_m next to the root");
  app.add_option("--fit-start", fit_start, "--simulate: fit from this time on [s]")->capture_default_str();
  app.add_option("--fit-floor", fit_floor, "--simulate: ignore |y2 - y_m| below this [rad]")->capture_default_str();
  app.add_option("--output", output, "write the per-parameter table to this CSV file");
  if (const std::optional<int> done = app::parse_command_line(app, argc, argv, "ddmr-robust")) return *done;

  try {
    // Configuration phase: every error names the option or key and exits 2.
    core::Scenario scenario = core::load_scenario(scenario_path);
    app::apply_set_options(scenario, overrides);
    if (tau_opt->count() > 0) {
      if (!(std::isfinite(tau) && tau >= scenario.links.tau_down)) {
        throw core::ConfigError("--tau", "must be a finite delay >= links.tau_down = " +
                                             std::to_string(scenario.links.tau_down) + " s");
      }
      scenario.links.tau_up = tau - scenario.links.tau_down;
    }
    scenario.validate();
    tau = scenario.links.tau_up + scenario.links.tau_down;
    const std::vector<std::size_t> parameters = parse_parameters(parameters_text);
    if (!(cap > 0.0 && cap <= 10.0)) throw core::ConfigError("--cap", "must lie in (0, 10]");
    if (grid < 1 || grid > 10000) throw core::ConfigError("--grid", "must be a whole number in [1, 10000]");
    if (!no_uniform && parameters.size() > 16) throw core::ConfigError("--parameters", "at most 16 for the joint bound");
    if (simulate && !(fit_start >= 0.0 && fit_start < scenario.duration)) {
      throw core::ConfigError("--fit-start", "must be a time in [0, duration = " + std::to_string(scenario.duration) +
                                                 " s)");
    }
    if (simulate && !(std::isfinite(fit_floor) && fit_floor > 0.0)) {
      throw core::ConfigError("--fit-floor", "must be a finite error > 0 rad");
    }

    // Analysis phase.
    const core::LoopModel model = core::loop_model(scenario);
    const auto& fields = core::robot_param_fields();
    std::printf("ddmr-robust: scenario '%s', tau = %.6g s, linearised at straight motion, w1 = %.6g m/s\n",
                scenario.name.c_str(), tau, model.velocity_command);
    std::string errors;
    for (std::size_t i = 0; i < fields.size(); ++i) {
      if (scenario.plant_error.relative[i] != 0.0) {
        char b[96];
        std::snprintf(b, sizeof b, "%s%s %+.4g %%", errors.empty() ? "" : ", ", fields[i].name,
                      100.0 * scenario.plant_error.relative[i]);
        errors += b;
      }
    }
    const core::LinearisedLoop loop = core::linearise_loop(model);
    const core::LoopRoots roots = core::loop_roots(loop, tau);
    std::printf("  the scenario's true robot: %s\n", errors.empty() ? "the nominal one (no plant_error)" : errors.c_str());
    std::printf("    equilibrium speed %.6g m/s; heading channel %s 1/s (next %s), velocity channel %s 1/s: %s\n",
                loop.velocity, root_text(roots.heading).c_str(), root_text(roots.heading_second).c_str(),
                root_text(roots.velocity).c_str(), roots.stable() ? "stable" : "UNSTABLE");
    std::printf("    the design's p_a at tau (exact model): %s 1/s\n",
                root_text(core::analyse_stability(scenario.design, tau).rightmost_root).c_str());

    if (simulate) {
      const core::GrowthMeasurement m = core::measure_growth(scenario, tau, fit_start, fit_floor);
      if (m.fit.ok) {
        std::printf("    simulated: fitted rate of y2 - y_m %.5f 1/s over [%.3f, %.3f] s (%d points); predicted "
                    "%.5f 1/s: %.2f %% apart\n",
                    m.fit.rate, m.fit.t_first, m.fit.t_last, m.fit.points, m.rightmost_root.real(),
                    100.0 * std::abs(m.fit.rate - m.rightmost_root.real()) / std::abs(m.rightmost_root.real()));
      } else {
        std::printf("    simulated: nothing to fit (|y2 - y_m| below --fit-floor %g rad after %g s: does the "
                    "scenario have a disturbance?)\n",
                    fit_floor, fit_start);
      }
      if (m.saturated_steps > 0) std::printf("    warning: the drives saturated in the fit's window: not the linear loop\n");
      if (m.safe_mode_rows > 0) std::printf("    warning: the robot left closed loop in the fit's window\n");
      if (m.roots_too_close(0.2)) std::printf("    warning: the two rightmost modes are within 20 %%: the fit may mix them\n");
    }

    // Each parameter alone, from the scenario's nominal robot (its plant_error left out).
    core::LoopModel nominal = model;
    nominal.truth = model.nominal;
    std::printf("  each parameter alone: the loop stays stable at tau for relative errors in (-below, +above)\n");
    std::printf("    %-24s %10s %10s   %-24s %-24s\n", "parameter", "below", "above", "root beyond below",
                "root beyond above");
    std::ofstream csv;
    if (!output.empty()) {
      csv.open(output);
      if (!csv) throw std::runtime_error("cannot write " + output);
      csv << "parameter,below,above,below_capped,above_capped,root_below_real,root_below_imag,root_above_real,"
             "root_above_imag\n";
      csv.precision(10);
    }
    for (std::size_t p : parameters) {
      const core::ParameterTolerance t = core::tolerated_error(nominal, p, tau, cap, grid);
      const core::Complex rb = t.root_below.rightmost(), ra = t.root_above.rightmost();
      std::printf("    %-24s %10s %10s   %-24s %-24s\n", fields[p].name, bound_text(t.below, t.below_capped).c_str(),
                  bound_text(t.above, t.above_capped).c_str(), t.below_capped ? "-" : root_text(rb).c_str(),
                  t.above_capped ? "-" : root_text(ra).c_str());
      if (csv.is_open()) {
        csv << fields[p].name << ',' << t.below << ',' << t.above << ',' << t.below_capped << ',' << t.above_capped
            << ',' << rb.real() << ',' << rb.imag() << ',' << ra.real() << ',' << ra.imag() << '\n';
      }
    }
    if (csv.is_open()) {
      csv.close();
      if (!csv) throw std::runtime_error("cannot write " + output);
      std::printf("  wrote %s\n", output.c_str());
    }

    if (!no_uniform) {
      const core::UniformBound u = core::uniform_error_bound(nominal, parameters, tau, cap, grid);
      std::printf("  all %zu at once: every vertex (%zu) and face centre of the box [-e, e]^%zu stable up to e = %s\n",
                  parameters.size(), u.vertices, parameters.size(), bound_text(u.epsilon, u.capped).c_str());
      if (!u.capped) {
        std::string at;
        for (std::size_t p : parameters) {
          char b[64];
          std::snprintf(b, sizeof b, "%s%s %+.3g %%", at.empty() ? "" : ", ", fields[p].name,
                        100.0 * u.worst_point[p]);
          at += b;
        }
        std::printf("    just beyond, unstable at (%s): heading %s, velocity %s 1/s\n", at.c_str(),
                    root_text(u.worst_roots.heading).c_str(), root_text(u.worst_roots.velocity).c_str());
      }
    }
    return 0;
  } catch (const core::ConfigError& e) {
    std::fprintf(stderr, "ddmr-robust: configuration error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ddmr-robust: error: %s\n", e.what());
    return 1;
  }
}
