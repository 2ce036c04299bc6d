#include "core/math/quasi_polynomial.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

// GCC 12 reports a false -Wmaybe-uninitialized inside Eigen 3.4's triangular
// matrix-vector product (used by the Hessenberg reduction); it is not our code.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <Eigen/Eigenvalues>
#pragma GCC diagnostic pop

namespace ddmr::core {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kEps = std::numeric_limits<double>::epsilon();

// Tolerances of the root search, relative to max(1, |s|).
constexpr double kSameRoot = 1e-6;     // Newton results closer than this are one root
constexpr double kLineClear = 1e-9;    // a root this close to the contour line is "on" it
constexpr double kHitResidual = 1e-13; // |q| / scale below this on the contour: a root is there
constexpr double kRootResidual = 1e-8; // |q| / scale a converged Newton point must reach

constexpr double kClusterTol = 1e-4;  // Newton results this close may be one multiple root

constexpr int kBaseGrid = 16;       // seed columns (and at least as many rows) of the first grid
constexpr int kRefinements = 3;     // grid doublings before giving up
constexpr double kMaxSeeds = 4e5;   // beyond this the search is not attempted

double rel(Complex s) { return std::max(1.0, std::abs(s)); }

// sum |c_i| r^i: bounds |p(s)| on |s| = r, and the size of its rounding errors.
double abs_eval(const std::vector<double>& c, double r) {
  double v = 0.0;
  for (auto it = c.rbegin(); it != c.rend(); ++it) v = v * r + std::abs(*it);
  return v;
}

// sum i (i-1) ... (i-k+1) |c_i| r^(i-k): bounds |p^(k)(s)| on |s| <= r.
double abs_derivative(const std::vector<double>& c, double r, int k) {
  double v = 0.0;
  for (std::size_t i = c.size(); i-- > static_cast<std::size_t>(k);) {
    double f = 1.0;
    for (int j = 0; j < k; ++j) f *= static_cast<double>(i - j);
    v = v * r + f * std::abs(c[i]);
  }
  return v;
}

// Horner for p(s), p'(s) and p''(s) / 2 together.
void horner3(const std::vector<double>& c, Complex s, Complex& p, Complex& dp, Complex& half_ddp) {
  p = dp = half_ddp = 0.0;
  for (auto it = c.rbegin(); it != c.rend(); ++it) {
    half_ddp = half_ddp * s + dp;
    dp = dp * s + p;
    p = p * s + *it;
  }
}

// q, q', q'' and a rounding scale at one point.
struct Sample {
  Complex q;
  Complex dq;
  Complex ddq;
  double scale;
};

class Evaluator {
 public:
  explicit Evaluator(const QuasiPolynomial& f)
      : a_(f.p0().coefficients()), b_(f.p1().coefficients()), tau_(f.tau()) {}

  // The exponential is skipped when p1 = 0, so a far-left point cannot give inf * 0.
  Sample at(Complex s) const {
    Complex p0, dp0, hp0;
    horner3(a_, s, p0, dp0, hp0);
    const double r = std::abs(s);
    Sample out{p0, dp0, 2.0 * hp0, abs_eval(a_, r)};
    if (!b_.empty()) {
      Complex p1, dp1, hp1;
      horner3(b_, s, p1, dp1, hp1);
      const Complex z = tau_ == 0.0 ? Complex(1.0) : std::exp(-s * tau_);
      // (z p1)' = z (p1' - tau p1) and (z p1)'' = z (p1'' - 2 tau p1' + tau^2 p1).
      out.q += z * p1;
      out.dq += z * (dp1 - tau_ * p1);
      out.ddq += z * (2.0 * hp1 - 2.0 * tau_ * dp1 + tau_ * tau_ * p1);
      out.scale += std::abs(z) * abs_eval(b_, r);
    }
    return out;
  }

  // Bound on the third derivative of q over the disk |s - c| <= h: there |s| <= |c| + h,
  // |exp(-s tau)| <= exp(-(Re c - h) tau), and the third derivative of z p1 is
  // z (p1[3] - 3 tau p1[2] + 3 tau^2 p1[1] - tau^3 p1), p1[k] the k-th derivative.
  double third_derivative_bound(Complex c, double h) const {
    const double r = std::abs(c) + h;
    double m = abs_derivative(a_, r, 3);
    if (!b_.empty()) {
      const double t = tau_;
      const double e = std::exp(-(c.real() - h) * t);
      m += e * (abs_derivative(b_, r, 3) + 3.0 * t * abs_derivative(b_, r, 2) +
                3.0 * t * t * abs_derivative(b_, r, 1) + t * t * t * abs_eval(b_, r));
    }
    return m;
  }

