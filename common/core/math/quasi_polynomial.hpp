#pragma once
// Retarded quasi-polynomials q(s) = p0(s) + exp(-s tau) p1(s), deg p0 > deg p1:
// the characteristic functions of delayed feedback loops (docs/theory.md §7).
// Roots are found by our own method: a bounded search region, Newton from a seed
// grid, and an argument-principle count that proves no root was missed.
#include <complex>
#include <vector>

namespace ddmr::core {

using Complex = std::complex<double>;

// Real polynomial with coefficients in ascending powers: c[0] + c[1] s + ...
class Polynomial {
 public:
  Polynomial() = default;
  explicit Polynomial(std::vector<double> ascending);  // trailing zeros are trimmed

  static Polynomial from_descending(const std::vector<double>& descending);

  int degree() const;  // -1 for the zero polynomial
  const std::vector<double>& coefficients() const { return c_; }  // ascending
  double leading() const;

  double operator()(double s) const;
  Complex operator()(Complex s) const;
  Polynomial derivative() const;

  Polynomial operator+(const Polynomial& o) const;
  Polynomial operator*(const Polynomial& o) const;
  Polynomial operator*(double k) const;

  // All complex roots (companion-matrix eigenvalues); empty for degree <= 0.
  std::vector<Complex> roots() const;

 private:
  std::vector<double> c_;
};

class QuasiPolynomial {
 public:
  // Throws std::invalid_argument unless deg p0 > deg p1 >= -1 (retarded type) and tau >= 0.
  QuasiPolynomial(Polynomial p0, Polynomial p1, double tau);

  Complex operator()(Complex s) const;
  Complex derivative(Complex s) const;

  const Polynomial& p0() const { return p0_; }
  const Polynomial& p1() const { return p1_; }
  double tau() const { return tau_; }

  // Every root with real part >= sigma, each once (conjugates both listed), sorted by
  // decreasing real part. The count is checked against the argument principle; a
  // mismatch throws std::runtime_error (never a silently incomplete answer).
  std::vector<Complex> roots_right_of(double sigma) const;

  // Number of roots (with multiplicity) in Re s > sigma, by the argument principle.
  int count_right_of(double sigma) const;

  // The root with the largest real part (ties: the one with Im >= 0). Searches right
  // of a bound that is lowered until at least one root is found.
  Complex rightmost_root() const;

  // The `count` rightmost modes: the roots by decreasing real part, one per conjugate
  // pair (the one with Im >= 0), the first being rightmost_root(). Throws as it does.
  std::vector<Complex> rightmost_modes(std::size_t count) const;

 private:
  Polynomial p0_, p1_;
  double tau_;
};

// Delay-independent analysis of p0(s) + z p1(s), z = exp(-s tau).
struct DelayMargin {
  double tau;        // [s] smallest delay at which a root reaches the imaginary axis
                     // (+infinity if none ever does)
  double frequency;  // [rad/s] crossing frequency at that delay (0 if infinite margin)
};

// Exact delay margin of p0 + z p1 from the crossings |p0(jw)| = |p1(jw)|. Requires
// p0 + p1 (tau = 0) to be Hurwitz; throws std::invalid_argument otherwise.
DelayMargin delay_margin(const Polynomial& p0, const Polynomial& p1);

}  // namespace ddmr::core
