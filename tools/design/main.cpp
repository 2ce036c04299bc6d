// ddmr-design: synthesises the delay-dependent design (chi1, chi2, chi3, k2) for a required
// loop delay tau_req, the fastest disturbance decay within the design's rules, a delay
// margin and optional caps on the gains and the peak voltage (docs/design-synthesis.md).
//
//   scenario.yaml (robot, H_m, disturbance) + tau_req -> the design, its figures,
//   --output FILE (a scenario's `design:` section), --simulate (fitted decay vs the root)
//
// Exit codes: 0 a design, 2 bad input (one line), 3 no design in the searched region
// (one line naming the binding constraint), 1 anything else.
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
#include "core/design/synthesis.hpp"
#include "core/nodes/simulation.hpp"
#include "loop_delay.hpp"

namespace {

using namespace ddmr;

// "LO:HI" or "LO:HI:N" into `range` (its spacing kept).
void parse_range(const std::string& text, const std::string& name, core::SearchRange& range) {
  std::vector<std::string> parts;
  std::stringstream in(text);
  for (std::string part; std::getline(in, part, ':');) parts.push_back(part);
  auto number = [&](const std::string& s) {
    std::size_t used = 0;
    double v = 0.0;
    try {
      v = std::stod(s, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != s.size()) throw core::ConfigError(name, "expected LO:HI or LO:HI:N (got '" + text + "')");
    return v;
  };
  if (parts.size() != 2 && parts.size() != 3) {
    throw core::ConfigError(name, "expected LO:HI or LO:HI:N (got '" + text + "')");
  }
  range.lo = number(parts[0]);
  range.hi = number(parts[1]);
  if (parts.size() == 3) {
    const double n = number(parts[2]);
    if (!(n == std::floor(n) && n >= 1 && n <= 1000)) {
      throw core::ConfigError(name, "N must be a whole number of grid points in [1, 1000] (got '" + parts[2] + "')");
    }
    range.points = static_cast<int>(n);
  }
  if (range.lo == range.hi) range.points = 1;
  range.validate(name);
}

// The scenario run with design d at the loop delay tau (tau_down kept), as the voltage
// cap and --simulate see it.
core::Scenario with_design(core::Scenario s, const core::DesignParams& d, double tau) {
  s.design = d;
  s.links.tau_up = tau - s.links.tau_down;
  s.validate();
  return s;
}

void print_design(const char* title, const core::DesignParams& d, double tau) {
  const core::StabilityReport st = core::analyse_stability(d, tau);
  const core::DesignGains g = core::derive_gains(d);
  std::printf("%s: chi1 = %.10g 1/s, chi2 = %.10g 1/s, chi3 = %.10g 1/s^2, k2 = %.10g s\n", title, d.chi1, d.chi2,
              d.chi3, d.k2);
  std::printf("  tau_max = %.6f s (closed form)   exact delay margin %.6f s at %.4f rad/s\n", st.tau_max,
              st.margin.tau, st.margin.frequency);
  std::printf("  rightmost root of p_a at tau_req = %.4g s: %.5f %+.5fi 1/s\n", tau, st.rightmost_root.real(),
              st.rightmost_root.imag());
  std::printf("  gains: k1 %.6g, k2 %.6g, lambda02 %.6g, lambda12 %.6g, rho0 %.6g, rho1 %.6g, kappa %.6g"
              " (eta0 %.6g, c %.6g)\n",
              g.k1, g.k2, g.layer2.lambda02, g.layer2.lambda12, g.layer2.rho0, g.layer2.rho1, g.layer2.kappa, g.eta0,
              g.c);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"ddmr-design: the fastest-decaying design for a required loop delay"};
  std::string scenario_path, netem_samples, output;
  std::vector<std::string> overrides, max_gains;
  std::string chi1_range, chi2_range, chi3_range, k2_range;
  double tau = 0.0, quantile = 0.0, max_voltage = 0.0, fit_start = 2.0, fit_floor = 1e-9;
  bool simulate = false;
  core::SynthesisRequirement req;
  core::SearchRegion region;
  core::SynthesisOptions options;
  bool no_refine = false;
  app.add_option("--scenario", scenario_path, "scenario YAML file (robot, H_m, disturbance)")->required();
  app.add_option("--set", overrides, "override one scenario value, KEY=VALUE (dotted key)");
  auto* tau_opt = app.add_option("--tau", tau, "required loop delay tau_req = tau_up + tau_down [s]");
  auto* q_opt = app.add_option("--tau-quantile", quantile,
                               "tau_req from --netem-samples: this quantile of each link's delivered delays, summed");
  auto* ns_opt = app.add_option("--netem-samples", netem_samples, "a run's netem_samples.csv (with --tau-quantile)");
  tau_opt->excludes(q_opt);
  q_opt->needs(ns_opt);
  ns_opt->needs(q_opt);
  app.add_option("--margin", req.margin, "require tau_max >= tau_req (1 + margin) [-]")->capture_default_str();
  app.add_option("--chi1", chi1_range, "search range LO:HI[:N] [1/s], log-spaced (default 0.1:30:13)");
  app.add_option("--chi2", chi2_range, "search range LO:HI[:N] [1/s], log-spaced (default 10:1000:21)");
  app.add_option("--chi3", chi3_range, "search range LO:HI[:N] [1/s^2], log-spaced (default 10:100000:25)");
  app.add_option("--k2", k2_range, "search range LO:HI[:N] [s], linear (default 0:1:11)");
  app.add_option("--max-gain", max_gains, "cap |gain| <= VALUE, NAME=VALUE (k1 k2 lambda02 lambda12 rho0 rho1 kappa)");
  auto* v_opt = app.add_option("--max-voltage", max_voltage, "cap the peak |V| of the scenario's run at tau_req [V]");
  app.add_flag("--simulate", simulate, "run the scenario with the design at tau_req: fitted decay of y2 - y_m");
  app.add_option("--fit-start", fit_start, "--simulate: fit the decay from this time on [s]")->capture_default_str();
  app.add_option("--fit-floor", fit_floor, "--simulate: ignore |y2 - y_m| below this [rad]")->capture_default_str();
  app.add_option("--refine-starts", options.refine_starts, "grid cells refined")->capture_default_str();
  app.add_flag("--no-refine", no_refine, "the coarse grid alone (with fine ranges: the check of the refinement)");
  app.add_option("--output", output, "write the design as a scenario's design: section to this file");
  if (const std::optional<int> done = app::parse_command_line(app, argc, argv, "ddmr-design")) return *done;

  try {
    // Configuration phase: every error names the option or key and exits 2.
    core::Scenario scenario = core::load_scenario(scenario_path);
    app::apply_set_options(scenario, overrides);
    scenario.validate();
    std::string tau_source;
    if (tau_opt->count() > 0) {
      req.tau = tau;
      tau_source = "given";
    } else if (q_opt->count() > 0) {
      if (!(quantile > 0.0 && quantile < 1.0)) {
        throw core::ConfigError("--tau-quantile", "must lie in (0, 1) (got " + std::to_string(quantile) + ")");
      }
      const design_tool::LoopDelay d = design_tool::loop_delay_quantile(netem_samples, quantile);
      req.tau = d.total();
      std::ostringstream s;
      s.precision(6);
      s << "uplink + downlink, each the " << quantile << " quantile of its delivered delays in " << netem_samples
        << ": " << d.uplink << " s (" << d.uplink_samples << " samples) + " << d.downlink << " s ("
        << d.downlink_samples << " samples)";
      tau_source = s.str();
    } else {
      throw core::ConfigError("--tau", "give the required delay: --tau SECONDS or --tau-quantile Q --netem-samples FILE");
    }
    if (!(std::isfinite(req.tau) && req.tau > 0.0)) {
      throw core::ConfigError("--tau", "the required delay must be a finite number > 0 s (got " +
                                           std::to_string(req.tau) + ")");
    }
    if (!(req.tau >= scenario.links.tau_down)) {
      throw core::ConfigError("--tau", "tau_req must be at least the scenario's links.tau_down = " +
                                           std::to_string(scenario.links.tau_down) + " s");
    }
    if (!chi1_range.empty()) parse_range(chi1_range, "--chi1", region.chi1);
    if (!chi2_range.empty()) parse_range(chi2_range, "--chi2", region.chi2);
    if (!chi3_range.empty()) parse_range(chi3_range, "--chi3", region.chi3);
    if (!k2_range.empty()) parse_range(k2_range, "--k2", region.k2);
    for (const std::string& kv : max_gains) {
      const auto eq = kv.find('=');
      if (eq == std::string::npos) throw core::ConfigError("--max-gain", "expected NAME=VALUE (got '" + kv + "')");
      const core::GainName g = core::parse_gain_name(kv.substr(0, eq), "--max-gain");
      std::size_t used = 0;
      double cap = 0.0;
      try {
        cap = std::stod(kv.substr(eq + 1), &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used == 0 || used != kv.size() - eq - 1) {
        throw core::ConfigError("--max-gain", "expected a number after '=' (got '" + kv + "')");
      }
      req.max_gain.emplace_back(g, cap);
    }
    if (v_opt->count() > 0) req.max_voltage = max_voltage;
    options.refine = !no_refine;
    if (options.refine_starts < 1) throw core::ConfigError("--refine-starts", "must be >= 1");
    if (simulate && !(fit_start >= 0.0 && fit_start < scenario.duration)) {
      throw core::ConfigError("--fit-start", "must be a time in [0, duration = " + std::to_string(scenario.duration) +
                                                 " s)");
    }
    if (simulate && !(std::isfinite(fit_floor) && fit_floor > 0.0)) {
      throw core::ConfigError("--fit-floor", "must be a finite error > 0 rad");
    }
    region.validate();
    req.validate();
    with_design(scenario, scenario.design, req.tau);  // tau_req fits the scenario's links

    // The voltage cap by the in-process simulator: the scenario at tau_req with the candidate.
    const core::PeakVoltageFn peak_voltage = [&](const core::DesignParams& d) {
      const core::SimulationSummary s = core::simulate(with_design(scenario, d, req.tau));
      return s.all_finite ? s.peak_voltage : HUGE_VAL;
    };
    const core::SynthesisResult r = core::synthesise(region, req, options, peak_voltage);

    std::printf("ddmr-design: tau_req = %.6g s (%s), margin %.3g: tau_max >= %.6g s\n", req.tau, tau_source.c_str(),
                req.margin, req.tau * (1.0 + req.margin));
    const core::SearchRange* axes[4] = {&region.chi1, &region.chi2, &region.chi3, &region.k2};
    const char* names[4] = {"chi1", "chi2", "chi3", "k2"};
    std::printf("  searched:");
    for (int i = 0; i < 4; ++i) {
      std::printf(" %s [%g, %g] %d %s%s", names[i], axes[i]->lo, axes[i]->hi, axes[i]->points,
                  axes[i]->log_spaced ? "log" : "lin", i < 3 ? "," : "\n");
    }
    std::printf("  %ld grid points, %ld feasible, %ld root searches (%ld not certified, left out), %d simulations, %s\n", r.grid_points,
                r.grid_feasible, r.evaluations, r.root_failures, r.simulations,
                options.refine ? "refined by pattern search" : "grid only");
    if (!r.found) {
      std::fprintf(stderr, "ddmr-design: %s\n", r.binding.c_str());
      return 3;
    }
    const core::DesignParams& d = r.best.design;
    print_design("  design", d, req.tau);
    std::printf("  decay rate %.5f 1/s; the bound: < %.5f 1/s for chi2 <= %g (the double real root of the quadratic"
                " factor), < 1/tau_req = %.5f 1/s for any chi2\n",
                r.best.decay, core::double_root_decay(region.chi2.hi, req.tau), region.chi2.hi, 1.0 / req.tau);
    if (r.best.peak_voltage) std::printf("  peak |V| = %.4f V (cap %.4g V)\n", *r.best.peak_voltage, *req.max_voltage);
    print_design("  the scenario's design", scenario.design, req.tau);

    if (simulate) {
      const core::Scenario run = with_design(scenario, d, req.tau);
      const core::GrowthMeasurement m = core::measure_growth(run, req.tau, fit_start, fit_floor);
      if (!r.best.peak_voltage) {
        std::printf("  peak |V| = %.4f V (scenario run at tau_req)\n", core::simulate(run).peak_voltage);
      }
      if (m.fit.ok) {
        std::printf("  simulated: fitted decay of y2 - y_m %.5f 1/s over [%.3f, %.3f] s (%d points)"
                    "   predicted (rightmost root) %.5f 1/s\n",
                    m.fit.rate, m.fit.t_first, m.fit.t_last, m.fit.points, m.rightmost_root.real());
      } else {
        std::printf("  simulated: no decay to fit (|y2 - y_m| stays below --fit-floor %g rad after %g s:"
                    " does the scenario have a disturbance?)   predicted %.5f 1/s\n",
                    fit_floor, fit_start, m.rightmost_root.real());
      }
    }
    if (!output.empty()) {
      std::ofstream out(output);
      out << core::design_yaml_section(d);
      out.close();
      if (!out) throw std::runtime_error("cannot write " + output);
      std::printf("  wrote %s\n", output.c_str());
    }
    return 0;
  } catch (const core::ConfigError& e) {
    std::fprintf(stderr, "ddmr-design: configuration error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ddmr-design: error: %s\n", e.what());
    return 1;
  }
}