  // q and its scale only.
  Sample value(Complex s) const {
    Complex p0 = 0.0;
    for (auto it = a_.rbegin(); it != a_.rend(); ++it) p0 = p0 * s + *it;
    const double r = std::abs(s);
    Sample out{p0, 0.0, 0.0, abs_eval(a_, r)};
    if (!b_.empty()) {
      Complex p1 = 0.0;
      for (auto it = b_.rbegin(); it != b_.rend(); ++it) p1 = p1 * s + *it;
      const Complex z = tau_ == 0.0 ? Complex(1.0) : std::exp(-s * tau_);
      out.q += z * p1;
      out.scale += std::abs(z) * abs_eval(b_, r);
    }
    return out;
  }

 private:
  const std::vector<double>& a_;
  const std::vector<double>& b_;
  double tau_;
};

bool finite(Complex z) { return std::isfinite(z.real()) && std::isfinite(z.imag()); }

// Radius containing every root with Re s >= sigma: there |exp(-s tau)| <= exp(-sigma tau),
// so |q(s)| >= |a_n| r^n - sum_{i<n} |a_i| r^i - E sum |b_i| r^i, whose coefficient signs
// change once (Descartes: exactly one positive root). Bisection finds it; a margin keeps
// the contour sides at R clearly away from roots. Returns +inf if E overflows.
double root_radius(const QuasiPolynomial& f, double sigma) {
  const auto& a = f.p0().coefficients();
  const auto& b = f.p1().coefficients();
  const double e = b.empty() ? 0.0 : std::exp(-sigma * f.tau());
  if (!std::isfinite(e)) return std::numeric_limits<double>::infinity();
  const int n = f.p0().degree();
  std::vector<double> g(a.size());
  g[n] = std::abs(a[n]);
  for (int i = 0; i < n; ++i) g[i] = -std::abs(a[i]);
  for (std::size_t i = 0; i < b.size(); ++i) g[i] -= e * std::abs(b[i]);
  auto val = [&](double r) {
    double v = 0.0;
    for (auto it = g.rbegin(); it != g.rend(); ++it) v = v * r + *it;
    return v;
  };
  double lo = 0.0, hi = 1.0;
  while (val(hi) <= 0.0) {
    lo = hi;
    hi *= 2.0;
    if (!std::isfinite(hi)) return hi;
  }
  for (int it = 0; it < 200 && hi - lo > 1e-12 * hi; ++it) {
    const double mid = 0.5 * (lo + hi);
    (val(mid) > 0.0 ? hi : lo) = mid;
  }
  return 1.05 * hi + 1.0;
}

// Phase change of q along the segment a -> b (q(a) = qa, q(b) = qb), by bisection until
// each piece is certified. With c the piece's midpoint and h its half length, Taylor's
// theorem bounds |q(t) - q(c)| <= |q'(c)| h + |q''(c)| h^2 / 2 + max|q'''| h^3 / 6; if that
// is <= |q(c)| / 2, q stays in a disk around q(c) that excludes 0, so q has no zero on the
// piece and its phase change is the principal arg(q(b) / q(a)) (at most pi/3). Nothing
// can hide between samples, and near a root the pieces shrink only in proportion to the
// distance from it. Returns false if q is (numerically) zero on the segment.
bool segment_phase(const Evaluator& ev, Complex a, Complex b, Complex qa, Complex qb,
                   double& phase) {
  struct Piece {
    Complex a, b, qa, qb;
  };
  std::vector<Piece> stack{{a, b, qa, qb}};
  const double min_len = 1e-13 * std::max(rel(a), rel(b));
  while (!stack.empty()) {
    const Piece p = stack.back();
    stack.pop_back();
    const Complex m = 0.5 * (p.a + p.b);
    const Sample sm = ev.at(m);
    if (!finite(sm.q) || std::abs(sm.q) <= kHitResidual * sm.scale) return false;
    const double h = 0.5 * std::abs(p.b - p.a);
    const double change =
        h * (std::abs(sm.dq) +
             h * (0.5 * std::abs(sm.ddq) + h * ev.third_derivative_bound(m, h) / 6.0));
    if (change <= 0.5 * std::abs(sm.q)) {
      phase += std::arg(p.qb / p.qa);
      continue;
    }
    if (h < min_len) return false;
    // Second half pushed first: pieces are consumed in path order, keeping the stack short.
    stack.push_back({m, p.b, sm.q, p.qb});
    stack.push_back({p.a, m, p.qa, sm.q});
  }
  return true;
}

// Phase change along a polyline; false if a root lies on the path.
bool polyline_phase(const Evaluator& ev, const std::vector<Complex>& pts, double& phase) {
  Sample prev = ev.value(pts.front());
  if (!finite(prev.q) || std::abs(prev.q) <= kHitResidual * prev.scale) return false;
  for (std::size_t k = 1; k < pts.size(); ++k) {
    const Sample cur = ev.value(pts[k]);
    if (!finite(cur.q) || std::abs(cur.q) <= kHitResidual * cur.scale) return false;
    if (!segment_phase(ev, pts[k - 1], pts[k], prev.q, cur.q, phase)) return false;
    prev = cur;
  }
  return true;
}

// Roots in the rectangle (sigma, R) x (-R, R) by the argument principle. By conjugate
// symmetry only the upper half path R -> R+jR -> sigma+jR -> sigma is traced: its phase
// change is half the total, and runs between real values, so it is a multiple of pi.
// Where |s| >= R (and Re s >= sigma), q = a_n s^n (1 + w) with |w| < 1 by the choice of
// R, so arg q = n arg s + arg(1 + w) with |arg(1 + w)| < pi/2: along that part of the path
// (the right and top sides and the top of the left side) the phase change follows from its
// end points alone. Only the left side inside the disk |s| < R is tracked numerically.
// Returns -1 if a root lies on the contour (the caller moves the line).
int winding_count(const QuasiPolynomial& f, double sigma, double radius) {
  const Evaluator ev(f);
  const int n = f.p0().degree();
  const double lead = f.p0().leading();
  auto deviation = [&](Complex s, double& dev) {
    const Sample v = ev.value(s);
    Complex sn = lead;
    for (int i = 0; i < n; ++i) sn *= s;
    if (!finite(v.q) || v.q == Complex(0.0)) return false;
    dev = std::arg(v.q / sn);
    return true;
  };
  const double y0 = std::abs(sigma) < radius ? std::sqrt(radius * radius - sigma * sigma) : 0.0;
  const Complex corner(sigma, y0);
  double dev_start = 0.0, dev_corner = 0.0;
  if (!deviation(Complex(radius, 0.0), dev_start) || !deviation(corner, dev_corner)) return -1;
  double phase = n * std::atan2(y0, sigma) + dev_corner - dev_start;
  if (y0 > 0.0 && !polyline_phase(ev, {corner, Complex(sigma, 0.0)}, phase)) return -1;
  const double turns = phase / kPi;
  const double whole = std::round(turns);
  if (std::abs(turns - whole) > 0.25) return -1;  // inconsistent tracking: retry elsewhere
  return static_cast<int>(whole);
}

// Roots (with multiplicity) inside the circle |s - c| < rho, by the argument principle
// on an inscribed 16-gon (within 2 % of rho of the circle; rho is chosen with slack).
int circle_count(const Evaluator& ev, Complex c, double rho) {
  std::vector<Complex> pts;
  for (int k = 0; k < 16; ++k) pts.push_back(c + std::polar(rho, 2.0 * kPi * k / 16.0));
  pts.push_back(pts.front());
  double phase = 0.0;
  if (!polyline_phase(ev, pts, phase)) return -1;
  return static_cast<int>(std::lround(phase / (2.0 * kPi)));
}

// Damped Newton in complex arithmetic: backtrack along the Newton direction (a descent
// direction of |q|) until |q| decreases. Converged when the step is negligible or |q|
// is at rounding level, and |q| is small relative to the scale.
bool newton(const Evaluator& ev, Complex s, double max_step, double left_limit,
            double far_limit, Complex& root) {
  Sample cur = ev.at(s);
  for (int it = 0; it < 100; ++it) {
    if (!finite(cur.q)) return false;
    if (std::abs(cur.q) <= 4.0 * kEps * cur.scale) break;
    if (cur.dq == Complex(0.0)) return false;
    Complex step = cur.q / cur.dq;
    if (!finite(step)) return false;
    const double len = std::abs(step);
    if (len > max_step) step *= max_step / len;
    Complex next = s - step;
    Sample trial = ev.at(next);
    int halvings = 0;
    while ((!finite(trial.q) || std::abs(trial.q) >= std::abs(cur.q)) && halvings < 30) {
      step *= 0.5;
      next = s - step;
      trial = ev.at(next);
      ++halvings;
    }
    if (halvings == 30) break;  // no further decrease possible: at the noise floor
    s = next;
    cur = trial;
    if (s.real() < left_limit || std::abs(s) > far_limit) return false;
    if (std::abs(step) <= 1e-14 * rel(s)) break;
  }
  if (!finite(cur.q) || std::abs(cur.q) > kRootResidual * cur.scale) return false;
  root = s;
  return true;
}

void add_unique(std::vector<Complex>& roots, Complex s) {
  for (const Complex& r : roots)
    if (std::abs(r - s) <= kSameRoot * std::max(rel(r), rel(s))) return;
  roots.push_back(s);
}

// Newton from seeds over the part of the rectangle [sigma, R] x [0, R] inside |s| <= R
// (conjugates are added). `level` doubles every density. Seeds:
// - a uniform grid, its first column on the line;
// - rings of radius R / 2^k about the origin: roots of very different sizes need seeds
//   at every scale, which a uniform grid lacks;
// - the roots of p0 and of p0 + p1 (where roots go as Re s -> +inf, and at tau = 0);
// - chain seeds: where exp(-s tau) p1 matters, roots of a retarded quasi-polynomial form
//   chains about 2 pi / tau apart in Im s that run off to the left, so columns close to
//   the line get rows spaced pi / tau.
std::vector<Complex> newton_search(const QuasiPolynomial& f, double sigma, double radius,
                                   int level) {
  const int scale = 1 << level;
  const int cols = kBaseGrid * scale;
  const double width = radius - sigma;
  const double tau = f.tau();
  const bool delayed = tau > 0.0 && f.p1().degree() >= 0;
  const double chain_rows = delayed ? std::ceil(radius * tau / kPi) * scale : 0.0;
  if ((chain_rows + kBaseGrid * scale) * cols > kMaxSeeds) return {};  // caller's count fails

  std::vector<Complex> seeds;
  auto add_seed = [&](Complex s) {
    if (s.real() >= sigma && s.imag() >= 0.0 && std::abs(s) <= radius) seeds.push_back(s);
  };
  // Row j = 0 lies on the real axis: real seeds stay real and find real roots exactly.
  const int rows = kBaseGrid * scale;
  for (int i = 0; i < cols; ++i)
    for (int j = 0; j < rows; ++j) add_seed({sigma + width * i / cols, radius * j / rows});
  const int spokes = 8 * scale;
  for (double r = radius; r > 1e-9 * radius; r *= 0.5)
    for (int k = 0; k <= spokes; ++k) add_seed(std::polar(r, kPi * k / spokes));
  for (const Complex& s : f.p0().roots()) add_seed({s.real(), std::abs(s.imag())});
  for (const Complex& s : (f.p0() + f.p1()).roots()) add_seed({s.real(), std::abs(s.imag())});
  if (delayed) {
    // A root with Re s >= sigma has |p0(s)| = |exp(-s tau)| |p1(s)| <= exp(-sigma tau)
    // |p1(s)|, so chain seeds go only where that bound is not far below |p0|.
    const double e = std::exp(-sigma * tau);
    const double dy = kPi / tau / scale;
    for (double d : {0.0, 0.25, 0.5, 1.0, 2.0, 4.0}) {
      const double x = sigma + d / tau;
      if (x > radius) break;
      for (double y = 0.0; y <= radius; y += dy) {
        const Complex s(x, y);
        if (e * std::abs(f.p1()(s)) >= 0.1 * std::abs(f.p0()(s))) add_seed(s);
      }
    }
  }

  const Evaluator ev(f);
  const double max_step = 0.25 * std::max(width, radius);
  const double left_limit = sigma - width - 1.0;
  const double far_limit = 3.0 * std::max(radius, std::abs(sigma)) + 1.0;
  std::vector<Complex> found;
  for (const Complex& seed : seeds) {
    Complex r;
    if (!newton(ev, seed, max_step, left_limit, far_limit, r)) continue;
    // A complex seed converging to a real root leaves rounding noise in Im.
    if (std::abs(r.imag()) <= kSameRoot * rel(r)) r.imag(0.0);
    add_unique(found, r);
    if (r.imag() != 0.0) add_unique(found, std::conj(r));
  }
  return found;
}

// Multiple roots: Newton only reaches them to ~eps^(1/m), so their approximations from
// different seeds may stay apart. Points within kClusterTol of each other are grouped and
// each group is weighed by the argument principle on a circle around it. The circle is as
// large as the neighbours allow (up to 1e-3 relative), so the count is robust to the spread.
// Returns the total multiplicity and one representative (the mean) per group; -1 if a
// circle cannot be traced.
int cluster_count(const Evaluator& ev, const std::vector<Complex>& roots,
                  std::vector<Complex>& reps) {
  // Single linkage by union-find over all pairs.
  std::vector<std::size_t> parent(roots.size());
  for (std::size_t i = 0; i < roots.size(); ++i) parent[i] = i;
  auto find = [&](std::size_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  for (std::size_t i = 0; i < roots.size(); ++i)
    for (std::size_t j = i + 1; j < roots.size(); ++j)
      if (std::abs(roots[i] - roots[j]) <= kClusterTol * std::max(rel(roots[i]), rel(roots[j])))
        parent[find(i)] = find(j);
  std::vector<int> group(roots.size(), -1);
  std::vector<int> label(roots.size(), -1);
  int groups = 0;
  for (std::size_t i = 0; i < roots.size(); ++i) {
    const std::size_t r = find(i);
    if (label[r] < 0) label[r] = groups++;
    group[i] = label[r];
  }
  reps.clear();
  int total = 0;
  for (int g = 0; g < groups; ++g) {
    Complex centre = 0.0;
    int members = 0;
    for (std::size_t i = 0; i < roots.size(); ++i)
      if (group[i] == g) {
        centre += roots[i];
        ++members;
      }
    centre /= static_cast<double>(members);
    double spread = 0.0, gap = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < roots.size(); ++i) {
      const double d = std::abs(roots[i] - centre);
      if (group[i] == g)
        spread = std::max(spread, d);
      else
        gap = std::min(gap, d);
    }
    const double rho = std::min(0.45 * gap, std::max(1e-3 * rel(centre), 10.0 * spread));
    if (!(rho > 2.0 * spread)) return -1;
    const int m = circle_count(ev, centre, rho);
    if (m < 1) return -1;
    total += m;
    if (std::abs(centre.imag()) <= kClusterTol * rel(centre)) centre.imag(0.0);
    reps.push_back(centre);
  }
  return total;
}

bool by_real_desc(Complex a, Complex b) {
  if (a.real() != b.real()) return a.real() > b.real();
  return a.imag() > b.imag();
}

}  // namespace

