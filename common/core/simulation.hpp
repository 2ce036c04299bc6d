#pragma once
// The in-process closed loop: plant + robot station + operator station over ideal
// constant-delay links. It is the reference the distributed run is compared with.
#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/design.hpp"
#include "core/growth_fit.hpp"
#include "core/netem.hpp"
#include "core/sample_screen.hpp"
#include "core/scenario.hpp"
#include "core/watchdog.hpp"

namespace ddmr::core {

// One recorded row. The column names (record_columns) are the CSV header.
struct RecordRow {
  double time;        // [s]
  double w1;          // [m/s] linear-velocity command as the robot receives it
  double r;           // [rad] orientation command at the operator
  double y1;          // [m/s] linear velocity
  double y1_model;    // [m/s] lambda01/(s^2 + lambda11 s + lambda01) applied to w1
  double y2;          // [rad] heading
  double y_m;         // [rad] H_m r, delayed by tau_down: what y2 must equal
  double err_y1;      // [m/s] y1 - y1_model
  double err_y2;      // [rad] y2 - y_m
  double omega_l, omega_r;      // [rad/s]
  double phi_rate;              // [rad/s]
  double current_l, current_r;  // [A]
  double voltage_l, voltage_r;  // [V] held over the inner period starting here
  double w2;                    // [rad] layer-2 output
  double w2_tilde;              // [rad] outer-layer command as held on the robot
  double g;                     // [rad] precompensator output at the latest operator tick
  double pos_x, pos_y;          // [m]
  double mode;                  // the robot's RobotMode: 1 closed_loop, 2 grace, 3 stopping, 4 stopped
};
constexpr std::size_t kRecordColumns = 22;
const std::array<const char*, kRecordColumns>& record_columns();
std::array<double, kRecordColumns> record_values(const RecordRow& row);

struct SimulationSummary {
  double duration = 0;          // [s] simulated
  std::int64_t inner_steps = 0;
  double max_abs_err_y1 = 0;    // [m/s] over the recorded rows (rates.record)
  double max_abs_err_y2 = 0;    // [rad]
  double peak_voltage = 0;      // [V] max |V_l|, |V_r|
  double peak_current = 0;      // [A]
  double peak_wheel_speed = 0;  // [rad/s]
  bool all_finite = true;       // false if any value of a recorded row, the state or a voltage became NaN/Inf
  std::int64_t saturated_steps = 0;  // inner steps whose voltage hit safety.voltage_limit
  StabilityReport stability;    // tau vs tau_max, delay margin, rightmost root
  LinkStats uplink, loopback, downlink;  // what the emulated network did
  // What the consumers' sample screens let through (the processes' screens, stations.hpp).
  ScreenCounts uplink_screen, loopback_screen, downlink_screen;
  // The safe mode (issue: faults).
  std::int64_t mode_changes = 0;       // watchdog transitions
  std::int64_t reengagements = 0;      // transitions from the stop back to closed loop
  RobotMode final_mode = RobotMode::kClosedLoop;
  double max_voltage_step = 0;         // [V] max |V(k) - V(k-1)| over the inner steps, either motor
  double max_reengage_voltage_step = 0;  // [V] the same over each re-engagement's transfer (5 reengage_time)
};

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
