#pragma once
// The nonlinear robot (docs/theory.md §2): wheel speeds, heading, motor currents,
// plus the planar position for trajectory plots. Pure: no clock; inputs are held
// constant over each integration step (the drives apply zero-order-hold voltages).
#include <array>

#include <Eigen/Core>

#include "core/model/robot_params.hpp"

namespace ddmr::core {

enum PlantIndex : int {
  kOmegaL = 0,   // x1 = omega_l [rad/s]
  kOmegaR = 1,   // x2 = omega_r [rad/s]
  kPhi = 2,      // x3 = phi [rad], continuous (never wrapped)
  kCurrentL = 3, // x4 = i_l [A]
  kCurrentR = 4, // x5 = i_r [A]
  kPosX = 5,     // X [m] (not part of the 5-state model)
  kPosY = 6,     // Y [m]
  kPlantSize = 7
};
using PlantState = Eigen::Matrix<double, kPlantSize, 1>;

struct Voltages {
  double left = 0.0;   // u1 = V_l [V]
  double right = 0.0;  // u2 = V_r [V]
};

// External disturbance torques added to the wheel torques [N m].
struct WheelTorques {
  double left = 0.0;
  double right = 0.0;
};

// What the on-board sensors give layer 1 (paper's psi1..psi4).
struct WheelMeasurement {
  double omega_l;      // [rad/s]
  double omega_r;      // [rad/s]
  double omega_l_dot;  // [rad/s^2]
  double omega_r_dot;  // [rad/s^2]
};

class Plant {
 public:
  explicit Plant(const RobotParams& params);  // validates params

  const RobotParams& params() const { return params_; }

  PlantState derivative(const PlantState& x, const Voltages& u, const WheelTorques& d) const;

  // Wheel accelerations depend on the state (currents), not on the voltages.
  WheelMeasurement measure_wheels(const PlantState& x, const WheelTorques& d) const;

  double linear_velocity(const PlantState& x) const;  // y1 = v [m/s]
  double heading_rate(const PlantState& x) const;     // phi' [rad/s]
  double heading_acceleration(const PlantState& x, const WheelTorques& d) const;  // phi'' [rad/s^2]

  // The state at rest in the operating point: straight motion at speed v [m/s] with
  // heading phi [rad], currents balancing friction; and the voltages holding it.
  PlantState operating_point(double v, double phi) const;
  Voltages operating_voltages(double v) const;

  // Classical RK4 of the 5-state dynamics over dt [s] in `substeps` equal substeps,
  // u and d constant; the position by the midpoint rule over dt.
  PlantState integrate(const PlantState& x, const Voltages& u, const WheelTorques& d, double dt,
                       int substeps) const;

  // One RK2 step of the 5-state dynamics only (the position is left as it is): the
  // on-board controller's short-horizon prediction, without the trigonometry.
  PlantState predict_dynamics(const PlantState& x, const Voltages& u, double dt) const;

 private:
  // The rates of the 5-state dynamics, without the position's: what RK4 and the
  // prediction need, with nothing to store or to add for the two position entries.
  // Indexed by PlantIndex, kOmegaL..kCurrentR.
  static constexpr int kDynamicsSize = kCurrentR + 1;
  using DynamicsRates = std::array<double, kDynamicsSize>;
  DynamicsRates dynamics_rates(const PlantState& x, const Voltages& u, const WheelTorques& d) const;

  RobotParams params_;
  DerivedInertia inertia_;
  // Reciprocals of the hot path's divisors.
  double inv_M_, inv_J_, inv_rw_, inv_La_, heading_scale_;
};

// Defined here, not in plant.cpp: the RK4 stages and the on-board controller's midpoint
// passes call these 14 times per inner step (plant_substeps 2), and a call costs as much
// as the arithmetic. The same expressions, so the same results bit for bit.
inline double Plant::linear_velocity(const PlantState& x) const {
  return params_.wheel_radius * (x[kOmegaL] + x[kOmegaR]) / 2.0;
}

inline double Plant::heading_rate(const PlantState& x) const {
  return heading_scale_ * (x[kOmegaR] - x[kOmegaL]);
}

inline WheelMeasurement Plant::measure_wheels(const PlantState& x, const WheelTorques& d) const {
  const RobotParams& p = params_;
  const double v = linear_velocity(x);
  const double phi_dot = heading_rate(x);
  const double mcd = p.chassis_mass * p.com_offset;
  const double torque_l = p.torque_constant * x[kCurrentL] - p.viscous_friction * x[kOmegaL] + d.left;
  const double torque_r = p.torque_constant * x[kCurrentR] - p.viscous_friction * x[kOmegaR] + d.right;
  const double v_dot = (mcd * phi_dot * phi_dot + (torque_r + torque_l) * inv_rw_) * inv_M_;
  const double phi_ddot = (-mcd * phi_dot * v + p.half_track * (torque_r - torque_l) * inv_rw_) * inv_J_;
  return WheelMeasurement{x[kOmegaL], x[kOmegaR], (v_dot - p.half_track * phi_ddot) * inv_rw_,
                          (v_dot + p.half_track * phi_ddot) * inv_rw_};
}

}  // namespace ddmr::core