// ---------------------------------------------------------------- Polynomial

Polynomial::Polynomial(std::vector<double> ascending) : c_(std::move(ascending)) {
  for (double v : c_)
    if (!std::isfinite(v))
      throw std::invalid_argument("Polynomial: coefficients must be finite numbers");
  while (!c_.empty() && c_.back() == 0.0) c_.pop_back();
}

Polynomial Polynomial::from_descending(const std::vector<double>& descending) {
  return Polynomial(std::vector<double>(descending.rbegin(), descending.rend()));
}

int Polynomial::degree() const { return static_cast<int>(c_.size()) - 1; }

double Polynomial::leading() const { return c_.empty() ? 0.0 : c_.back(); }

double Polynomial::operator()(double s) const {
  double v = 0.0;
  for (auto it = c_.rbegin(); it != c_.rend(); ++it) v = v * s + *it;
  return v;
}

Complex Polynomial::operator()(Complex s) const {
  Complex v = 0.0;
  for (auto it = c_.rbegin(); it != c_.rend(); ++it) v = v * s + *it;
  return v;
}

Polynomial Polynomial::derivative() const {
  std::vector<double> d;
  for (std::size_t i = 1; i < c_.size(); ++i) d.push_back(static_cast<double>(i) * c_[i]);
  return Polynomial(std::move(d));
}

