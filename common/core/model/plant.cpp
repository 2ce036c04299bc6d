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

PlantState Plant::derivative(const PlantState& x, const Voltages& u, const WheelTorques& d) const {
  return derivative_impl<true>(x, u, d);
}

template <bool kWithPosition>
PlantState Plant::derivative_impl(const PlantState& x, const Voltages& u, const WheelTorques& d) const {
  const RobotParams& p = params_;
  const WheelMeasurement wheels = measure_wheels(x, d);
  PlantState dx;
  dx[kOmegaL] = wheels.omega_l_dot;
  dx[kOmegaR] = wheels.omega_r_dot;
  dx[kPhi] = heading_rate(x);
  dx[kCurrentL] = (u.left - p.armature_resistance * x[kCurrentL] - p.back_emf_constant * x[kOmegaL]) * inv_La_;
  dx[kCurrentR] = (u.right - p.armature_resistance * x[kCurrentR] - p.back_emf_constant * x[kOmegaR]) * inv_La_;
  if constexpr (kWithPosition) {
    const double v = linear_velocity(x);
    dx[kPosX] = v * std::cos(x[kPhi]);
    dx[kPosY] = v * std::sin(x[kPhi]);
  } else {
    dx[kPosX] = 0.0;
    dx[kPosY] = 0.0;
  }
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
  const double h = dt / substeps;
  PlantState s = x;
  for (int i = 0; i < substeps; ++i) {
    const PlantState k1 = derivative_impl<false>(s, u, d);
    const PlantState k2 = derivative_impl<false>(s + 0.5 * h * k1, u, d);
    const PlantState k3 = derivative_impl<false>(s + 0.5 * h * k2, u, d);
    const PlantState k4 = derivative_impl<false>(s + h * k3, u, d);
    s += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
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
  // far below what the prediction must resolve, at half the cost of RK4.
  const WheelTorques none{};
  const PlantState k1 = derivative_impl<false>(x, u, none);
  return x + dt * derivative_impl<false>(x + 0.5 * dt * k1, u, none);
}

}  // namespace ddmr::core
