#pragma once
// The tau sweep of ddmr-sim: per delay, the fitted decay/growth rate of y2 - y_m after
// the scenario's disturbance, against the rightmost root of p_a (the stability chart).
#include <string>
#include <vector>

#include "core/config/scenario.hpp"

namespace ddmr::sim {

struct SweepRange {
  double first, last, step;  // [s]
  std::vector<double> values() const;
};
// "0:0.8:0.01" -> {0, 0.8, 0.01}; throws std::invalid_argument with the reason.
SweepRange parse_sweep_range(const std::string& text);

struct SweepOptions {
  double fit_start = 2.0;   // [s] skip the first transient
  double fit_floor = 1e-9;  // [rad] ignore |y2 - y_m| below this (round-off dominates)
  // A fit is flagged when the two rightmost modes' real parts differ by less than this
  // fraction of the rightmost's: the fitted rate of a sum of two modes lies between
  // their rates, so within 20 % it cannot confirm the root to better than that
  // (docs/robustness.md).
  double root_separation = 0.2;
  bool progress = true;
};

// Writes DIR/sweep.csv, DIR/roots.csv and DIR/errors_tau_<tau>.csv; prints a table and,
// for every fit that cannot be trusted (saturated drives or the safe mode in its window,
// or two rightmost modes too close to separate), a warning line; sweep.csv flags them.
void run_sweep(const core::Scenario& scenario, const SweepRange& range, const SweepOptions& options,
               const std::string& dir);

}  // namespace ddmr::sim