Polynomial Polynomial::operator+(const Polynomial& o) const {
  std::vector<double> r(std::max(c_.size(), o.c_.size()), 0.0);
  for (std::size_t i = 0; i < c_.size(); ++i) r[i] += c_[i];
  for (std::size_t i = 0; i < o.c_.size(); ++i) r[i] += o.c_[i];
  return Polynomial(std::move(r));
}

Polynomial Polynomial::operator*(const Polynomial& o) const {
  if (c_.empty() || o.c_.empty()) return Polynomial();
  std::vector<double> r(c_.size() + o.c_.size() - 1, 0.0);
  for (std::size_t i = 0; i < c_.size(); ++i)
    for (std::size_t j = 0; j < o.c_.size(); ++j) r[i + j] += c_[i] * o.c_[j];
  return Polynomial(std::move(r));
}

Polynomial Polynomial::operator*(double k) const {
  std::vector<double> r(c_);
  for (double& v : r) v *= k;
  return Polynomial(std::move(r));
}

std::vector<Complex> Polynomial::roots() const {
  std::vector<Complex> out;
  if (degree() <= 0) return out;
  // Exact zero roots are split off first: the companion matrix would only blur them.
  std::size_t low = 0;
  while (c_[low] == 0.0) {
    out.emplace_back(0.0, 0.0);
    ++low;
  }
  const int n = degree() - static_cast<int>(low);
  if (n == 1) {
    out.emplace_back(-c_[low] / c_[low + 1], 0.0);
  } else if (n > 1) {
    // Companion matrix of the monic polynomial: ones on the subdiagonal, the negated
    // normalised coefficients in the last column.
    Eigen::MatrixXd comp = Eigen::MatrixXd::Zero(n, n);
    for (int i = 1; i < n; ++i) comp(i, i - 1) = 1.0;
    for (int i = 0; i < n; ++i) comp(i, n - 1) = -c_[low + i] / c_.back();
    Eigen::EigenSolver<Eigen::MatrixXd> solver(comp, false);
    if (solver.info() != Eigen::Success)
      throw std::runtime_error("Polynomial::roots: eigenvalue iteration did not converge");
    for (int i = 0; i < n; ++i) out.push_back(solver.eigenvalues()(i));
  }
  return out;
}

