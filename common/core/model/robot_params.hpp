#pragma once
// Physical parameters of the differential-drive robot (with the default robot's values)
// and the coefficients a_ij of its input/output relation, always derived here
// (docs/theory.md §2.1, §3).
#include <array>
#include <cstddef>

namespace ddmr::core {

struct RobotParams {
  double wheel_radius = 0.0975;            // r_W [m]
  double half_track = 0.165;               // b_W [m], half the distance between the wheel hubs
  double chassis_mass = 9.0;               // m_c [kg]
  double wheel_mass = 0.5;                 // m_w [kg], one wheel with its motor
  double com_offset = 0.05;                // d [m], chassis centre of mass ahead of the axle (may be < 0)
  double chassis_inertia = 0.15;           // I_c [kg m^2], vertical axis through the chassis CoM
  double wheel_axle_inertia = 0.0025;      // I_w [kg m^2], about the axle, gear and rotor reflected
  double wheel_diameter_inertia = 0.0012;  // I_m [kg m^2], about a wheel diameter
  double armature_resistance = 0.71;       // R_a [Ohm]
  double armature_inductance = 0.66e-3;    // L_a [H]
  double torque_constant = 0.45;           // K_t [N m/A], at the wheel (gearbox included)
  double back_emf_constant = 0.45;         // K_b [V s/rad], at the wheel (gearbox included)
  double viscous_friction = 0.01;          // beta [N m s/rad], at the wheel (>= 0)

  // Throws ConfigError naming the field and the rule.
  void validate() const;
};

// Every parameter by its name (the YAML key) and unit, in declaration order: the
// scenario's robot and plant_error sections are built from this one list.
struct RobotParamField {
  const char* name;
  double RobotParams::*member;
  const char* unit;
};
constexpr std::size_t kRobotParamCount = 13;
const std::array<RobotParamField, kRobotParamCount>& robot_param_fields();

// The robot with each parameter off by its relative error (robot_param_fields() order):
// value = nominal * (1 + error). Not validated: the caller decides what an unphysical
// result means.
RobotParams with_relative_errors(const RobotParams& nominal, const std::array<double, kRobotParamCount>& relative);

// The lumped masses and inertias m, I, M, J of the equations of motion.
struct DerivedInertia {
  double total_mass;        // m = m_c + 2 m_w [kg]
  double total_inertia;     // I = I_c + m_c d^2 + 2 m_w b_W^2 + 2 I_m [kg m^2]
  double translational;     // M = m + 2 I_w / r_W^2 [kg]
  double rotational;        // J = I + 2 b_W^2 I_w / r_W^2 [kg m^2]
};
DerivedInertia derive_inertia(const RobotParams& p);

// y1''  = -a11 y1' - a12 y1 - a13 y2' y2'' - a14 (y2')^2 + a15 (u1 + u2)
// y2''' = -a21 y2'' - a22 y2' - a23 y1 y2'' - a24 y1 y2' - a25 y1' y2' + a26 (u1 - u2)
struct IoCoefficients {
  double a11, a12, a13, a14, a15;
  double a21, a22, a23, a24, a25, a26;
};
IoCoefficients io_coefficients(const RobotParams& p);

}  // namespace ddmr::core
