// The reference model H_m, its state-space realisation and exact discretisation.
#include <gtest/gtest.h>

#include <cmath>

#include "core/base/config_error.hpp"
#include "core/math/linear_model.hpp"
#include "core/model/reference_model.hpp"

namespace ddmr::core {
namespace {

ReferenceModelParams paper_model() {
  ReferenceModelParams p;
  p.time_constants = {0.04, 0.05, 0.06};
  return p;
}

// Step response of 1/prod(T_i s + 1) with distinct T_i, by partial fractions:
// y(t) = 1 - sum_i T_i^(n-1) / prod_{j != i} (T_i - T_j) exp(-t/T_i), and its k-th
// derivative -sum_i c_i (-1/T_i)^k exp(-t/T_i). The terms nearly cancel for close T_i,
// so `scale` (the sum of their magnitudes) is what round-off is relative to.
double step_response_derivative(const std::vector<double>& T, double t, int k, double* scale = nullptr) {
  double y = k == 0 ? 1.0 : 0.0;
  double s = std::abs(y);
  for (std::size_t i = 0; i < T.size(); ++i) {
    double c = std::pow(T[i], static_cast<double>(T.size() - 1));
    for (std::size_t j = 0; j < T.size(); ++j)
      if (j != i) c /= (T[i] - T[j]);
    const double term = c * std::pow(-1.0 / T[i], k) * std::exp(-t / T[i]);
    y -= term;
    s += std::abs(term);
  }
  if (scale) *scale = s;
  return y;
}

TEST(ReferenceModel, time_constants_give_the_papers_third_order_model) {
  const ReferenceModel m(paper_model());
  EXPECT_EQ(m.relative_degree(), 3);
  EXPECT_NEAR(m.dc_gain(), 1.0, 1e-15);
  // D_m = (0.04 s + 1)(0.05 s + 1)(0.06 s + 1), made monic.
  const double lead = 0.04 * 0.05 * 0.06;
  EXPECT_NEAR(m.denominator().coefficients()[0], 1.0 / lead, 1e-9);
  EXPECT_NEAR(m.denominator().coefficients()[1], (0.04 + 0.05 + 0.06) / lead, 1e-9);
  EXPECT_NEAR(m.denominator().coefficients()[2], (0.04 * 0.05 + 0.04 * 0.06 + 0.05 * 0.06) / lead, 1e-9);
  EXPECT_DOUBLE_EQ(m.denominator().leading(), 1.0);
}

TEST(ReferenceModel, coefficients_and_time_constants_describe_the_same_model) {
  ReferenceModelParams p;
  p.numerator = {2.0};
  p.denominator = {0.04 * 0.05 * 0.06, 0.04 * 0.05 + 0.04 * 0.06 + 0.05 * 0.06, 0.15, 1.0};
  const ReferenceModel by_coefficients(p);
  ReferenceModelParams q = paper_model();
  q.gain = 2.0;
  const ReferenceModel by_time_constants(q);
  for (int i = 0; i <= 3; ++i) {
    EXPECT_NEAR(by_coefficients.denominator().coefficients()[i], by_time_constants.denominator().coefficients()[i],
                1e-9 * std::abs(by_time_constants.denominator().coefficients()[i]));
  }
  EXPECT_NEAR(by_coefficients.dc_gain(), 2.0, 1e-12);
}

TEST(ReferenceModel, output_derivatives_from_the_state_are_exact) {
  const std::vector<double> T = {0.04, 0.05, 0.06};
  const ReferenceModel m(paper_model());
  const StateSpace& ss = m.realization();
  for (double t : {0.0, 0.01, 0.05, 0.2, 0.7}) {
    const ZohDiscretization d = discretize_zoh(ss, t);
    const Eigen::VectorXd x = d.Gamma * 1.0;  // from rest, unit step
    for (int k = 0; k <= 5; ++k) {
      double scale = 0.0;
      const double expected = step_response_derivative(T, t, k, &scale);
      EXPECT_NEAR(m.output_derivative(x, 1.0, k), expected, 1e-10 * scale)
          << "t=" << t << " k=" << k;
    }
  }
}

TEST(SampledTrajectory, is_exact_between_samples_for_a_held_input) {
  const std::vector<double> T = {0.04, 0.05, 0.06};
  const ReferenceModel m(paper_model());
  SampledTrajectory traj(m.realization(), 0.0);
  const TimeNs period = 1'000'000;
  for (TimeNs t = 0; t <= 300 * period; t += period) traj.advance(t, 1.0);
  for (TimeNs q : {TimeNs{123'456'789}, TimeNs{250'000'001}, TimeNs{299'999'999}}) {
    EXPECT_NEAR(traj.output_at(q), step_response_derivative(T, to_seconds(q), 0), 1e-12) << q;
  }
  EXPECT_NEAR(traj.output_at(-5), 0.0, 1e-15);  // at rest before the first sample
}

TEST(MatrixExponential, of_a_rotation_generator_is_a_rotation) {
  Eigen::MatrixXd M(2, 2);
  const double theta = 7.3;  // several squarings
  M << 0.0, -theta, theta, 0.0;
  const Eigen::MatrixXd E = matrix_exponential(M);
  EXPECT_NEAR(E(0, 0), std::cos(theta), 1e-13);
  EXPECT_NEAR(E(1, 0), std::sin(theta), 1e-13);
  EXPECT_NEAR(E(0, 1), -std::sin(theta), 1e-13);
}

void expect_rejected(const ReferenceModelParams& p, const std::string& field, const std::string& fragment) {
  try {
    ReferenceModel m(p);
    ADD_FAILURE() << "accepted a model that violates: " << fragment;
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), field) << e.what();
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

TEST(ReferenceModel, rejects_unstable_improper_and_ambiguous_models) {
  ReferenceModelParams unstable;
  unstable.numerator = {1.0};
  unstable.denominator = {1.0, 1.0, -2.0, 1.0};  // has a root with Re > 0
  expect_rejected(unstable, "reference_model.denominator", "stable");

  ReferenceModelParams improper;
  improper.numerator = {1.0, 1.0};
  improper.denominator = {1.0, 3.0, 3.0, 1.0};  // relative degree 2
  expect_rejected(improper, "reference_model.denominator", "deg numerator + 3");

  ReferenceModelParams both = paper_model();
  both.numerator = {1.0};
  both.denominator = {1.0, 3.0, 3.0, 1.0};
  expect_rejected(both, "reference_model", "not both");

  expect_rejected(ReferenceModelParams{}, "reference_model", "either");

  ReferenceModelParams two = paper_model();
  two.time_constants = {0.04, 0.05};
  expect_rejected(two, "reference_model.time_constants", "at least 3");

  ReferenceModelParams negative = paper_model();
  negative.time_constants[1] = -0.05;
  expect_rejected(negative, "reference_model.time_constants[1]", "> 0");

  ReferenceModelParams zero_gain = paper_model();
  zero_gain.gain = 0.0;
  expect_rejected(zero_gain, "reference_model.gain", "non-zero");

  ReferenceModelParams nan_coefficient;
  nan_coefficient.numerator = {NAN};
  nan_coefficient.denominator = {1.0, 3.0, 3.0, 1.0};
  expect_rejected(nan_coefficient, "reference_model.numerator[0]", "finite");

  ReferenceModelParams marginal;
  marginal.numerator = {1.0};
  marginal.denominator = {1.0, 1.0, 1.0, 0.0};  // pole at 0
  expect_rejected(marginal, "reference_model.denominator", "stable");
}

}  // namespace
}  // namespace ddmr::core
