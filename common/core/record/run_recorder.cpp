#include "core/record/run_recorder.hpp"

#include "core/config/run_timing.hpp"

#include <algorithm>
#include <cmath>

namespace ddmr::core {

const std::array<const char*, kRecordColumns>& record_columns() {
  static const std::array<const char*, kRecordColumns> names = {
      "time",     "w1",        "r",         "y1",        "y1_model",  "y2",      "y_m",
      "err_y1",   "err_y2",    "omega_l",   "omega_r",   "phi_rate",  "current_l", "current_r",
      "voltage_l", "voltage_r", "w2",       "w2_tilde",  "g",         "pos_x",   "pos_y",   "mode"};
  return names;
}

std::array<double, kRecordColumns> record_values(const RecordRow& r) {
  return {r.time,      r.w1,        r.r,  r.y1,       r.y1_model, r.y2,    r.y_m,
          r.err_y1,    r.err_y2,    r.omega_l, r.omega_r, r.phi_rate, r.current_l, r.current_r,
          r.voltage_l, r.voltage_r, r.w2, r.w2_tilde, r.g,        r.pos_x, r.pos_y, r.mode};
}


StateSpace velocity_model(const InnerTuning& inner) {
  StateSpace m;
  m.A = Eigen::MatrixXd(2, 2);
  m.A << 0.0, 1.0, -inner.lambda01, -inner.lambda11;
  m.B = Eigen::VectorXd(2);
  m.B << 0.0, inner.lambda01;
  m.C = Eigen::RowVectorXd(2);
  m.C << 1.0, 0.0;
  return m;
}

RunRecorder::RunRecorder(const Scenario& scenario)
    : tau_down_(resolve_timing(scenario).tau_down),
      reference_(scenario.reference_model),
      resting_r_(resting_reference(scenario, reference_)),
      heading_model_(reference_.realization(), resting_r_),
      velocity_model_(velocity_model(scenario.inner), scenario.operating_point.linear_velocity) {
  summary_.duration = 0.0;
}

void RunRecorder::on_operator(const OperatorReport& report) {
  // The operator's model is driven by r held from each tick: the same trajectory here.
  heading_model_.advance(report.t, report.r);
  velocity_model_.advance(report.t, report.w1);
  ticked_ = true;
  last_tick_ = report.t;
  ticks_.push_back(report);
}

void RunRecorder::on_robot(const RobotReport& report) { robot_.push_back(report); }

void RunRecorder::take_rows(std::vector<RecordRow>& out) {
  // A row needs the tick in force at t (its r and g) and the references at t - tau_down:
  // both are known once the operator has ticked at or after t, whatever the robot's lead.
  while (!robot_.empty() && ticked_ && robot_.front().t <= last_tick_) {
    const RobotReport& x = robot_.front();
    const TimeNs reference_time = x.t - tau_down_;
    // The operator report in force at t (r and g as last computed at or before t).
    while (ticks_.size() > 1 && ticks_[1].t <= x.t) ticks_.pop_front();
    const bool tick_known = !ticks_.empty() && ticks_.front().t <= x.t;

    RecordRow row{};
    row.time = to_seconds(x.t);
    row.w1 = x.w1;
    row.r = tick_known ? ticks_.front().r : resting_r_;
    row.y1 = x.v;
    row.y1_model = velocity_model_.output_at(reference_time);
    row.y2 = x.phi;
    row.y_m = heading_model_.output_at(reference_time);
    row.err_y1 = row.y1 - row.y1_model;
    row.err_y2 = row.y2 - row.y_m;
    row.omega_l = x.omega_l;
    row.omega_r = x.omega_r;
    row.phi_rate = x.phi_rate;
    row.current_l = x.current_l;
    row.current_r = x.current_r;
    row.voltage_l = x.voltage_l;
    row.voltage_r = x.voltage_r;
    row.w2 = x.w2;
    row.w2_tilde = x.w2_tilde;
    row.g = tick_known ? ticks_.front().g : 0.0;
    row.pos_x = x.pos_x;
    row.pos_y = x.pos_y;
    row.mode = static_cast<double>(x.mode);
    out.push_back(row);

    summary_.max_abs_err_y1 = std::max(summary_.max_abs_err_y1, std::abs(row.err_y1));
    summary_.max_abs_err_y2 = std::max(summary_.max_abs_err_y2, std::abs(row.err_y2));
    summary_.peak_voltage = std::max({summary_.peak_voltage, std::abs(row.voltage_l), std::abs(row.voltage_r)});
    summary_.peak_current = std::max({summary_.peak_current, std::abs(row.current_l), std::abs(row.current_r)});
    summary_.peak_wheel_speed = std::max({summary_.peak_wheel_speed, std::abs(row.omega_l), std::abs(row.omega_r)});
    // Every column, as written to run.csv: a NaN command or law output counts too.
    for (const double v : record_values(row)) summary_.all_finite = summary_.all_finite && std::isfinite(v);
    summary_.duration = row.time;
    robot_.pop_front();
    // No later row looks before its own reference time.
    heading_model_.forget_before(reference_time);
    velocity_model_.forget_before(reference_time);
  }
}

}  // namespace ddmr::core