// ---------------------------------------------------------------- QuasiPolynomial

QuasiPolynomial::QuasiPolynomial(Polynomial p0, Polynomial p1, double tau)
    : p0_(std::move(p0)), p1_(std::move(p1)), tau_(tau) {
  if (!(std::isfinite(tau_) && tau_ >= 0.0))
    throw std::invalid_argument("QuasiPolynomial: delay tau must be finite and >= 0 (got " +
                                std::to_string(tau_) + ")");
  if (p0_.degree() <= p1_.degree())
    throw std::invalid_argument(
        "QuasiPolynomial: not of retarded type, need deg p0 > deg p1 (got deg p0 = " +
        std::to_string(p0_.degree()) + ", deg p1 = " + std::to_string(p1_.degree()) + ")");
}

Complex QuasiPolynomial::operator()(Complex s) const { return Evaluator(*this).value(s).q; }

Complex QuasiPolynomial::derivative(Complex s) const { return Evaluator(*this).at(s).dq; }

int QuasiPolynomial::count_right_of(double sigma) const {
  if (!std::isfinite(sigma))
    throw std::invalid_argument("QuasiPolynomial::count_right_of: sigma must be finite");
  // A root on the line Re s = sigma is not right of it: if the contour meets a root, the
  // line moves right by 1e-10, 8e-10, ... (relative, at most ~2e-4) until it is clear,
  // so roots that close to the line count as on it.
  for (int attempt = 0; attempt < 9; ++attempt) {
    const double line =
        attempt == 0 ? sigma
                     : sigma + 1e-10 * std::max(1.0, std::abs(sigma)) * std::pow(8.0, attempt - 1);
    const double radius = root_radius(*this, line);
    if (!std::isfinite(radius))
      throw std::runtime_error("QuasiPolynomial::count_right_of: exp(-sigma tau) overflows");
    if (line >= radius) return 0;  // every root has |s| < radius <= Re s
    const int n = winding_count(*this, line, radius);
    if (n >= 0) return n;
  }
  throw std::runtime_error(
      "QuasiPolynomial::count_right_of: could not trace a root-free contour near Re s = " +
      std::to_string(sigma));
}

