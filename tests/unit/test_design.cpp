// The model-matching design and its stability bound tau_max (docs/theory.md §6, §7).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/base/config_error.hpp"
#include "core/design/design.hpp"
#include "core/model/reference_model.hpp"

namespace ddmr::core {
namespace {

TEST(Design, p_a_factorises_as_s_plus_chi1_times_the_delayed_quadratic_for_any_z) {
  const DesignParams d;
  const Polynomial p0 = characteristic_p0(d), p1 = characteristic_p1(d);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  for (int i = 0; i < 100; ++i) {
    const Complex s(u(rng), u(rng)), z(u(rng), u(rng));
    const Complex factored = (s + d.chi1) * (s * s + d.chi2 * s + z * d.chi3);
    EXPECT_LT(std::abs(p0(s) + z * p1(s) - factored), 1e-9 * std::abs(factored));
  }
}

// The linear loop of the paper's eq. (1) with the outer layer closed around it, in the
// Laplace domain with z = exp(-s tau):
//   (s^3 + l12 s^2 + l02 s + l02 z (rho1 s + rho0)) Y = l02 kappa W~,
//   W~ = z (k1 + k2 s) Y + G R,  G = c p_a H_m.
// So Y/R = l02 kappa G / (s^3 + l12 s^2 + l02 s + l02 z (rho1 s + rho0) - l02 kappa z (k1 + k2 s)),
// which must equal H_m for every s and tau.
TEST(Design, closed_loop_from_r_to_the_heading_equals_the_model_for_any_delay) {
  ReferenceModelParams mp;
  mp.time_constants = {0.04, 0.05, 0.06};
  const ReferenceModel model(mp);
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(-4.0, 4.0), tau(0.0, 0.8), k2(-0.5, 0.5);
  for (int i = 0; i < 200; ++i) {
    DesignParams d;
    d.k2 = k2(rng);
    const DesignGains g = derive_gains(d);
    const HeadingLayerGains& l = g.layer2;
    const Complex s(u(rng), u(rng));
    const Complex z = std::exp(-s * tau(rng));
    const Complex hm = model.numerator()(s) / model.denominator()(s);
    const Complex G = g.c * (characteristic_p0(d)(s) + z * characteristic_p1(d)(s)) * hm;
    const Complex den = s * s * s + l.lambda12 * s * s + l.lambda02 * s + l.lambda02 * z * (l.rho1 * s + l.rho0) -
                        l.lambda02 * l.kappa * z * (g.k1 + g.k2 * s);
    const Complex hc = l.lambda02 * l.kappa * G / den;
    EXPECT_LT(std::abs(hc - hm), 1e-9 * std::abs(hm)) << "s=" << s << " k2=" << d.k2;
  }
}

TEST(Design, gains_follow_the_papers_parameterisation) {
  const DesignParams d;
  const DesignGains g = derive_gains(d);
  EXPECT_DOUBLE_EQ(g.mu0, d.chi1);
  EXPECT_DOUBLE_EQ(g.eta1, d.chi2);
  EXPECT_DOUBLE_EQ(g.eta0, d.chi3 / (1.0 - d.k2 * d.chi1));
  EXPECT_DOUBLE_EQ(g.k1, d.k2 * d.chi1);
  EXPECT_DOUBLE_EQ(g.layer2.lambda02, d.chi2 * d.chi1);
  EXPECT_DOUBLE_EQ(g.layer2.lambda12, d.chi2 + d.chi1);
  EXPECT_DOUBLE_EQ(g.layer2.rho0, g.layer2.kappa);
  EXPECT_DOUBLE_EQ(g.layer2.rho1, g.eta0 / (g.eta1 * g.mu0));
}

TEST(StabilityBound, tau_max_is_half_a_second_for_the_papers_chi) {
  EXPECT_NEAR(tau_max(DesignParams{}), 0.5, 1e-6);
}

TEST(StabilityBound, tau_max_equals_the_exact_delay_margin) {
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> c2(20.0, 300.0), frac(0.05, 0.9), c1(0.2, 5.0);
  for (int i = 0; i < 20; ++i) {
    DesignParams d;
    d.chi2 = c2(rng);
    d.chi3 = frac(rng) * d.chi2 * d.chi2 / 4.0;
    d.chi1 = c1(rng);
    const StabilityReport r = analyse_stability(d, 0.1);
    EXPECT_NEAR(r.tau_max, r.margin.tau, 1e-6 * r.margin.tau) << "chi2=" << d.chi2 << " chi3=" << d.chi3;
  }
  const StabilityReport paper = analyse_stability(DesignParams{}, 0.3);
  EXPECT_NEAR(paper.margin.tau, 0.5, 1e-6);
  EXPECT_NEAR(paper.margin.frequency, 3.113, 1e-3);
}

TEST(StabilityBound, rightmost_root_crosses_zero_at_tau_max) {
  const DesignParams d;
  EXPECT_NEAR(analyse_stability(d, 0.45).rightmost_root.real(), -0.1630, 5e-4);
  EXPECT_NEAR(analyse_stability(d, 0.55).rightmost_root.real(), 0.1215, 5e-4);
  EXPECT_NEAR(analyse_stability(d, 0.2).rightmost_root.real(), -d.chi1, 1e-6);
  EXPECT_NEAR(analyse_stability(d, 0.5).rightmost_root.real(), 0.0, 1e-4);
}

void expect_violation(DesignParams d, const std::string& field, const std::string& rule_fragment) {
  try {
    d.validate();
    ADD_FAILURE() << "no error for " << field;
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), field);
    EXPECT_NE(e.rule().find(rule_fragment), std::string::npos) << e.what();
  }
}

TEST(DesignParams, each_constraint_violation_raises_its_own_error) {
  DesignParams d;
  d.chi1 = 0.0;
  expect_violation(d, "chi1", "> 0");
  d = {};
  d.chi2 = -1.0;
  expect_violation(d, "chi2", "> 0");
  d = {};
  d.chi3 = NAN;
  expect_violation(d, "chi3", "finite");
  d = {};
  d.chi3 = d.chi2 * d.chi2 / 4.0;
  expect_violation(d, "chi3", "chi3 < chi2^2/4");
  d = {};
  d.chi1 = (d.chi2 + std::sqrt(d.chi2 * d.chi2 - 4.0 * d.chi3)) / 2.0;
  expect_violation(d, "chi1", "must differ");
  d = {};
  d.chi1 = (d.chi2 - std::sqrt(d.chi2 * d.chi2 - 4.0 * d.chi3)) / 2.0;
  expect_violation(d, "chi1", "must differ");
  d = {};
  d.k2 = 1.0 / d.chi1;
  expect_violation(d, "k2", "k2 chi1 != 1");
  d = {};
  d.k2 = INFINITY;
  expect_violation(d, "k2", "finite");
  EXPECT_NO_THROW(DesignParams{}.validate());
}

}  // namespace
}  // namespace ddmr::core
