#pragma once
// Turns what the robot and the operator report into the rows of run.csv: the robot's
// signals next to the references they must match, y_m(t - tau_down) and the velocity
// model's response to w1(t - tau_down), both evaluated exactly from the operator's
// ticks. The in-process simulator and the distributed run's recorder use it alike, so
// their CSVs compare column by column.
#include <deque>
#include <vector>

#include "core/linear_model.hpp"
#include "core/reference_model.hpp"
#include "core/scenario.hpp"
#include "core/simulation.hpp"
#include "core/stations.hpp"

namespace ddmr::core {

// What the robot reports at a record instant (robot telemetry).
struct RobotReport {
  TimeNs t = 0;
  double omega_l = 0, omega_r = 0, phi = 0, current_l = 0, current_r = 0, pos_x = 0, pos_y = 0;
  double v = 0, phi_rate = 0;
  double voltage_l = 0, voltage_r = 0, w1 = 0, w2 = 0, w2_tilde = 0;
  RobotMode mode = RobotMode::kClosedLoop;
};

// The report of one inner step (what robot telemetry carries).
RobotReport robot_report(TimeNs t, const Plant& plant, const PlantState& x, const RobotStation::Control& c);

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
  std::deque<OperatorReport> ticks_;  // kept while a pending robot report may need them
  std::deque<RobotReport> robot_;
  bool ticked_ = false;
  TimeNs last_tick_ = 0;
  SimulationSummary summary_;
};

// The ideal velocity loop after layer 1, lambda01 / (s^2 + lambda11 s + lambda01).
StateSpace velocity_model(const InnerTuning& inner);

}  // namespace ddmr::core