std::vector<Complex> QuasiPolynomial::roots_right_of(double sigma) const {
  if (!std::isfinite(sigma))
    throw std::invalid_argument("QuasiPolynomial::roots_right_of: sigma must be finite");
  const Evaluator ev(*this);
  // The contour line sits a little left of sigma so roots on Re s = sigma are strictly
  // inside; it moves further left if a root lies on or very near it.
  const double unit = std::max(1.0, std::abs(sigma));
  const double radius = root_radius(*this, sigma - 1e-3 * unit);
  if (!std::isfinite(radius))
    throw std::runtime_error("QuasiPolynomial::roots_right_of: exp(-sigma tau) overflows");
  if (sigma >= radius) return {};

  // Newton results per grid level (the seeds barely depend on the small line shifts).
  std::vector<std::vector<Complex>> levels;
  for (int attempt = 0; attempt < 5; ++attempt) {
    const double line = sigma - 1e-6 * unit * std::pow(4.0, attempt);
    const int expected = winding_count(*this, line, radius);
    if (expected < 0) continue;  // a root on the contour: move the line
    if (expected == 0) return {};
    bool line_clear = true;
    std::size_t previous_groups = 0;
    for (int level = 0; level <= kRefinements && line_clear; ++level) {
      if (static_cast<int>(levels.size()) <= level)
        levels.push_back(newton_search(*this, line, radius, level));
      std::vector<Complex> inside;
      for (const Complex& r : levels[level]) {
        if (std::abs(r.real() - line) <= kLineClear * rel(r)) line_clear = false;
        if (r.real() > line) inside.push_back(r);
      }
      if (!line_clear) break;
      std::vector<Complex> out;
      if (static_cast<int>(inside.size()) == expected) {
        out = inside;
      } else if (!inside.empty()) {
        // The deficit or surplus may be multiple roots, whose Newton approximations
        // scatter. Accept the multiplicity-weighted count only once a denser grid
        // found the same groups, i.e. nothing new.
        std::vector<Complex> reps;
        const int weighted = cluster_count(ev, inside, reps);
        if (weighted == expected && level > 0 && reps.size() == previous_groups) out = reps;
        previous_groups = weighted >= 0 ? reps.size() : 0;
      }
      if (out.empty()) continue;
      std::vector<Complex> kept;
      for (const Complex& r : out)
        if (r.real() >= sigma - 1e-10 * rel(r)) kept.push_back(r);
      std::sort(kept.begin(), kept.end(), by_real_desc);
      return kept;
    }
    if (line_clear) break;  // every grid level failed on a clear contour
  }
  throw std::runtime_error(
      "QuasiPolynomial::roots_right_of: Newton search does not match the argument-principle "
      "count right of Re s = " +
      std::to_string(sigma));
}

