#include <fmt/format.h>
#include "sweep.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "core/record/csv_writer.hpp"
#include "core/design/design.hpp"
#include "core/nodes/simulation.hpp"

namespace ddmr::sim {

std::vector<double> SweepRange::values() const {
  std::vector<double> v;
  const auto n = static_cast<long>(std::floor((last - first) / step + 1e-9));
  for (long i = 0; i <= n; ++i) v.push_back(first + static_cast<double>(i) * step);
  return v;
}

SweepRange parse_sweep_range(const std::string& text) {
  std::istringstream in(text);
  SweepRange r{};
  char c1 = 0, c2 = 0;
  if (!(in >> r.first >> c1 >> r.last >> c2 >> r.step) || c1 != ':' || c2 != ':' || !in.eof()) {
    throw std::invalid_argument("expected FIRST:LAST:STEP in seconds, e.g. 0:0.8:0.01 (got '" +
                                text + "')");
  }
  if (!(r.first >= 0.0) || !(r.last >= r.first) || !(r.step > 0.0) || !std::isfinite(r.last)) {
    throw std::invalid_argument("need 0 <= FIRST <= LAST and STEP > 0 (got '" + text + "')");
  }
  if ((r.last - r.first) / r.step > 10000) throw std::invalid_argument("more than 10000 delays");
  return r;
}

void run_sweep(const core::Scenario& scenario, const SweepRange& range, const SweepOptions& options,
               const std::string& dir) {
  const std::vector<double> taus = range.values();
  core::CsvWriter table(dir + "/sweep.csv",
                        {"tau", "fitted_rate", "rightmost_root_real", "rightmost_root_imag", "tau_max",
                         "second_root_real", "second_root_imag", "saturated_steps", "flag_saturated",
                         "flag_roots_close", "safe_mode_rows", "flag_safe_mode", "velocity_root_real",
                         "flag_velocity_unstable"});
  int flagged = 0;
  const bool model_error = scenario.plant_error.any();
  if (model_error) {
    fmt::print("the scenario has model error (plant_error): its roots are the linearised true loop's heading "
               "channel (docs/robustness.md, \"Robust stability\"); tau_max is the nominal design's\n");
  }
  // The heading channel's quasi-polynomial at any tau: the linearised true loop's with
  // model error, else the design's p_a.
  const core::LinearisedLoop loop = core::linearise_loop(core::loop_model(scenario));
  const core::Polynomial p0 = model_error ? loop.heading_p0 : core::characteristic_p0(scenario.design);
  const core::Polynomial p1 = model_error ? loop.heading_p1 : core::characteristic_p1(scenario.design);
  fmt::print("{:>8} {:>12} {:>12} {:>10} {:>8}\n", "tau [s]", "fitted [1/s]", "root [1/s]", "rel. diff", "points");
  for (std::size_t i = 0; i < taus.size(); ++i) {
    const double tau = taus[i];
    if (tau < scenario.links.tau_down) continue;  // tau_up would be negative
    const core::GrowthMeasurement m = core::measure_growth(scenario, tau, options.fit_start, options.fit_floor);
    const double fitted = m.fit.ok ? m.fit.rate : std::nan("");
    const bool saturated = m.saturated_steps > 0;
    const bool close = m.roots_too_close(options.root_separation);
    const bool safe_mode = m.safe_mode_rows > 0;
    const bool velocity_unstable = m.velocity_root.real() >= 0.0;
    table.row(std::vector<double>{tau, fitted, m.rightmost_root.real(), m.rightmost_root.imag(), m.tau_max,
                                  m.second_root.real(), m.second_root.imag(),
                                  static_cast<double>(m.saturated_steps), saturated ? 1.0 : 0.0, close ? 1.0 : 0.0,
                                  static_cast<double>(m.safe_mode_rows), safe_mode ? 1.0 : 0.0,
                                  m.velocity_root.real(), velocity_unstable ? 1.0 : 0.0});

    core::CsvWriter errors(dir + fmt::format("/errors_tau_{:.4f}.csv", tau), {"time", "err_y2"});
    for (std::size_t j = 0; j < m.time.size(); ++j) errors.row(std::vector<double>{m.time[j], m.err_y2[j]});
    errors.close();

    const double rel = std::abs(m.rightmost_root.real()) > 1e-6
                           ? (fitted - m.rightmost_root.real()) / std::abs(m.rightmost_root.real())
                           : std::nan("");
    fmt::print("{:8.4f} {:12.5f} {:12.5f} {:10.2e} {:8d}\n", tau, fitted, m.rightmost_root.real(), rel, m.fit.points);
    if (saturated) {
      fmt::print("warning: tau {:.4f} s: the drives saturated at {} V in {} inner steps of the fit's window "
                 "[{:.3f}, {:.3f}] s; the loop was not linear there, so the fitted rate is not the root's "
                 "(--no-voltage-limit removes the limit)\n",
                 tau, scenario.safety.voltage_limit, m.saturated_steps, m.fit.t_first, m.fit.t_last);
    }
    if (close) {
      fmt::print("warning: tau {:.4f} s: the two rightmost roots {:.5f}{:+.5f}i and {:.5f}{:+.5f}i 1/s differ in "
                 "real part by less than {:.0f} %; the fit cannot tell their modes apart\n",
                 tau, m.rightmost_root.real(), m.rightmost_root.imag(), m.second_root.real(), m.second_root.imag(),
                 100.0 * options.root_separation);
    }
    if (safe_mode) {
      fmt::print("warning: tau {:.4f} s: the robot left closed loop (safe mode) at {} record instants of the fit's "
                 "window; the fitted rate is not the loop's (run the delay alone to see why)\n",
                 tau, m.safe_mode_rows);
    }
    if (velocity_unstable) {
      fmt::print("warning: tau {:.4f} s: the velocity loop is unstable (root {:.5f} 1/s): y2 - y_m does not show "
                 "it at first, but the robot's speed runs away\n",
                 tau, m.velocity_root.real());
    }
    flagged += (saturated || close || safe_mode || velocity_unstable) ? 1 : 0;
    if (options.progress) {
      fmt::print(stderr, "sweep: {}/{} delays done\n", i + 1, taus.size());
    }
  }
  table.close();
  if (flagged > 0) fmt::print("warning: {} of the fits cannot be trusted (flag columns of sweep.csv)\n", flagged);

  // The theoretical curve on a grid ten times finer than the sweep.
  core::CsvWriter roots(dir + "/roots.csv", {"tau", "root_real", "root_imag"});
  const double fine_step = range.step / 10.0;
  const auto n = static_cast<long>(std::floor((range.last - range.first) / fine_step + 1e-9));
  for (long i = 0; i <= n; ++i) {
    const double tau = range.first + static_cast<double>(i) * fine_step;
    const core::Complex root = core::QuasiPolynomial(p0, p1, tau).rightmost_root();
    roots.row(std::vector<double>{tau, root.real(), root.imag()});
  }
  roots.close();
  fmt::print("wrote {}/sweep.csv, roots.csv, errors_tau_*.csv\n", dir);
}

}  // namespace ddmr::sim
