#pragma once
// The reference model H_m = N_m/D_m that the heading is made to match (docs/theory.md §6.3):
// given by coefficients or by time constants, checked (stable, deg D_m >= deg N_m + 3),
// realised in state space.
#include <string>
#include <vector>

#include "core/math/linear_model.hpp"
#include "core/math/quasi_polynomial.hpp"

namespace ddmr::core {

struct ReferenceModelParams {
  // Either time constants: H_m = gain / prod_i (T_i s + 1)  (T_i [s] > 0) ...
  std::vector<double> time_constants;
  double gain = 1.0;
  // ... or coefficients in descending powers of s (MATLAB's tf order).
  std::vector<double> numerator;
  std::vector<double> denominator;

  // Throws ConfigError naming the field: exactly one form, finite values,
  // proper enough for the precompensator, stable.
  void validate() const;
};

class ReferenceModel {
 public:
  explicit ReferenceModel(const ReferenceModelParams& params);  // validates

  const Polynomial& numerator() const { return num_; }    // ascending
  const Polynomial& denominator() const { return den_; }  // ascending, monic
  int relative_degree() const { return den_.degree() - num_.degree(); }
  double dc_gain() const;
  const StateSpace& realization() const { return ss_; }
  std::string describe() const;

  // y^(order) for the state x under an input r held constant: C A^k x + C A^(k-1) B r.
  double output_derivative(const Eigen::VectorXd& x, double r, int order) const;

 private:
  Polynomial num_, den_;
  StateSpace ss_;
  std::vector<Eigen::RowVectorXd> CA_;  // C A^k, k = 0..kMaxDerivative
};

}  // namespace ddmr::core
