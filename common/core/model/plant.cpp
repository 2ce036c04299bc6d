#include "core/model/plant.hpp"

#include <cmath>

namespace ddmr::core {

Plant::Plant(const RobotParams& params) : params_(params) {
  params_.validate();
  inertia_ = derive_inertia(params_);
  inv_M_ = 1.0 / inertia_.translational;
  inv_J_ = 1.0 / inertia_.rotational;
  inv_rw_ = 1.0 / params_.wheel_radius;
  inv_La_ = 1.0 / params_.armature_inductance;
  heading_scale_ = params_.wheel_radius / (2.0 * params_.half_track);
}

double Plant::heading_acceleration(const PlantState& x, const WheelTorques& d) const {
  const WheelMeasurement m = measure_wheels(x, d);
  return params_.wheel_radius * (m.omega_r_dot - m.omega_l_dot) / (2.0 * params_.half_track);
}

// Defined before its callers so that they inline it: it runs 12 times per inner step.
inline Plant::DynamicsRates Plant::dynamics_rates(const PlantState& x, const Voltages& u,
                                                  const WheelTorques& d) const {
  const RobotParams& p = params_;
  const WheelMeasurement wheels = measure_wheels(x, d);
  DynamicsRates dx;
  dx[kOmegaL] = wheels.omega_l_dot;
  dx[kOmegaR] = wheels.omega_r_dot;
  dx[kPhi] = heading_rate(x);
  dx[kCurrentL] = (u.left - p.armature_resistance * x[kCurrentL] - p.back_emf_constant * x[kOmegaL]) * inv_La_;
  dx[kCurrentR] = (u.right - p.armature_resistance * x[kCurrentR] - p.back_emf_constant * x[kOmegaR]) * inv_La_;
  return dx;
}

PlantState Plant::derivative(const PlantState& x, const Voltages& u, const WheelTorques& d) const {
  const DynamicsRates rates = dynamics_rates(x, u, d);
  PlantState dx;
  for (int i = 0; i < kDynamicsSize; ++i) dx[i] = rates[i];
  const double v = linear_velocity(x);
  dx[kPosX] = v * std::cos(x[kPhi]);
  dx[kPosY] = v * std::sin(x[kPhi]);
  return dx;
}

PlantState Plant::operating_point(double v, double phi) const {
  const double omega = v / params_.wheel_radius;
  const double current = params_.viscous_friction * omega / params_.torque_constant;
  PlantState x;
  x << omega, omega, phi, current, current, 0.0, 0.0;
  return x;
}

Voltages Plant::operating_voltages(double v) const {
  const double omega = v / params_.wheel_radius;
  const double current = params_.viscous_friction * omega / params_.torque_constant;
  const double volts = params_.armature_resistance * current + params_.back_emf_constant * omega;
  return Voltages{volts, volts};
}

PlantState Plant::integrate(const PlantState& x, const Voltages& u, const WheelTorques& d, double dt,
                            int substeps) const {
  // RK4 on the 5 dynamic states only, element by element: the same operations in the
  // same order as the vector form s + (h/2) k1, ..., s + (h/6)(k1 + 2 k2 + 2 k3 + k4),
  // so the same results bit for bit, without the position entries (whose rates are
  // zero here) and without the temporaries of seven-element vectors.
  const double h = dt / substeps;
  const double half_h = 0.5 * h;
  const double sixth_h = h / 6.0;
  PlantState s = x;
  PlantState stage = x;  // its position entries are never read
  for (int i = 0; i < substeps; ++i) {
    const DynamicsRates k1 = dynamics_rates(s, u, d);
    for (int j = 0; j < kDynamicsSize; ++j) stage[j] = s[j] + half_h * k1[j];
    const DynamicsRates k2 = dynamics_rates(stage, u, d);
    for (int j = 0; j < kDynamicsSize; ++j) stage[j] = s[j] + half_h * k2[j];
    const DynamicsRates k3 = dynamics_rates(stage, u, d);
    for (int j = 0; j < kDynamicsSize; ++j) stage[j] = s[j] + h * k3[j];
    const DynamicsRates k4 = dynamics_rates(stage, u, d);
    for (int j = 0; j < kDynamicsSize; ++j) s[j] += sixth_h * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
  }
  // The position feeds nothing back: the midpoint rule on (v, phi) over the step is
  // accurate to O(dt^2) and spares the trigonometry in every RK4 stage.
  const double v_mid = 0.5 * (linear_velocity(x) + linear_velocity(s));
  const double phi_mid = 0.5 * (x[kPhi] + s[kPhi]);
  s[kPosX] = x[kPosX] + dt * v_mid * std::cos(phi_mid);
  s[kPosY] = x[kPosY] + dt * v_mid * std::sin(phi_mid);
  return s;
}

PlantState Plant::predict_dynamics(const PlantState& x, const Voltages& u, double dt) const {
  // Second-order Runge-Kutta (midpoint): its O(dt^3) error over half an inner period is
  // far below what the prediction must resolve, at half the cost of RK4. Element by
  // element as in integrate(); the position stays as it is (x + dt * 0).
  const WheelTorques none{};
  const double half_dt = 0.5 * dt;
  const DynamicsRates k1 = dynamics_rates(x, u, none);
  PlantState out = x;
  for (int j = 0; j < kDynamicsSize; ++j) out[j] = x[j] + half_dt * k1[j];
  const DynamicsRates k2 = dynamics_rates(out, u, none);
  for (int j = 0; j < kDynamicsSize; ++j) out[j] = x[j] + dt * k2[j];
  out[kPosX] = x[kPosX] + dt * 0.0;
  out[kPosY] = x[kPosY] + dt * 0.0;
  return out;
}

}  // namespace ddmr::core
