// Tests of the polynomial / quasi-polynomial root tools. Expected
// values come from closed forms derived in the comments, from the Lambert W function
// (computed here by its own iteration), or from an independent reference table (docs/performance.md,
// "The τ sweep").
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <stdexcept>
#include <vector>

#include "core/math/quasi_polynomial.hpp"

namespace ddmr::core {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kChi1 = 1.42662;
constexpr double kChi2 = 217.2061;
constexpr double kChi3 = 676.2171;

// p_a(s, z) = (s + chi1)(s^2 + chi2 s + z chi3) = p0(s) + z p1(s).
Polynomial paper_p0() { return Polynomial({0.0, kChi1 * kChi2, kChi1 + kChi2, 1.0}); }
Polynomial paper_p1() { return Polynomial({kChi3 * kChi1, kChi3}); }

// Size of the terms of q at s, the natural scale of its rounding error:
// sum |a_i| |s|^i + |exp(-s tau)| sum |b_i| |s|^i.
double term_scale(const QuasiPolynomial& q, Complex s) {
  auto abs_sum = [&](const Polynomial& p) {
    double v = 0.0, r = 1.0;
    for (double c : p.coefficients()) {
      v += std::abs(c) * r;
      r *= std::abs(s);
    }
    return v;
  };
  return abs_sum(q.p0()) + std::exp(-s.real() * q.tau()) * abs_sum(q.p1());
}

// Every returned root must satisfy q(s) = 0 to rounding level, relative to the terms.
void expect_all_roots(const QuasiPolynomial& q, const std::vector<Complex>& roots) {
  for (const Complex& s : roots)
    EXPECT_LT(std::abs(q(s)), 1e-10 * term_scale(q, s)) << "at s = " << s;
}

// Conjugate symmetry: real coefficients, so the conjugate of every root is listed too.
void expect_conjugates_listed(const std::vector<Complex>& roots) {
  for (const Complex& s : roots) {
    const bool found = std::any_of(roots.begin(), roots.end(), [&](Complex r) {
      return std::abs(r - std::conj(s)) <= 1e-9 * std::max(1.0, std::abs(s));
    });
    EXPECT_TRUE(found) << "conjugate of " << s << " missing";
  }
}

// Principal branch W_0 of the Lambert function (w e^w = x) by Halley's iteration, started
// from the branch-point series w = -1 + p - p^2/3, p = sqrt(2 (e x + 1)), near -1/e and
// from the asymptote log x - log log x far away. For real x < -1/e the principal sqrt of
// the negative 2(e x + 1) + 0j is +j|.|, which selects W_0 (0 < Im W_0 < pi).
Complex lambert_w0(double x) {
  const Complex cx(x, 0.0);
  Complex w;
  if (std::abs(x) < 3.0) {
    const Complex p = std::sqrt(2.0 * (std::exp(1.0) * cx + 1.0));
    w = -1.0 + p - p * p / 3.0;
  } else {
    w = std::log(cx) - std::log(std::log(cx));
  }
  for (int i = 0; i < 100; ++i) {
    const Complex e = std::exp(w);
    const Complex f = w * e - cx;
    w -= f / (e * (w + 1.0) - (w + 2.0) * f / (2.0 * w + 2.0));
  }
  return w;
}

// Branch k of the Lambert function for large |x|, by Halley's iteration from the
// asymptote L1 - log L1, L1 = log x + 2 pi j k. Branches are told apart only by that start;
// callers verify w e^w = x and distinctness.
Complex lambert_w(double x, int k) {
  const Complex l1 = std::log(Complex(x, 0.0)) + Complex(0.0, 2.0 * kPi * k);
  Complex w = l1 - std::log(l1);
  for (int i = 0; i < 100; ++i) {
    const Complex e = std::exp(w);
    const Complex f = w * e - x;
    w -= f / (e * (w + 1.0) - (w + 2.0) * f / (2.0 * w + 2.0));
  }
  return w;
}

// ---------------------------------------------------------------- Polynomial

TEST(Polynomial, TrimsTrailingZerosAndReportsDegree) {
  const Polynomial p({1.0, 2.0, 0.0, 0.0});
  EXPECT_EQ(p.degree(), 1);
  EXPECT_EQ(p.coefficients(), (std::vector<double>{1.0, 2.0}));
  EXPECT_DOUBLE_EQ(p.leading(), 2.0);
  EXPECT_EQ(Polynomial({0.0, 0.0}).degree(), -1);
  EXPECT_EQ(Polynomial().degree(), -1);
  EXPECT_EQ(Polynomial({5.0}).degree(), 0);
}

TEST(Polynomial, FromDescendingReverses) {
  // s^2 + 2 s + 3 written highest power first.
  const Polynomial p = Polynomial::from_descending({1.0, 2.0, 3.0});
  EXPECT_EQ(p.coefficients(), (std::vector<double>{3.0, 2.0, 1.0}));
  EXPECT_EQ(Polynomial::from_descending({0.0, 0.0, 4.0}).degree(), 0);  // leading zeros
}

TEST(Polynomial, EvaluatesAtRealAndComplexPoints) {
  const Polynomial p({1.0, 2.0, 3.0});  // 1 + 2 s + 3 s^2
  EXPECT_DOUBLE_EQ(p(2.0), 17.0);       // 1 + 4 + 12
  EXPECT_DOUBLE_EQ(p(-1.0), 2.0);       // 1 - 2 + 3
  const Complex v = p(Complex(0.0, 1.0));  // 1 + 2j - 3
  EXPECT_DOUBLE_EQ(v.real(), -2.0);
  EXPECT_DOUBLE_EQ(v.imag(), 2.0);
  const Complex w = p(Complex(1.0, 1.0));  // 1 + 2 + 2j + 3 (2j) = 3 + 8j
  EXPECT_DOUBLE_EQ(w.real(), 3.0);
  EXPECT_DOUBLE_EQ(w.imag(), 8.0);
  EXPECT_DOUBLE_EQ(Polynomial()(3.0), 0.0);
}

TEST(Polynomial, Derivative) {
  EXPECT_EQ(Polynomial({1.0, 2.0, 3.0, 4.0}).derivative().coefficients(),
            (std::vector<double>{2.0, 6.0, 12.0}));
  EXPECT_EQ(Polynomial({7.0}).derivative().degree(), -1);
  EXPECT_EQ(Polynomial().derivative().degree(), -1);
}

TEST(Polynomial, Arithmetic) {
  const Polynomial a({1.0, 1.0});   // s + 1
  const Polynomial b({-1.0, 1.0});  // s - 1
  EXPECT_EQ((a * b).coefficients(), (std::vector<double>{-1.0, 0.0, 1.0}));  // s^2 - 1
  EXPECT_EQ((a + b).coefficients(), (std::vector<double>{0.0, 2.0}));         // 2 s
  EXPECT_EQ((a * 3.0).coefficients(), (std::vector<double>{3.0, 3.0}));
  // Cancellation of the top power must lower the degree: (s^2 + s) + (-s^2) = s.
  const Polynomial c = Polynomial({0.0, 1.0, 1.0}) + Polynomial({0.0, 0.0, -1.0});
  EXPECT_EQ(c.degree(), 1);
  EXPECT_EQ((a * 0.0).degree(), -1);
  EXPECT_EQ((a * Polynomial()).degree(), -1);
  EXPECT_EQ((a + Polynomial()).coefficients(), a.coefficients());
}

TEST(Polynomial, RejectsNonFiniteCoefficients) {
  EXPECT_THROW(Polynomial({1.0, std::nan("")}), std::invalid_argument);
  EXPECT_THROW(Polynomial({std::numeric_limits<double>::infinity()}), std::invalid_argument);
}

std::vector<Complex> sorted(std::vector<Complex> r) {
  std::sort(r.begin(), r.end(), [](Complex a, Complex b) {
    return a.real() != b.real() ? a.real() < b.real() : a.imag() < b.imag();
  });
  return r;
}

TEST(Polynomial, RootsOfKnownCubic) {
  // (s + 1)(s + 2)(s + 3) = s^3 + 6 s^2 + 11 s + 6.
  const auto r = sorted(Polynomial::from_descending({1.0, 6.0, 11.0, 6.0}).roots());
  ASSERT_EQ(r.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(r[i].real(), -3.0 + i, 1e-12);
    EXPECT_NEAR(r[i].imag(), 0.0, 1e-12);
  }
}

TEST(Polynomial, ComplexAndZeroRoots) {
  // s^2 + 2 s + 5 = (s + 1)^2 + 4: roots -1 +- 2j.
  const auto r = sorted(Polynomial({5.0, 2.0, 1.0}).roots());
  ASSERT_EQ(r.size(), 2u);
  EXPECT_NEAR(r[0].real(), -1.0, 1e-12);
  EXPECT_NEAR(r[0].imag(), -2.0, 1e-12);
  EXPECT_NEAR(r[1].imag(), 2.0, 1e-12);
  // s^2 (s - 2): zero roots exactly at zero, and 2.
  const auto z = sorted(Polynomial({0.0, 0.0, -2.0, 1.0}).roots());
  ASSERT_EQ(z.size(), 3u);
  EXPECT_EQ(z[0], Complex(0.0, 0.0));
  EXPECT_EQ(z[1], Complex(0.0, 0.0));
  EXPECT_NEAR(z[2].real(), 2.0, 1e-14);
  // Linear and constant cases.
  const auto l = Polynomial({3.0, 2.0}).roots();
  ASSERT_EQ(l.size(), 1u);
  EXPECT_DOUBLE_EQ(l[0].real(), -1.5);
  EXPECT_TRUE(Polynomial({4.0}).roots().empty());
  EXPECT_TRUE(Polynomial().roots().empty());
}

// ---------------------------------------------------------------- QuasiPolynomial

TEST(QuasiPolynomial, RejectsNonRetardedOrBadDelay) {
  const Polynomial s1({1.0, 1.0}), s2({1.0, 0.0, 1.0});
  EXPECT_THROW(QuasiPolynomial(s1, s1, 0.1), std::invalid_argument);  // deg p0 = deg p1
  EXPECT_THROW(QuasiPolynomial(s1, s2, 0.1), std::invalid_argument);  // deg p0 < deg p1
  EXPECT_THROW(QuasiPolynomial(Polynomial(), Polynomial(), 0.1), std::invalid_argument);
  EXPECT_THROW(QuasiPolynomial(s2, s1, -0.1), std::invalid_argument);
  EXPECT_THROW(QuasiPolynomial(s2, s1, std::nan("")), std::invalid_argument);
  EXPECT_NO_THROW(QuasiPolynomial(s1, Polynomial(), 0.0));  // p1 may be zero
}

TEST(QuasiPolynomial, EvaluatesValueAndDerivative) {
  // q(s) = s + 2 + 3 e^{-0.5 s}, q'(s) = 1 - 1.5 e^{-0.5 s}.
  const QuasiPolynomial q(Polynomial({2.0, 1.0}), Polynomial({3.0}), 0.5);
  const Complex s(0.3, 0.7);
  const Complex e = std::exp(-0.5 * s);
  EXPECT_NEAR(std::abs(q(s) - (s + 2.0 + 3.0 * e)), 0.0, 1e-14);
  EXPECT_NEAR(std::abs(q.derivative(s) - (1.0 - 1.5 * e)), 0.0, 1e-14);
}

TEST(QuasiPolynomial, ZeroDelayGivesRootsOfTheSum) {
  // p0 + p1 = s^3 + 6 s^2 + 11 s + 6 = (s + 1)(s + 2)(s + 3).
  const Polynomial p0({1.0, 3.0, 2.0, 1.0}), p1({5.0, 8.0, 4.0});
  const QuasiPolynomial q(p0, p1, 0.0);
  const auto all = q.roots_right_of(-10.0);
  ASSERT_EQ(all.size(), 3u);
  for (int i = 0; i < 3; ++i) {  // sorted by decreasing real part
    EXPECT_NEAR(all[i].real(), -1.0 - i, 1e-10);
    EXPECT_EQ(all[i].imag(), 0.0);
  }
  EXPECT_EQ(q.roots_right_of(-2.5).size(), 2u);
  EXPECT_EQ(q.roots_right_of(-2.0).size(), 2u);  // a root on Re s = sigma is included
  EXPECT_EQ(q.count_right_of(-10.0), 3);
  EXPECT_EQ(q.count_right_of(-2.0), 1);  // ... but is not strictly right of it
  EXPECT_EQ(q.count_right_of(0.0), 0);
  EXPECT_TRUE(q.roots_right_of(-0.5).empty());
  EXPECT_NEAR(q.rightmost_root().real(), -1.0, 1e-10);
}

TEST(QuasiPolynomial, ZeroDelayComplexRootsMatchCompanionRoots) {
  // p0 + p1 = (s^2 + 2 s + 5)(s + 3)(s + 4): roots -1 +- 2j, -3, -4.
  const Polynomial sum =
      Polynomial({5.0, 2.0, 1.0}) * Polynomial({3.0, 1.0}) * Polynomial({4.0, 1.0});
  const Polynomial p1({-3.0, 2.0, 7.0});
  const Polynomial p0 = sum + p1 * -1.0;
  const QuasiPolynomial q(p0, p1, 0.0);
  const auto r = q.roots_right_of(-5.0);
  const auto expected = sum.roots();
  ASSERT_EQ(r.size(), expected.size());
  for (const Complex& e : expected) {
    const bool found = std::any_of(r.begin(), r.end(),
                                   [&](Complex x) { return std::abs(x - e) < 1e-9; });
    EXPECT_TRUE(found) << "missing root " << e;
  }
  // Tie on the real part: the conjugate with Im >= 0 comes first.
  EXPECT_NEAR(r[0].real(), -1.0, 1e-10);
  EXPECT_NEAR(r[0].imag(), 2.0, 1e-10);
  EXPECT_NEAR(r[1].imag(), -2.0, 1e-10);
  const Complex top = q.rightmost_root();
  EXPECT_NEAR(top.imag(), 2.0, 1e-10);
}

TEST(QuasiPolynomial, ZeroDelayRootsOfVeryDifferentSizes) {
  // Roots 0.002, -0.01 +- 0.03j, -1, -300: a uniform seed grid over |s| <= ~300 alone
  // would not resolve the cluster near the origin.
  const Polynomial sum = Polynomial({-0.002, 1.0}) * Polynomial({0.001, 0.02, 1.0}) *
                         Polynomial({1.0, 1.0}) * Polynomial({300.0, 1.0});
  const Polynomial p1({0.5, -0.25, 0.125});
  const QuasiPolynomial q(sum + p1 * -1.0, p1, 0.0);
  const auto r = q.roots_right_of(-400.0);
  ASSERT_EQ(r.size(), 5u);
  const Complex expected[] = {{0.002, 0.0}, {-0.01, 0.03}, {-0.01, -0.03}, {-1.0, 0.0},
                              {-300.0, 0.0}};
  for (int i = 0; i < 5; ++i) {
    EXPECT_NEAR(r[i].real(), expected[i].real(), 1e-9 * std::max(1.0, std::abs(expected[i])));
    EXPECT_NEAR(r[i].imag(), expected[i].imag(), 1e-9 * std::max(1.0, std::abs(expected[i])));
  }
  EXPECT_EQ(q.count_right_of(0.0), 1);
}

TEST(QuasiPolynomial, MultipleRootsAreCountedWithMultiplicity) {
  // (s + 1)^2 (s + 3), no delay term: the double root limits Newton to ~sqrt(eps).
  const Polynomial p0 = Polynomial({1.0, 1.0}) * Polynomial({1.0, 1.0}) * Polynomial({3.0, 1.0});
  const QuasiPolynomial q(p0, Polynomial(), 0.7);
  EXPECT_EQ(q.count_right_of(-4.0), 3);
  EXPECT_EQ(q.count_right_of(-2.0), 2);
  const auto r = q.roots_right_of(-4.0);
  ASSERT_EQ(r.size(), 2u);  // each root once
  EXPECT_NEAR(r[0].real(), -1.0, 1e-6);
  EXPECT_NEAR(r[1].real(), -3.0, 1e-10);
}

TEST(QuasiPolynomial, ConstantHasNoRoots) {
  const QuasiPolynomial q(Polynomial({2.0}), Polynomial(), 1.0);
  EXPECT_EQ(q.count_right_of(-100.0), 0);
  EXPECT_TRUE(q.roots_right_of(-100.0).empty());
  EXPECT_THROW(q.rightmost_root(), std::runtime_error);
}

// First-order delay system q(s) = s + a + b e^{-s tau}. Substituting s = -a + w / tau
// gives w e^w = -b tau e^{a tau}, so the roots are s_k = -a + W_k(-b tau e^{a tau}) / tau,
// and for real a, b the rightmost one comes from the principal branch W_0 (Shinozaki and
// Mori, Automatica 42 (2006)).
TEST(QuasiPolynomial, FirstOrderRightmostRootMatchesLambertW) {
  struct Case {
    double a, b, tau;
  };
  for (const Case c : {Case{1.0, 2.0, 1.0}, Case{1.0, 2.0, 5.0}, Case{0.5, 0.2, 2.0},
                       Case{1.0, 0.1, 1.0}, Case{-0.2, 1.0, 0.3}}) {
    const double x = -c.b * c.tau * std::exp(c.a * c.tau);
    const Complex w = lambert_w0(x);
    ASSERT_LT(std::abs(w * std::exp(w) - x), 1e-12 * std::abs(x));  // W itself is right
    ASSERT_GE(w.imag(), 0.0);
    ASSERT_LT(w.imag(), kPi);  // principal branch
    const Complex expected = -c.a + w / c.tau;
    const QuasiPolynomial q(Polynomial({c.a, 1.0}), Polynomial({c.b}), c.tau);
    const Complex got = q.rightmost_root();
    EXPECT_NEAR(got.real(), expected.real(), 1e-10) << "a=" << c.a << " b=" << c.b
                                                    << " tau=" << c.tau;
    EXPECT_NEAR(got.imag(), expected.imag(), 1e-10) << "a=" << c.a << " b=" << c.b
                                                    << " tau=" << c.tau;
  }
}

// For s + a + b e^{-s tau} with b > |a| roots cross the imaginary axis at w = sqrt(b^2-a^2)
// (|jw + a| = b) at the delays tau_k = (acos(-a/b) + 2 pi k) / w, k = 0, 1, ... The
// crossing direction has the sign of d/dw (|p0(jw)|^2 - |p1(jw)|^2) = 2 w > 0 (Cooke and
// van den Driessche), so each crossing adds one conjugate pair in Re s > 0, and none leaves.
TEST(QuasiPolynomial, FirstOrderUnstableCountFollowsCrossings) {
  const double a = 1.0, b = 2.0;
  const double w = std::sqrt(b * b - a * a);
  auto crossings_before = [&](double tau) {
    int n = 0;
    for (int k = 0; k < 100; ++k)
      if ((std::acos(-a / b) + 2.0 * kPi * k) / w < tau) ++n;
    return n;
  };
  for (double tau : {0.5, 1.0, 2.0, 5.0, 9.0}) {
    const QuasiPolynomial q(Polynomial({a, 1.0}), Polynomial({b}), tau);
    const int expected = 2 * crossings_before(tau);
    EXPECT_EQ(q.count_right_of(0.0), expected) << "tau=" << tau;
    const auto roots = q.roots_right_of(0.0);
    EXPECT_EQ(static_cast<int>(roots.size()), expected) << "tau=" << tau;
    expect_all_roots(q, roots);
    expect_conjugates_listed(roots);
  }
}

TEST(QuasiPolynomial, FirstOrderChainsMatchAllLambertBranches) {
  // s + a + b e^{-s tau} has the roots s_k = -a + W_k(x) / tau, x = -b tau e^{a tau}, one
  // per branch k. Every branch root with Re s >= sigma must be returned, and nothing else.
  // Long delays put hundreds of roots in a thin chain along the line Re s = sigma.
  struct Case {
    double b, tau, sigma;
  };
  const double a = 1.0;
  for (const Case c : {Case{2.0, 5.0, -0.5}, Case{2.0, 9.0, -0.3}, Case{5.0, 5.0, -0.5},
                       Case{2.0, 9.0, -0.5}}) {
    const double x = -c.b * c.tau * std::exp(a * c.tau);
    std::vector<Complex> expected;
    for (int k = -400; k <= 400; ++k) {  // |Im s_k| ~ 2 pi |k| / tau: well past every root kept
      const Complex w = lambert_w(x, k);
      ASSERT_LT(std::abs(w * std::exp(w) - x), 1e-12 * std::abs(x)) << "k=" << k;
      const Complex s = -a + w / c.tau;
      if (s.real() < c.sigma) continue;
      for (const Complex& e : expected) ASSERT_GT(std::abs(e - s), 1e-6) << "branch repeated";
      expected.push_back(s);
    }
    ASSERT_GT(expected.size(), 20u);
    const QuasiPolynomial q(Polynomial({a, 1.0}), Polynomial({c.b}), c.tau);
    const auto got = q.roots_right_of(c.sigma);
    EXPECT_EQ(got.size(), expected.size()) << "b=" << c.b << " tau=" << c.tau;
    for (const Complex& e : expected) {
      const bool found = std::any_of(got.begin(), got.end(),
                                     [&](Complex r) { return std::abs(r - e) < 1e-9; });
      EXPECT_TRUE(found) << "missing root " << e << " for b=" << c.b << " tau=" << c.tau;
    }
    EXPECT_EQ(static_cast<int>(got.size()), q.count_right_of(c.sigma));
    expect_conjugates_listed(got);
    for (std::size_t i = 1; i < got.size(); ++i) EXPECT_GE(got[i - 1].real(), got[i].real());
  }
}

// ---------------------------------------------------------------- paper quasi-polynomial

// Reference table of an independent simulation (docs/performance.md, "The τ sweep"):
// rightmost root of (s + chi1)(s^2 + chi2 s + chi3 e^{-s tau}); each tolerance is half
// a unit in the last printed digit (0.000 at tau = 0.5 is stated to ~1e-4).
TEST(PaperQuasiPolynomial, RightmostRootMatchesReferenceTable) {
  struct Row {
    double tau, alpha, tol;
  };
  const Row table[] = {{0.30, -1.166, 5e-4},  {0.40, -0.387, 5e-4}, {0.45, -0.1630, 5e-5},
                       {0.50, 0.000, 1e-4},   {0.55, 0.1215, 5e-5}, {0.60, 0.214, 5e-4},
                       {0.70, 0.3397, 5e-5},  {0.80, 0.417, 5e-4}};
  for (const Row& row : table) {
    const QuasiPolynomial q(paper_p0(), paper_p1(), row.tau);
    const Complex s = q.rightmost_root();
    EXPECT_NEAR(s.real(), row.alpha, row.tol) << "tau=" << row.tau;
    EXPECT_GT(s.imag(), 0.0) << "tau=" << row.tau;  // an oscillatory pair, Im >= 0 listed
    EXPECT_LT(std::abs(q(s)), 1e-10 * term_scale(q, s));
  }
}

TEST(PaperQuasiPolynomial, SmallDelaysLeaveMinusChi1Rightmost) {
  // -chi1 is a root for every tau (both p0 and p1 contain s + chi1); for tau <= 0.25 the
  // delayed factor's roots stay left of it.
  for (double tau : {0.0, 0.05, 0.1, 0.2, 0.25}) {
    const QuasiPolynomial q(paper_p0(), paper_p1(), tau);
    const Complex s = q.rightmost_root();
    EXPECT_NEAR(s.real(), -kChi1, 1e-9) << "tau=" << tau;
    EXPECT_EQ(s.imag(), 0.0) << "tau=" << tau;
  }
}

TEST(PaperQuasiPolynomial, AllReturnedRootsAreRootsAndCountsMatch) {
  for (double tau : {0.0, 0.3, 0.45, 0.5, 0.55, 0.8, 1.5}) {
    const QuasiPolynomial q(paper_p0(), paper_p1(), tau);
    const auto roots = q.roots_right_of(-3.0);
    ASSERT_FALSE(roots.empty());
    expect_all_roots(q, roots);
    expect_conjugates_listed(roots);
    for (const Complex& s : roots) EXPECT_GE(s.real(), -3.0);
    EXPECT_EQ(static_cast<int>(roots.size()), q.count_right_of(-3.0)) << "tau=" << tau;
  }
  EXPECT_EQ(QuasiPolynomial(paper_p0(), paper_p1(), 0.45).count_right_of(0.0), 0);
  EXPECT_EQ(QuasiPolynomial(paper_p0(), paper_p1(), 0.55).count_right_of(0.0), 2);
}

TEST(PaperQuasiPolynomial, SweepCrossesAtTheDelayMargin) {
  // Sweep as the design tools do: the rightmost real part must change sign exactly once,
  // between the grid points around the margin 0.49999999 s.
  double previous = -std::numeric_limits<double>::infinity();
  int sign_changes = 0;
  for (int i = 0; i <= 100; ++i) {
    const double tau = 0.01 * i;
    const double alpha = QuasiPolynomial(paper_p0(), paper_p1(), tau).rightmost_root().real();
    if (i > 0 && (previous < 0.0) != (alpha < 0.0)) {
      ++sign_changes;
      EXPECT_NEAR(tau, 0.50, 1e-12);  // alpha(0.49) < 0 <= alpha(0.50) = +2.6e-8
    }
    previous = alpha;
  }
  EXPECT_EQ(sign_changes, 1);
}

// ---------------------------------------------------------------- delay margin

// s^2 + chi2 s + chi3 e^{-s tau}: |p0(jw)|^2 = w^4 + chi2^2 w^2 = chi3^2 = |p1|^2, so
// u = w^2 solves u^2 + chi2^2 u - chi3^2 = 0; the positive root, rationalised to avoid
// cancellation, is u = 2 chi3^2 / (chi2^2 + sqrt(chi2^4 + 4 chi3^2)). At the crossing
// e^{-jw tau} = -p0/p1 = (w^2 - j chi2 w)/chi3, whose argument is -atan2(chi2, w), so
// w tau = atan2(chi2, w) (in (0, pi), already the smallest positive delay).
TEST(DelayMargin, PaperSecondOrderFactorClosedForm) {
  const double u = 2.0 * kChi3 * kChi3 /
                   (kChi2 * kChi2 + std::sqrt(std::pow(kChi2, 4) + 4.0 * kChi3 * kChi3));
  const double w = std::sqrt(u);
  const double tau = std::atan2(kChi2, w) / w;
  const DelayMargin m = delay_margin(Polynomial({0.0, kChi2, 1.0}), Polynomial({kChi3}));
  EXPECT_NEAR(m.tau, tau, 1e-9);
  EXPECT_NEAR(m.frequency, w, 1e-9);
  EXPECT_NEAR(m.tau, 0.5, 1e-6);
  EXPECT_NEAR(m.frequency, 3.113, 5e-4);

  // The closed-form tau_max, a separate derivation, gives the same delay.
  const double tc = -1.0 / kChi2 + kChi2 / (2.0 * kChi3) +
                    0.5 * std::sqrt(4.0 / (kChi2 * kChi2) + kChi2 * kChi2 / (kChi3 * kChi3));
  const double a = std::sqrt(kChi3 / (1.0 + tc * kChi2));
  EXPECT_NEAR(m.tau, 2.0 * std::atan(tc * a) / a, 1e-9);

  // The full p_a only adds the common factor s + chi1, which changes no crossing.
  const DelayMargin full = delay_margin(paper_p0(), paper_p1());
  EXPECT_NEAR(full.tau, tau, 1e-9);
  EXPECT_NEAR(full.frequency, w, 1e-9);

  // At the margin the rightmost root sits on the imaginary axis at j w.
  const Complex s = QuasiPolynomial(paper_p0(), paper_p1(), m.tau).rightmost_root();
  EXPECT_NEAR(s.real(), 0.0, 1e-9);
  EXPECT_NEAR(s.imag(), w, 1e-9);
}

// s + a + b e^{-s tau}, b > |a|: |jw + a| = b gives w = sqrt(b^2 - a^2); e^{-jw tau} =
// -(a + jw)/b = e^{-j(pi - atan(w/a))} for a > 0, so w tau = pi - atan(w/a) = acos(-a/b)
// (cos(pi - t) = -cos t = -a/b). The same acos form holds for a <= 0.
TEST(DelayMargin, FirstOrderClosedForm) {
  struct Case {
    double a, b;
  };
  for (const Case c : {Case{1.0, 2.0}, Case{0.3, 1.7}, Case{2.0, 2.5}, Case{-0.5, 1.0}}) {
    const double w = std::sqrt(c.b * c.b - c.a * c.a);
    const double tau = std::acos(-c.a / c.b) / w;
    const DelayMargin m = delay_margin(Polynomial({c.a, 1.0}), Polynomial({c.b}));
    EXPECT_NEAR(m.tau, tau, 1e-12 * std::max(1.0, tau)) << "a=" << c.a << " b=" << c.b;
    EXPECT_NEAR(m.frequency, w, 1e-12) << "a=" << c.a << " b=" << c.b;
    // Cross-check with the root finder: just past the margin a pair is in Re s > 0.
    EXPECT_EQ(QuasiPolynomial(Polynomial({c.a, 1.0}), Polynomial({c.b}), 0.999 * tau)
                  .count_right_of(0.0),
              0);
    EXPECT_EQ(QuasiPolynomial(Polynomial({c.a, 1.0}), Polynomial({c.b}), 1.001 * tau)
                  .count_right_of(0.0),
              2);
  }
  EXPECT_NEAR(delay_margin(Polynomial({1.0, 1.0}), Polynomial({2.0})).tau,
              2.0 * kPi / (3.0 * std::sqrt(3.0)), 1e-14);  // acos(-1/2) = 2 pi / 3
}

TEST(DelayMargin, InfiniteWhenNoCrossing) {
  // b < a: |jw + a| > b for every w, stable for every delay.
  const DelayMargin m = delay_margin(Polynomial({2.0, 1.0}), Polynomial({1.0}));
  EXPECT_TRUE(std::isinf(m.tau));
  EXPECT_EQ(m.frequency, 0.0);
  // p1 = 0: no delay term at all.
  const DelayMargin z = delay_margin(Polynomial({2.0, 3.0, 1.0}), Polynomial());
  EXPECT_TRUE(std::isinf(z.tau));
  EXPECT_EQ(z.frequency, 0.0);
  // |p0(0)| = |p1(0)| with p0(0) = p1(0) (w = 0 root of the crossing equation, no crossing):
  // p0 = s + 1, p1 = 1: |jw + 1|^2 - 1 = w^2 vanishes only at w = 0.
  const DelayMargin w0 = delay_margin(Polynomial({1.0, 1.0}), Polynomial({1.0}));
  EXPECT_TRUE(std::isinf(w0.tau));
}

TEST(DelayMargin, RejectsNonHurwitzOrNonRetarded) {
  // s^2 - s + 1: roots 0.5 +- j 0.866.
  EXPECT_THROW(delay_margin(Polynomial({0.0, -1.0, 1.0}), Polynomial({1.0})),
               std::invalid_argument);
  // s^2 + 1: roots on the imaginary axis are not Hurwitz either.
  EXPECT_THROW(delay_margin(Polynomial({0.0, 0.0, 1.0}), Polynomial({1.0})),
               std::invalid_argument);
  // s + 1 - 1 = s: root at zero.
  EXPECT_THROW(delay_margin(Polynomial({1.0, 1.0}), Polynomial({-1.0})), std::invalid_argument);
  // Neutral, not retarded.
  EXPECT_THROW(delay_margin(Polynomial({1.0, 1.0}), Polynomial({0.5, 0.5})),
               std::invalid_argument);
}

// The sweep's second mode: one root per conjugate pair, by decreasing real part.
TEST(QuasiPolynomial, rightmost_modes_of_a_polynomial_list_each_conjugate_pair_once) {
  // (s + 0.5)(s + 2)(s^2 + 2 s + 5): modes -0.5, -1 + 2j, -2.
  const Polynomial p = Polynomial({0.5, 1.0}) * Polynomial({2.0, 1.0}) * Polynomial({5.0, 2.0, 1.0});
  const auto modes = QuasiPolynomial(p, Polynomial(), 0.0).rightmost_modes(3);
  ASSERT_EQ(modes.size(), 3u);
  EXPECT_NEAR(modes[0].real(), -0.5, 1e-12);
  EXPECT_EQ(modes[0].imag(), 0.0);
  EXPECT_NEAR(modes[1].real(), -1.0, 1e-12);
  EXPECT_NEAR(modes[1].imag(), 2.0, 1e-12);
  EXPECT_NEAR(modes[2].real(), -2.0, 1e-12);
  EXPECT_EQ(QuasiPolynomial(p, Polynomial(), 0.0).rightmost_modes(10).size(), 3u);  // no more than there are
}

TEST(QuasiPolynomial, rightmost_modes_with_a_delay_start_at_the_rightmost_root) {
  // (s + chi1)(s^2 + chi2 s + chi3 e^{-s tau}), the paper's design at tau = 0.3 s: the
  // quadratic's complex pair first, then the real root -chi1.
  const double chi1 = 1.42662, chi2 = 217.2061, chi3 = 676.2171;
  const Polynomial factor({chi1, 1.0});
  const QuasiPolynomial q(factor * Polynomial({0.0, chi2, 1.0}), factor * chi3, 0.3);
  const auto modes = q.rightmost_modes(2);
  ASSERT_EQ(modes.size(), 2u);
  EXPECT_LT(std::abs(modes[0] - q.rightmost_root()), 1e-9);
  EXPECT_GT(modes[0].imag(), 0.0);
  EXPECT_NEAR(modes[1].real(), -chi1, 1e-9);
  EXPECT_EQ(modes[1].imag(), 0.0);
}

}  // namespace
}  // namespace ddmr::core