Complex QuasiPolynomial::rightmost_root() const {
  if (p0_.degree() == 0)  // then p1 = 0 and q is a nonzero constant
    throw std::runtime_error("QuasiPolynomial::rightmost_root: a nonzero constant has no roots");
  // Bracket the largest real part by argument-principle counts (cheap: no Newton) between
  // lo (a root right of it) and hi (none), then search only right of lo. Steps grow
  // geometrically from 0 in either direction; count_right_of is 0 beyond the root radius,
  // so the upward search ends.
  double lo = 0.0, hi = 0.0;
  if (count_right_of(0.0) > 0) {
    for (double step = 1.0;; step *= 2.0) {
      hi = lo + step;
      if (count_right_of(hi) == 0) break;
      lo = hi;
    }
  } else {
    for (lo = -1.0; count_right_of(lo) == 0; lo -= std::max(1.0, std::abs(lo))) {
      hi = lo;
      if (!std::isfinite(root_radius(*this, lo - std::max(1.0, std::abs(lo)))))
        throw std::runtime_error(
            "QuasiPolynomial::rightmost_root: no root found before exp(-sigma tau) overflows");
    }
  }
  while (hi - lo > 0.25 * std::max(1.0, std::abs(lo))) {
    const double mid = 0.5 * (lo + hi);
    (count_right_of(mid) > 0 ? lo : hi) = mid;
  }
  const std::vector<Complex> roots = roots_right_of(lo);
  if (roots.empty())
    throw std::runtime_error("QuasiPolynomial::rightmost_root: count and root search disagree");
  return roots.front();  // sorted: max Re, then Im >= 0 first
}

