#include "core/model/robot_params.hpp"

#include <cmath>

#include "core/base/config_error.hpp"

namespace ddmr::core {

namespace {
void require_positive(double v, const char* field) {
  require(std::isfinite(v) && v > 0.0, field, "must be a finite number > 0", v);
}
}  // namespace

void RobotParams::validate() const {
  require_positive(wheel_radius, "wheel_radius");
  require_positive(half_track, "half_track");
  require_positive(chassis_mass, "chassis_mass");
  require_positive(wheel_mass, "wheel_mass");
  require(std::isfinite(com_offset), "com_offset", "must be a finite number", com_offset);
  require_positive(chassis_inertia, "chassis_inertia");
  require_positive(wheel_axle_inertia, "wheel_axle_inertia");
  require(std::isfinite(wheel_diameter_inertia) && wheel_diameter_inertia >= 0.0,
          "wheel_diameter_inertia", "must be a finite number >= 0", wheel_diameter_inertia);
  require_positive(armature_resistance, "armature_resistance");
  require_positive(armature_inductance, "armature_inductance");
  require_positive(torque_constant, "torque_constant");
  require_positive(back_emf_constant, "back_emf_constant");
  require(std::isfinite(viscous_friction) && viscous_friction >= 0.0, "viscous_friction",
          "must be a finite number >= 0", viscous_friction);
}

const std::array<RobotParamField, kRobotParamCount>& robot_param_fields() {
  using R = RobotParams;
  static const std::array<RobotParamField, kRobotParamCount> fields = {{
      {"wheel_radius", &R::wheel_radius, "m"},
      {"half_track", &R::half_track, "m"},
      {"chassis_mass", &R::chassis_mass, "kg"},
      {"wheel_mass", &R::wheel_mass, "kg"},
      {"com_offset", &R::com_offset, "m"},
      {"chassis_inertia", &R::chassis_inertia, "kg m^2"},
      {"wheel_axle_inertia", &R::wheel_axle_inertia, "kg m^2"},
      {"wheel_diameter_inertia", &R::wheel_diameter_inertia, "kg m^2"},
      {"armature_resistance", &R::armature_resistance, "Ohm"},
      {"armature_inductance", &R::armature_inductance, "H"},
      {"torque_constant", &R::torque_constant, "N m/A"},
      {"back_emf_constant", &R::back_emf_constant, "V s/rad"},
      {"viscous_friction", &R::viscous_friction, "N m s/rad"},
  }};
  return fields;
}

RobotParams with_relative_errors(const RobotParams& nominal, const std::array<double, kRobotParamCount>& relative) {
  RobotParams actual = nominal;
  const auto& fields = robot_param_fields();
  for (std::size_t i = 0; i < fields.size(); ++i) {
    // An error of 0 leaves the value untouched (not even the sign of a zero changes).
    if (relative[i] != 0.0) actual.*fields[i].member = nominal.*fields[i].member * (1.0 + relative[i]);
  }
  return actual;
}

DerivedInertia derive_inertia(const RobotParams& p) {
  const double rw2 = p.wheel_radius * p.wheel_radius;
  const double bw2 = p.half_track * p.half_track;
  DerivedInertia d{};
  d.total_mass = p.chassis_mass + 2.0 * p.wheel_mass;
  d.total_inertia = p.chassis_inertia + p.chassis_mass * p.com_offset * p.com_offset +
                    2.0 * p.wheel_mass * bw2 + 2.0 * p.wheel_diameter_inertia;
  d.translational = d.total_mass + 2.0 * p.wheel_axle_inertia / rw2;
  d.rotational = d.total_inertia + 2.0 * bw2 * p.wheel_axle_inertia / rw2;
  return d;
}

IoCoefficients io_coefficients(const RobotParams& p) {
  const DerivedInertia d = derive_inertia(p);
  const double M = d.translational;
  const double J = d.rotational;
  const double rw2 = p.wheel_radius * p.wheel_radius;
  const double bw2 = p.half_track * p.half_track;
  const double Ra = p.armature_resistance;
  const double La = p.armature_inductance;
  const double beta = p.viscous_friction;
  const double mcd = p.chassis_mass * p.com_offset;
  const double electro = Ra * beta + p.torque_constant * p.back_emf_constant;

  IoCoefficients a{};
  a.a11 = Ra / La + 2.0 * beta / (rw2 * M);
  a.a12 = 2.0 * electro / (rw2 * M * La);
  a.a13 = -2.0 * mcd / M;
  a.a14 = -Ra * mcd / (La * M);
  a.a15 = p.torque_constant / (p.wheel_radius * M * La);
  a.a21 = Ra / La + 2.0 * bw2 * beta / (rw2 * J);
  a.a22 = 2.0 * bw2 * electro / (rw2 * J * La);
  a.a23 = mcd / J;
  a.a24 = Ra * mcd / (La * J);
  a.a25 = mcd / J;
  // Negative: u1 - u2 = V_l - V_r turns the robot clockwise.
  a.a26 = -p.half_track * p.torque_constant / (p.wheel_radius * J * La);
  return a;
}

}  // namespace ddmr::core
