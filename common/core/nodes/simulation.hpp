#pragma once
// The in-process closed loop: the robot, netem and operator node cores, the very ones the
// three processes run, connected by an in-memory transport and stepped in lockstep (the
// netem core doing the holding). It is the reference the distributed run is compared
// with, and equal to a lockstep run of the processes by construction.
#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/design/design.hpp"
#include "core/math/growth_fit.hpp"
#include "core/link/netem.hpp"
#include "core/safety/sample_screen.hpp"
#include "core/config/scenario.hpp"
#include "core/record/run_recorder.hpp"
#include "core/safety/watchdog.hpp"

namespace ddmr::core {

struct SimulationHooks {
  std::function<void(const RecordRow&)> on_record;  // every record period (optional)
  std::function<void(TimeNs, const Watchdog::Transition&)> on_mode_change;  // (optional)
  std::function<void(double fraction)> on_progress; // about every 1 % (optional)
};

// Runs the scenario's closed loop to its duration. Deterministic for a given scenario
// (noise comes from its seed).
SimulationSummary simulate(const Scenario& scenario, const SimulationHooks& hooks = {});

// The growth/decay rate of y2 - y_m after the scenario's disturbance, for the loop
// delay tau (tau_down kept, tau_up = tau - tau_down), against the rightmost root.
struct GrowthMeasurement {
  double tau;
  GrowthFit fit;
  Complex rightmost_root;
  double tau_max;
  std::vector<double> time, err_y2;  // the error signal at the record rate
};
GrowthMeasurement measure_growth(Scenario scenario, double tau, double fit_start, double floor);

}  // namespace ddmr::core
