// The plant, its I/O relation and the robot's inner layers (docs/theory.md §2-§4).
#include <gtest/gtest.h>

#include <cmath>
#include <ostream>
#include <random>

#include "core/base/config_error.hpp"
#include "core/design/design.hpp"
#include "core/control/onboard_controller.hpp"
#include "core/model/plant.hpp"
#include "core/config/scenario.hpp"

namespace ddmr::core {
namespace {

// The output derivatives of the plant at state x under voltages u. v' and phi'' are
// quadratic functions of the state, so a central difference along the vector field f
// gives their time derivative exactly (up to round-off): no truncation error.
struct OutputDerivatives {
  double y1, y1_dot, y1_ddot;
  double y2_dot, y2_ddot, y2_dddot;
};

OutputDerivatives output_derivatives(const Plant& plant, const PlantState& x, const Voltages& u) {
  const WheelTorques none{};
  const PlantState f = plant.derivative(x, u, none);
  auto v_dot = [&](const PlantState& s) {
    const WheelMeasurement m = plant.measure_wheels(s, none);
    return plant.params().wheel_radius * (m.omega_l_dot + m.omega_r_dot) / 2.0;
  };
  auto phi_ddot = [&](const PlantState& s) { return plant.heading_acceleration(s, none); };
  const double eps = 1e-4 / std::max(1.0, f.head<5>().cwiseAbs().maxCoeff());
  const PlantState plus = x + eps * f, minus = x - eps * f;
  OutputDerivatives d{};
  d.y1 = plant.linear_velocity(x);
  d.y1_dot = v_dot(x);
  d.y1_ddot = (v_dot(plus) - v_dot(minus)) / (2.0 * eps);
  d.y2_dot = plant.heading_rate(x);
  d.y2_ddot = phi_ddot(x);
  d.y2_dddot = (phi_ddot(plus) - phi_ddot(minus)) / (2.0 * eps);
  return d;
}

PlantState random_state(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> omega(-20.0, 20.0), phi(-10.0, 10.0), current(-5.0, 5.0);
  PlantState x;
  x << omega(rng), omega(rng), phi(rng), current(rng), current(rng), 0.0, 0.0;
  return x;
}

// A robot unlike the default one (every parameter scaled by 0.5..1.5, d negative),
// so that the relation is not checked on one parameter set only.
RobotParams odd_robot() {
  RobotParams p;
  p.wheel_radius *= 1.3;
  p.half_track *= 0.7;
  p.chassis_mass *= 1.4;
  p.wheel_mass *= 0.6;
  p.com_offset = -0.08;
  p.chassis_inertia *= 1.5;
  p.wheel_axle_inertia *= 0.5;
  p.wheel_diameter_inertia *= 1.2;
  p.armature_resistance *= 0.8;
  p.armature_inductance *= 1.5;
  p.torque_constant *= 1.1;
  p.back_emf_constant *= 0.9;
  p.viscous_friction *= 1.4;
  return p;
}

double relative_error(double lhs, double rhs, double scale) { return std::abs(lhs - rhs) / std::max(scale, 1e-300); }

class IoRelation : public ::testing::TestWithParam<RobotParams> {};
}  // namespace

// How gtest shows a robot in a failure message: a few of its parameters, not a byte dump.
void PrintTo(const RobotParams& p, std::ostream* os) {
  *os << "robot(r_W " << p.wheel_radius << " m, b_W " << p.half_track << " m, m_c " << p.chassis_mass << " kg)";
}

namespace {

TEST_P(IoRelation, holds_at_random_states_and_inputs_to_1e9) {
  const Plant plant(GetParam());
  const IoCoefficients a = io_coefficients(GetParam());
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> volts(-12.0, 12.0);
  for (int trial = 0; trial < 200; ++trial) {
    const PlantState x = random_state(rng);
    const Voltages u{volts(rng), volts(rng)};
    const OutputDerivatives d = output_derivatives(plant, x, u);

    const double t1[] = {-a.a11 * d.y1_dot, -a.a12 * d.y1, -a.a13 * d.y2_dot * d.y2_ddot,
                         -a.a14 * d.y2_dot * d.y2_dot, a.a15 * (u.left + u.right)};
    const double t2[] = {-a.a21 * d.y2_ddot,         -a.a22 * d.y2_dot,          -a.a23 * d.y1 * d.y2_ddot,
                         -a.a24 * d.y1 * d.y2_dot,   -a.a25 * d.y1_dot * d.y2_dot, a.a26 * (u.left - u.right)};
    double rhs1 = 0, scale1 = 0, rhs2 = 0, scale2 = 0;
    for (double t : t1) rhs1 += t, scale1 += std::abs(t);
    for (double t : t2) rhs2 += t, scale2 += std::abs(t);
    EXPECT_LT(relative_error(d.y1_ddot, rhs1, scale1), 1e-9) << "trial " << trial;
    EXPECT_LT(relative_error(d.y2_dddot, rhs2, scale2), 1e-9) << "trial " << trial;
  }
}

// Named by robot ("default_robot", "odd_robot"), not by gtest's byte dump of the struct.
INSTANTIATE_TEST_SUITE_P(DefaultAndOddRobot, IoRelation, ::testing::Values(RobotParams{}, odd_robot()),
                         [](const ::testing::TestParamInfo<RobotParams>& p) {
                           return p.index == 0 ? "default_robot" : "odd_robot";
                         });

TEST(IoCoefficients, a26_is_negative_because_vl_minus_vr_turns_clockwise) {
  EXPECT_LT(io_coefficients(RobotParams{}).a26, 0.0);
  EXPECT_GT(io_coefficients(RobotParams{}).a15, 0.0);
}

struct DecouplingResiduals {
  double velocity;  // y1'' + l11 y1' + l01 y1 - l01 w1, relative to its terms
  double heading;   // y2''' + l12 y2'' + l02 y2' - l02 w2, relative to its terms
  double velocity_abs, heading_abs;
};

DecouplingResiduals residuals(const Plant& plant, const PlantState& x, const Voltages& u, const InnerTuning& inner,
                              const HeadingLayerGains& g, double w1, double w2) {
  const OutputDerivatives d = output_derivatives(plant, x, u);
  DecouplingResiduals r{};
  r.velocity_abs = d.y1_ddot + inner.lambda11 * d.y1_dot + inner.lambda01 * d.y1 - inner.lambda01 * w1;
  r.heading_abs = d.y2_dddot + g.lambda12 * d.y2_ddot + g.lambda02 * d.y2_dot - g.lambda02 * w2;
  r.velocity = std::abs(r.velocity_abs) / (std::abs(d.y1_ddot) + std::abs(inner.lambda11 * d.y1_dot) +
                                           std::abs(inner.lambda01 * d.y1) + std::abs(inner.lambda01 * w1));
  r.heading = std::abs(r.heading_abs) / (std::abs(d.y2_dddot) + std::abs(g.lambda12 * d.y2_ddot) +
                                         std::abs(g.lambda02 * d.y2_dot) + std::abs(g.lambda02 * w2));
  return r;
}

TEST(DecouplingLayer, places_both_linear_closed_loops_exactly_in_continuous_time) {
  const RobotParams robot = odd_robot();
  const Plant plant(robot);
  const InnerTuning inner;
  const HeadingLayerGains g = derive_gains(DesignParams{}).layer2;
  const OnboardController controller(robot, inner, g);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> cmd(-2.0, 2.0);
  for (int trial = 0; trial < 200; ++trial) {
    const PlantState x = random_state(rng);
    const double w1 = cmd(rng), w2 = cmd(rng);
    const Voltages u = controller.decoupling_layer(plant.measure_wheels(x, {}), w1, w2);
    const DecouplingResiduals r = residuals(plant, x, u, inner, g, w1, w2);
    EXPECT_LT(r.velocity, 1e-9) << "trial " << trial;
    EXPECT_LT(r.heading, 1e-9) << "trial " << trial;
  }
}

// Documents the correction of the paper's u2 (docs/theory.md §4.2): its printed u2 lacks
// -(a21 - lambda12) y2''/(2 a26), and then the loops are neither placed nor decoupled.
TEST(DecouplingLayer, the_papers_printed_u2_does_not_decouple) {
  const RobotParams robot;
  const Plant plant(robot);
  const InnerTuning inner;
  const HeadingLayerGains g = derive_gains(DesignParams{}).layer2;
  const OnboardController controller(robot, inner, g);
  const IoCoefficients a = io_coefficients(robot);
  std::mt19937_64 rng(5);
  for (int trial = 0; trial < 50; ++trial) {
    const PlantState x = random_state(rng);
    const WheelMeasurement m = plant.measure_wheels(x, {});
    const double y2_ddot = robot.wheel_radius * (m.omega_r_dot - m.omega_l_dot) / (2.0 * robot.half_track);
    Voltages u = controller.decoupling_layer(m, 0.3, 0.1);
    const double missing = -(a.a21 - g.lambda12) * y2_ddot / (2.0 * a.a26);
    u.right -= missing;  // the paper's u2
    const DecouplingResiduals r = residuals(plant, x, u, inner, g, 0.3, 0.1);
    // Derived by hand: u1 + u2 and u1 - u2 both move by -/+ missing.
    EXPECT_NEAR(r.velocity_abs, -a.a15 * missing, 1e-6 * std::abs(a.a15 * missing) + 1e-9);
    EXPECT_NEAR(r.heading_abs, a.a26 * missing, 1e-6 * std::abs(a.a26 * missing) + 1e-9);
    if (std::abs(y2_ddot) > 1.0) {
      EXPECT_GT(r.heading, 1e-3) << "trial " << trial;
    }
  }
}

TEST(Plant, rests_at_the_operating_point_under_its_voltages) {
  const Plant plant(RobotParams{});
  const PlantState x0 = plant.operating_point(0.5, 1.0);
  const Voltages u = plant.operating_voltages(0.5);
  const PlantState f = plant.derivative(x0, u, {});
  EXPECT_NEAR(plant.linear_velocity(x0), 0.5, 1e-15);
  for (int i = 0; i < 5; ++i) EXPECT_NEAR(f[i], 0.0, 1e-12) << "state " << i;
  EXPECT_NEAR(f[kPosX], 0.5 * std::cos(1.0), 1e-15);
  const PlantState x1 = plant.integrate(x0, u, {}, 0.01, 100);
  for (int i = 0; i < 5; ++i) EXPECT_NEAR(x1[i], x0[i], 1e-12) << "state " << i;
}

// The electrical time constant L_a/R_a is about 0.93 ms, an inner period 0.1 ms. RK4's
// error must fall as n^-4 with the substeps n, and at the default substeps stay below
// 1e-7 A on a violent 3.5 A current transient (test_closed_loop shows that the tracking
// is then the same as with 16 substeps).
TEST(Plant, rk4_substeps_resolve_the_motor_current_transient) {
  const Plant plant(RobotParams{});
  PlantState x = plant.operating_point(0.5, 1.0);
  x[kCurrentL] += 2.0;  // far from equilibrium: fast current transient
  x[kCurrentR] -= 1.5;
  const Voltages u{6.0, -3.0};
  const PlantState reference = plant.integrate(x, u, {}, 1e-4, 512);
  auto error = [&](int substeps) {
    return (plant.integrate(x, u, {}, 1e-4, substeps) - reference).head<5>().cwiseAbs().maxCoeff();
  };
  EXPECT_NEAR(error(1) / error(2), 16.0, 2.0);  // fourth order
  EXPECT_LT(error(Rates{}.plant_substeps), 1e-7);
}

TEST(Plant, disturbance_torques_enter_the_wheel_torques) {
  const Plant plant(RobotParams{});
  const PlantState x = plant.operating_point(0.5, 0.0);
  const WheelMeasurement calm = plant.measure_wheels(x, {});
  const WheelMeasurement pushed = plant.measure_wheels(x, WheelTorques{0.1, 0.1});
  const DerivedInertia in = derive_inertia(RobotParams{});
  const double rw = RobotParams{}.wheel_radius;
  // Equal torques only accelerate: v' = 0.2 / (r_W M), no turning.
  EXPECT_NEAR(rw * (pushed.omega_l_dot - calm.omega_l_dot), 0.2 / (rw * in.translational), 1e-12);
  EXPECT_NEAR(pushed.omega_l_dot - calm.omega_l_dot, pushed.omega_r_dot - calm.omega_r_dot, 1e-12);
}

TEST(RobotParams, each_rule_names_its_field) {
  const auto fails_on = [](auto mutate, const std::string& field) {
    RobotParams p;
    mutate(p);
    try {
      p.validate();
      ADD_FAILURE() << "no error for " << field;
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.field(), field);
    }
  };
  fails_on([](RobotParams& p) { p.wheel_radius = 0; }, "wheel_radius");
  fails_on([](RobotParams& p) { p.half_track = -1; }, "half_track");
  fails_on([](RobotParams& p) { p.chassis_mass = NAN; }, "chassis_mass");
  fails_on([](RobotParams& p) { p.wheel_mass = 0; }, "wheel_mass");
  fails_on([](RobotParams& p) { p.com_offset = INFINITY; }, "com_offset");
  fails_on([](RobotParams& p) { p.chassis_inertia = 0; }, "chassis_inertia");
  fails_on([](RobotParams& p) { p.wheel_axle_inertia = 0; }, "wheel_axle_inertia");
  fails_on([](RobotParams& p) { p.wheel_diameter_inertia = -1e-3; }, "wheel_diameter_inertia");
  fails_on([](RobotParams& p) { p.armature_resistance = 0; }, "armature_resistance");
  fails_on([](RobotParams& p) { p.armature_inductance = 0; }, "armature_inductance");
  fails_on([](RobotParams& p) { p.torque_constant = 0; }, "torque_constant");
  fails_on([](RobotParams& p) { p.back_emf_constant = -0.1; }, "back_emf_constant");
  fails_on([](RobotParams& p) { p.viscous_friction = -0.01; }, "viscous_friction");
  EXPECT_NO_THROW(RobotParams{}.validate());
}

}  // namespace
}  // namespace ddmr::core