std::vector<Complex> QuasiPolynomial::rightmost_modes(std::size_t count) const {
  std::vector<Complex> modes;
  if (tau_ == 0.0 || p1_.degree() < 0) {
    // A polynomial (p0 + p1): all its roots at once. Companion eigenvalues of a real root
    // may carry an imaginary part of round-off size, of either sign.
    for (const Complex& r : (p0_ + p1_).roots()) {
      if (r.imag() >= -1e-9 * std::max(1.0, std::abs(r))) modes.push_back(r.imag() < 0.0 ? Complex(r.real(), 0.0) : r);
    }
    std::sort(modes.begin(), modes.end(), [](const Complex& a, const Complex& b) { return a.real() > b.real(); });
  } else {
    // Lower the bound by growing steps until `count` modes lie right of it: a retarded
    // quasi-polynomial has infinitely many roots, in chains towards Re s -> -inf.
    const Complex first = rightmost_root();
    for (double step = std::max(1.0, std::abs(first.real()));; step *= 2.0) {
      const double sigma = first.real() - step;
      if (!std::isfinite(root_radius(*this, sigma)))
        throw std::runtime_error("QuasiPolynomial::rightmost_modes: too few roots before exp(-sigma tau) overflows");
      modes.clear();
      for (const Complex& r : roots_right_of(sigma)) {
        if (r.imag() >= 0.0) modes.push_back(r);
      }
      if (modes.size() >= count) break;
    }
  }
  if (modes.size() > count) modes.resize(count);
  return modes;
}

// ---------------------------------------------------------------- delay margin

namespace {

// |p(jw)|^2 as a polynomial in u = w^2: p(jw) = E + j w O with E, O real polynomials in u,
// so |p(jw)|^2 = E(u)^2 + u O(u)^2. Working in u halves the degree of the crossing equation.
Polynomial magnitude_squared(const Polynomial& p) {
  const auto& c = p.coefficients();
  std::vector<double> e, o;
  for (std::size_t k = 0; k < c.size(); ++k) {
    const double sign = (k / 2) % 2 == 0 ? 1.0 : -1.0;  // j^k = sign * (1 or j)
    (k % 2 == 0 ? e : o).push_back(sign * c[k]);
  }
  const Polynomial ep(e), op(o), u(std::vector<double>{0.0, 1.0});
  return ep * ep + u * op * op;
}

}  // namespace

DelayMargin delay_margin(const Polynomial& p0, const Polynomial& p1) {
  if (p0.degree() <= p1.degree())
    throw std::invalid_argument(
        "delay_margin: not of retarded type, need deg p0 > deg p1 (got deg p0 = " +
        std::to_string(p0.degree()) + ", deg p1 = " + std::to_string(p1.degree()) + ")");
  const Polynomial sum = p0 + p1;
  // Roots on the imaginary axis (to rounding) count as unstable: no margin exists.
  bool hurwitz = sum(0.0) != 0.0;
  for (const Complex& r : sum.roots())
    if (r.real() >= -1e-12 * rel(r)) hurwitz = false;
  if (!hurwitz)
    throw std::invalid_argument(
        "delay_margin: p0 + p1 must be Hurwitz (all roots Re < 0) at tau = 0");

  constexpr double kInf = std::numeric_limits<double>::infinity();
  DelayMargin best{kInf, 0.0};
  if (p1.degree() < 0) return best;

  const Polynomial g = magnitude_squared(p0) + magnitude_squared(p1) * -1.0;
  const Polynomial dg = g.derivative();
  const std::vector<double>& gc = g.coefficients();
  for (const Complex& root : g.roots()) {
    if (root.real() <= 0.0 || std::abs(root.imag()) > 1e-6 * rel(root)) continue;
    // Polish the companion eigenvalue on the real polynomial (it may carry an error
    // proportional to the largest root).
    double u = root.real();
    for (int it = 0; it < 20; ++it) {
      const double d = dg(u);
      if (d == 0.0) break;
      const double step = g(u) / d;
      const double next = u - step;
      if (!(next > 0.0) || std::abs(g(next)) > std::abs(g(u))) break;
      u = next;
      if (std::abs(step) <= 1e-15 * u) break;
    }
    if (std::abs(g(u)) > 1e-9 * abs_eval(gc, u)) continue;  // not a real root after all
    const double w = std::sqrt(u);
    const Complex jw(0.0, w);
    const Complex b = p1(jw);
    if (b == Complex(0.0)) continue;  // common imaginary root: excluded by Hurwitz
    // exp(-j w tau) = -p0/p1  =>  w tau = -arg(-p0/p1) (mod 2 pi), smallest tau >= 0.
    double theta = -std::arg(-p0(jw) / b);
    if (theta < 0.0) theta += 2.0 * kPi;
    const double tau = theta / w;
    if (tau < best.tau) best = {tau, w};
  }
  return best;
}

}  // namespace ddmr::core
