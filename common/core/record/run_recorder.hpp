#pragma once
// Turns what the robot and the operator report into the rows of run.csv: the robot's
// signals next to the references they must match, y_m(t - tau_down) and the velocity
// model's response to w1(t - tau_down), both evaluated exactly from the operator's
// ticks. The in-process simulator and the distributed run's recorder use it alike, so
// their CSVs compare column by column.
#include <vector>

#include "core/base/ring_deque.hpp"
#include "core/math/linear_model.hpp"
#include "core/model/reference_model.hpp"
#include "core/config/scenario.hpp"
#include "core/design/design.hpp"
#include "core/link/netem.hpp"
#include "core/safety/sample_screen.hpp"
#include "core/safety/watchdog.hpp"
#include "core/config/resting.hpp"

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


// What the robot reports at a record instant (robot telemetry).
struct RobotReport {
  TimeNs t = 0;
  double omega_l = 0, omega_r = 0, phi = 0, current_l = 0, current_r = 0, pos_x = 0, pos_y = 0;
  double v = 0, phi_rate = 0;
  double voltage_l = 0, voltage_r = 0, w1 = 0, w2 = 0, w2_tilde = 0;
  RobotMode mode = RobotMode::kClosedLoop;
};

// What the operator reports at each tick (operator telemetry).
struct OperatorReport {
  TimeNs t = 0;
  double r = 0, w1 = 0, g = 0;
};

class RunRecorder {
 public:
  explicit RunRecorder(const Scenario& scenario);

  // Reports arrive in time order per source; either source may run ahead.
  void on_operator(const OperatorReport& report);
  void on_robot(const RobotReport& report);

  // Appends the rows whose references are known by now (all robot reports at t not
  // after the latest operator tick), in time order.
  void take_rows(std::vector<RecordRow>& out);
  std::size_t pending() const { return robot_.size(); }

  // Running maxima over the rows taken so far.
  const SimulationSummary& summary() const { return summary_; }

 private:
  TimeNs tau_down_;
  ReferenceModel reference_;
  double resting_r_;
  SampledTrajectory heading_model_;   // H_m driven by r
  SampledTrajectory velocity_model_;  // lambda01 / (s^2 + lambda11 s + lambda01) driven by w1
  // Rings (no allocation once at their steady length, unlike std::deque).
  RingDeque<OperatorReport> ticks_;  // kept while a pending robot report may need them
  RingDeque<RobotReport> robot_;
  bool ticked_ = false;
  TimeNs last_tick_ = 0;
  SimulationSummary summary_;
};

// The ideal velocity loop after layer 1, lambda01 / (s^2 + lambda11 s + lambda01).
StateSpace velocity_model(const InnerTuning& inner);

}  // namespace ddmr::core
