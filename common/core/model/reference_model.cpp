#include "core/model/reference_model.hpp"

#include <cmath>
#include <sstream>

#include "core/base/config_error.hpp"

namespace ddmr::core {

namespace {
// g = c p_a(D) H_m r needs y_m up to its 3rd derivative; the command's second-order
// hold differentiates g twice more.
constexpr int kMaxDerivative = 7;  // p_a has degree 3; the fourth-order command hold needs 4 more

void require_finite_list(const std::vector<double>& values, const std::string& field) {
  for (std::size_t i = 0; i < values.size(); ++i) {
    require(std::isfinite(values[i]), field + "[" + std::to_string(i) + "]", "must be a finite number",
            values[i]);
  }
}

// The polynomials of H_m, descending user order -> ascending, denominator monic.
std::pair<Polynomial, Polynomial> model_polynomials(const ReferenceModelParams& p) {
  Polynomial num, den;
  if (!p.time_constants.empty()) {
    num = Polynomial({p.gain});
    den = Polynomial({1.0});
    for (double T : p.time_constants) den = den * Polynomial({1.0, T});
  } else {
    num = Polynomial::from_descending(p.numerator);
    den = Polynomial::from_descending(p.denominator);
  }
  const double lead = den.leading();
  return {num * (1.0 / lead), den * (1.0 / lead)};
}
}  // namespace

void ReferenceModelParams::validate() const {
  const bool by_time_constants = !time_constants.empty();
  const bool by_coefficients = !numerator.empty() || !denominator.empty();
  if (by_time_constants == by_coefficients) {
    throw ConfigError("",
                      "give either time_constants (with optional gain) or numerator and denominator, not both");
  }
  if (by_time_constants) {
    require_finite_list(time_constants, "time_constants");
    for (std::size_t i = 0; i < time_constants.size(); ++i) {
      require(time_constants[i] > 0.0, "time_constants[" + std::to_string(i) + "]",
              "must be > 0 (a stable pole -1/T)", time_constants[i]);
    }
    require(time_constants.size() >= 3, "time_constants",
            "needs at least 3 time constants: deg D_m >= deg N_m + 3 keeps the precompensator proper",
            time_constants.size());
    require(std::isfinite(gain) && gain != 0.0, "gain", "must be a finite non-zero number", gain);
    return;
  }
  require(!numerator.empty(), "numerator", "is required with denominator", "nothing");
  require(!denominator.empty(), "denominator", "is required with numerator", "nothing");
  require_finite_list(numerator, "numerator");
  require_finite_list(denominator, "denominator");
  const Polynomial num = Polynomial::from_descending(numerator);
  const Polynomial den = Polynomial::from_descending(denominator);
  require(num.degree() >= 0, "numerator", "must not be identically zero", "all zeros");
  require(den.degree() >= 0, "denominator", "must not be identically zero", "all zeros");
  require(den.degree() >= num.degree() + 3, "denominator",
          "must have degree >= deg numerator + 3 (else the precompensator G is improper); numerator degree is " +
              std::to_string(num.degree()),
          den.degree());
  for (const Complex& pole : den.roots()) {
    std::ostringstream where;
    where << pole;
    require(pole.real() < 0.0, "denominator", "must be stable (every pole in Re s < 0); pole at " + where.str(),
            pole.real());
  }
}

ReferenceModel::ReferenceModel(const ReferenceModelParams& params) {
  validate_within("reference_model", [&] { params.validate(); });
  std::tie(num_, den_) = model_polynomials(params);

  // Controllable canonical form of N(s)/D(s), D monic of degree n > deg N.
  const int n = den_.degree();
  ss_.A = Eigen::MatrixXd::Zero(n, n);
  ss_.A.topRightCorner(n - 1, n - 1) = Eigen::MatrixXd::Identity(n - 1, n - 1);
  for (int j = 0; j < n; ++j) ss_.A(n - 1, j) = -den_.coefficients()[j];
  ss_.B = Eigen::VectorXd::Zero(n);
  ss_.B(n - 1) = 1.0;
  ss_.C = Eigen::RowVectorXd::Zero(n);
  for (int j = 0; j <= num_.degree(); ++j) ss_.C(j) = num_.coefficients()[j];
  ss_.D = 0.0;

  // The companion form mixes entries of 1/(T1 T2 T3) = 8e3 with 1; scaling state i by
  // w0^i (w0 the geometric mean of the pole magnitudes) makes every entry O(w0) and
  // keeps the exponential's round-off near machine precision.
  const double w0 = std::pow(std::abs(den_.coefficients()[0]), 1.0 / n);
  Eigen::VectorXd scale(n);
  for (int i = 0; i < n; ++i) scale(i) = std::pow(w0, i);
  ss_.A = scale.cwiseInverse().asDiagonal() * ss_.A * scale.asDiagonal();
  ss_.B = scale.cwiseInverse().asDiagonal() * ss_.B;
  ss_.C = ss_.C * scale.asDiagonal();

  CA_.push_back(ss_.C);
  for (int k = 1; k <= kMaxDerivative; ++k) CA_.push_back(CA_.back() * ss_.A);
}

double ReferenceModel::dc_gain() const { return num_(0.0) / den_(0.0); }

double ReferenceModel::output_derivative(const Eigen::VectorXd& x, double r, int order) const {
  if (order < 0 || order > kMaxDerivative) throw std::out_of_range("ReferenceModel::output_derivative: order");
  // y^(k) = C A^k x + sum_j C A^(k-1-j) B r^(j); r held constant leaves j = 0 only.
  double y = CA_[order].dot(x);
  if (order >= 1) y += CA_[order - 1].dot(ss_.B) * r;
  return y;
}

std::string ReferenceModel::describe() const {
  std::ostringstream s;
  s.precision(6);
  auto print = [&s](const Polynomial& p) {
    const auto& c = p.coefficients();
    for (int k = p.degree(); k >= 0; --k) {
      s << c[k];
      if (k > 0) s << " s" << (k > 1 ? "^" + std::to_string(k) : "") << " + ";
    }
  };
  s << "H_m(s) = (";
  print(num_);
  s << ") / (";
  print(den_);
  s << ")";
  return s.str();
}

}  // namespace ddmr::core
