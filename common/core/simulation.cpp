#include "core/simulation.hpp"

#include <algorithm>
#include <cmath>

#include "core/stations.hpp"

namespace ddmr::core {

const std::array<const char*, kRecordColumns>& record_columns() {
  static const std::array<const char*, kRecordColumns> names = {
      "time",     "w1",        "r",         "y1",        "y1_model",  "y2",      "y_m",
      "err_y1",   "err_y2",    "omega_l",   "omega_r",   "phi_rate",  "current_l", "current_r",
      "voltage_l", "voltage_r", "w2",       "w2_tilde",  "g",         "pos_x",   "pos_y"};
  return names;
}

std::array<double, kRecordColumns> record_values(const RecordRow& r) {
  return {r.time,      r.w1,        r.r,  r.y1,       r.y1_model, r.y2,    r.y_m,
          r.err_y1,    r.err_y2,    r.omega_l, r.omega_r, r.phi_rate, r.current_l, r.current_r,
          r.voltage_l, r.voltage_r, r.w2, r.w2_tilde, r.g,        r.pos_x, r.pos_y};
}

namespace {

// The ideal velocity loop after layer 1, lambda01 / (s^2 + lambda11 s + lambda01).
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

bool finite(const PlantState& x, const Voltages& u) {
  return x.allFinite() && std::isfinite(u.left) && std::isfinite(u.right);
}

}  // namespace

SimulationSummary simulate(const Scenario& scenario, const SimulationHooks& hooks) {
  scenario.validate();
  SimulatedRobot robot(scenario);
  OperatorStation op(scenario);
  const Plant& plant = robot.plant();

  const TimeNs h = robot.inner_period();
  const TimeNs sensor_period = period_from_rate(scenario.rates.sensor, "rates.sensor");
  const TimeNs record_period = period_from_rate(scenario.rates.record, "rates.record");
  const TimeNs tau_down = seconds_to_ns(scenario.links.tau_down, "links.tau_down");
  const TimeNs end = seconds_to_ns(scenario.duration, "duration");

  // Reference of the velocity loop, driven by the w1 the operator sends.
  SampledTrajectory velocity_reference(velocity_model(scenario.inner), scenario.operating_point.linear_velocity);

  SimulationSummary summary;
  summary.stability = analyse_stability(scenario.design, scenario.links.total());
  double g_latest = 0.0;
  const std::int64_t total_steps = end / h;
  const std::int64_t progress_every = std::max<std::int64_t>(1, total_steps / 100);

  for (std::int64_t k = 0; k * h < end; ++k) {
    const TimeNs t = k * h;

    // Within one instant, data flows sensor -> operator -> robot (a zero downlink
    // delay delivers the command computed at t to the robot at t).
    if (t % sensor_period == 0) {
      const HeadingSample sample = robot.sense();
      op.receive_heading(t, sample);
      robot.station().receive_heading(t, sample);
    }
    if (t % op.period() == 0) {
      const OuterLayerOutput out = op.tick(t);
      robot.station().receive_command(t, out.command);
      velocity_reference.advance(t, out.command.w1);
      velocity_reference.forget_before(t - tau_down);
      g_latest = out.g;
    }
    const SimulatedRobot::Step step = robot.step(t);
    const PlantState& x = step.state;
    const RobotStation::Control& control = step.control;

    const double y1 = plant.linear_velocity(x);
    const double y1_model = velocity_reference.output_at(t - tau_down);
    const double y_m = op.model_output_at(t - tau_down);
    summary.max_abs_err_y1 = std::max(summary.max_abs_err_y1, std::abs(y1 - y1_model));
    summary.max_abs_err_y2 = std::max(summary.max_abs_err_y2, std::abs(x[kPhi] - y_m));
    summary.peak_voltage = std::max({summary.peak_voltage, std::abs(control.voltages.left),
                                     std::abs(control.voltages.right)});
    summary.peak_current = std::max({summary.peak_current, std::abs(x[kCurrentL]), std::abs(x[kCurrentR])});
    summary.peak_wheel_speed = std::max({summary.peak_wheel_speed, std::abs(x[kOmegaL]), std::abs(x[kOmegaR])});

    if (hooks.on_record && t % record_period == 0) {
      RecordRow row{};
      row.time = to_seconds(t);
      row.w1 = control.w1;
      row.r = scenario.commands.heading.value_at(row.time, op.resting_command());
      row.y1 = y1;
      row.y1_model = y1_model;
      row.y2 = x[kPhi];
      row.y_m = y_m;
      row.err_y1 = y1 - y1_model;
      row.err_y2 = x[kPhi] - y_m;
      row.omega_l = x[kOmegaL];
      row.omega_r = x[kOmegaR];
      row.phi_rate = plant.heading_rate(x);
      row.current_l = x[kCurrentL];
      row.current_r = x[kCurrentR];
      row.voltage_l = control.voltages.left;
      row.voltage_r = control.voltages.right;
      row.w2 = control.w2;
      row.w2_tilde = control.w2_tilde;
      row.g = g_latest;
      row.pos_x = x[kPosX];
      row.pos_y = x[kPosY];
      hooks.on_record(row);
    }
    ++summary.inner_steps;
    if (!finite(robot.state(), control.voltages)) {
      summary.all_finite = false;
      break;  // a diverged run has nothing more to tell
    }
    if (hooks.on_progress && k % progress_every == 0) {
      hooks.on_progress(static_cast<double>(k) / static_cast<double>(total_steps));
    }
  }
  summary.duration = to_seconds(summary.inner_steps * h);
  if (hooks.on_progress) hooks.on_progress(1.0);
  return summary;
}

GrowthMeasurement measure_growth(Scenario scenario, double tau, double fit_start, double floor) {
  scenario.links.tau_up = tau - scenario.links.tau_down;
  scenario.validate();
  GrowthMeasurement m;
  m.tau = tau;
  SimulationHooks hooks;
  hooks.on_record = [&m](const RecordRow& row) {
    m.time.push_back(row.time);
    m.err_y2.push_back(row.err_y2);
  };
  const SimulationSummary s = simulate(scenario, hooks);
  m.fit = fit_growth_rate(m.time, m.err_y2, fit_start, floor);
  m.rightmost_root = s.stability.rightmost_root;
  m.tau_max = s.stability.tau_max;
  return m;
}

}  // namespace ddmr::core
