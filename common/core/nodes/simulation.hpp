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
  // Every robot telemetry report (the record instants, before its row is complete), with
  // the inner steps clipped at safety.voltage_limit up to and including that instant
  // (optional): saturation between rows is counted too.
  std::function<void(const RobotReport&, std::uint64_t saturated_steps)> on_robot_report;
};

// Runs the scenario's closed loop to its duration. Deterministic for a given scenario
// (noise comes from its seed).
SimulationSummary simulate(const Scenario& scenario, const SimulationHooks& hooks = {});

// The growth/decay rate of y2 - y_m after the scenario's disturbance, for the loop
// delay tau (tau_down kept, tau_up = tau - tau_down), against the rightmost root.
// Two reasons not to trust the fit (docs/robustness.md):
//  - saturated_steps > 0: the drives were clipped at the voltage limit within the fit's
//    window, so the loop was not the linear one whose root it is compared with;
//  - safe_mode_rows > 0: the robot left closed loop within the window (its screens
//    rejected headings beyond their bounds, say), so the loop was not the designed one;
//  - roots_too_close(): the two rightmost modes decay or grow at nearly the same rate, so
//    the fitted rate may be either's or a mixture of both.
// With model error (plant_error), the roots are the linearised true loop's heading
// channel (core::linearise_loop), since layer 1 no longer decouples exactly; without, the
// design's p_a.
struct GrowthMeasurement {
  double tau;
  GrowthFit fit;
  Complex rightmost_root;  // of the heading channel: the mode y2 - y_m shows
  Complex second_root;     // the next mode (Im >= 0) by decreasing real part
  Complex velocity_root;   // the velocity channel's rightmost (y2 - y_m does not show it)
  double tau_max;
  // Within the fit's window [fit.t_first, fit.t_last] (without a fit: [fit_start, end]):
  std::int64_t saturated_steps = 0;  // inner steps clipped at safety.voltage_limit
  std::int64_t safe_mode_rows = 0;   // record instants at which the robot was not in closed loop
  std::vector<double> time, err_y2;  // the error signal at the record rate
  // |Re r1 - Re r2| < separation |Re r1|: within that, the fit cannot tell the modes apart.
  bool roots_too_close(double separation) const;
};
GrowthMeasurement measure_growth(Scenario scenario, double tau, double fit_start, double floor);

}  // namespace ddmr::core
