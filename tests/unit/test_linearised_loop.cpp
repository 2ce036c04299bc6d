// The closed loop linearised for a true robot apart from the nominal one: with no error it
// must be the design's p_a and the velocity loop's double pole; with error, its
// equilibrium must be one of the nonlinear loop, and the tolerances must sit on the
// stability boundary.
#include <gtest/gtest.h>

#include <cmath>

#include "core/control/linearised_loop.hpp"

namespace ddmr::core {
namespace {

LoopModel paper_loop() {
  LoopModel m;  // every default is the paper scenario's
  m.truth = m.nominal;
  return m;
}

std::size_t index_of(const char* name) {
  const auto& f = robot_param_fields();
  for (std::size_t i = 0; i < f.size(); ++i) {
    if (std::string(f[i].name) == name) return i;
  }
  throw std::invalid_argument(name);
}

void expect_same_polynomial(const Polynomial& got, const Polynomial& want, double relative) {
  ASSERT_EQ(got.degree(), want.degree());
  double scale = 0.0;
  for (double c : want.coefficients()) scale = std::max(scale, std::abs(c));
  for (int k = 0; k <= want.degree(); ++k) {
    EXPECT_NEAR(got.coefficients()[k], want.coefficients()[k], relative * scale) << "coefficient of s^" << k;
  }
}

TEST(LinearisedLoop, with_an_exact_model_the_heading_channel_is_the_designs_p_a) {
  const LoopModel m = paper_loop();
  const LinearisedLoop l = linearise_loop(m);
  expect_same_polynomial(l.heading_p0, characteristic_p0(m.design), 1e-7);
  // p1 = chi3 (s + chi1): its s^2 coefficient must vanish to round-off.
  ASSERT_LE(l.heading_p1.degree(), 2);
  const Polynomial p1 = characteristic_p1(m.design);
  EXPECT_NEAR(l.heading_p1.coefficients()[0], p1.coefficients()[0], 1e-7 * p1.coefficients()[0]);
  EXPECT_NEAR(l.heading_p1.coefficients()[1], p1.coefficients()[1], 1e-7 * p1.coefficients()[0]);
  if (l.heading_p1.degree() == 2) {
    EXPECT_NEAR(l.heading_p1.coefficients()[2], 0.0, 1e-9 * p1.coefficients()[0]);
  }
  expect_same_polynomial(l.velocity_channel, Polynomial({m.inner.lambda01, m.inner.lambda11, 1.0}), 1e-7);
  EXPECT_NEAR(l.velocity, m.velocity_command, 1e-9);
  EXPECT_LT(l.coupling, 1e-9);

  const LoopRoots r = loop_roots(l, 0.3);
  const Complex want = analyse_stability(m.design, 0.3).rightmost_root;
  EXPECT_NEAR(r.heading.real(), want.real(), 1e-6);
  EXPECT_NEAR(r.heading.imag(), want.imag(), 1e-6);
  EXPECT_NEAR(r.velocity.real(), -10.0, 1e-3);  // the double pole at -10 (split by round-off)
  EXPECT_TRUE(loop_stable(l, 0.3));
  EXPECT_FALSE(loop_stable(l, 0.55));  // beyond tau_max = 0.5 s
}

TEST(LinearisedLoop, with_model_error_its_equilibrium_is_one_of_the_nonlinear_loop) {
  LoopModel m = paper_loop();
  std::array<double, kRobotParamCount> e{};
  e[index_of("torque_constant")] = 0.01;
  e[index_of("chassis_mass")] = 0.2;
  m.truth = with_relative_errors(m.nominal, e);
  const LinearisedLoop l = linearise_loop(m);
  // Layer 1 no longer cancels the back-EMF term exactly: the robot settles off w1.
  EXPECT_GT(std::abs(l.velocity - m.velocity_command), 1e-4);
  const Plant truth(m.truth), nominal(m.nominal);
  const OnboardController controller(m.nominal, m.inner, derive_gains(m.design).layer2);
  const Voltages u = controller.decoupling_layer(nominal.measure_wheels(l.equilibrium, {}), m.velocity_command, 0.0);
  const PlantState rate = truth.derivative(l.equilibrium, u, {});
  for (int i : {kOmegaL, kOmegaR, kPhi, kCurrentL, kCurrentR}) EXPECT_NEAR(rate[i], 0.0, 1e-8) << "state " << i;
  EXPECT_LT(l.coupling, 1e-9);
  EXPECT_GT(std::abs(l.heading_p0.coefficients()[2] - characteristic_p0(m.design).coefficients()[2]), 1e-3);
}

TEST(LinearisedLoop, a_tolerated_error_is_stable_just_inside_and_unstable_just_beyond) {
  const LoopModel m = paper_loop();
  for (const char* name : {"back_emf_constant", "chassis_inertia"}) {
    const std::size_t p = index_of(name);
    const ParameterTolerance t = tolerated_error(m, p, 0.3, 0.9);
    for (const double sign : {-1.0, 1.0}) {
      const double bound = sign < 0 ? t.below : t.above;
      const bool capped = sign < 0 ? t.below_capped : t.above_capped;
      EXPECT_GT(bound, 0.0) << name;
      std::array<double, kRobotParamCount> e{};
      e[p] = sign * bound * 0.99;
      LoopModel inside = m;
      inside.truth = with_relative_errors(m.nominal, e);
      EXPECT_TRUE(loop_stable(linearise_loop(inside), 0.3)) << name << " at " << e[p];
      if (capped) continue;
      e[p] = sign * std::min(bound * 1.01, 0.9);
      LoopModel beyond = m;
      beyond.truth = with_relative_errors(m.nominal, e);
      EXPECT_FALSE(loop_stable(linearise_loop(beyond), 0.3)) << name << " at " << e[p];
      const LoopRoots& r = sign < 0 ? t.root_below : t.root_above;
      EXPECT_NEAR(r.rightmost().real(), 0.0, 0.05) << name << ": the root crosses the axis there";
    }
  }
}

TEST(LinearisedLoop, the_uniform_bound_is_no_larger_than_any_single_parameters_tolerance) {
  const LoopModel m = paper_loop();
  const std::vector<std::size_t> ps = {index_of("chassis_mass"), index_of("chassis_inertia"),
                                       index_of("back_emf_constant")};
  const UniformBound u = uniform_error_bound(m, ps, 0.3, 0.5);
  EXPECT_EQ(u.vertices, 8U);
  EXPECT_GT(u.epsilon, 0.0);
  for (std::size_t p : ps) {
    const ParameterTolerance t = tolerated_error(m, p, 0.3, 0.5);
    EXPECT_LE(u.epsilon, std::min(t.below, t.above) + 1e-4 * 0.5) << robot_param_fields()[p].name;
  }
  ASSERT_FALSE(u.capped);
  EXPECT_FALSE(u.worst_roots.stable());
}

}  // namespace
}  // namespace ddmr::core
