#include "core/control/linearised_loop.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>

#include "core/base/config_error.hpp"

namespace ddmr::core {
namespace {

constexpr int kStates = 5;  // omega_l, omega_r, phi, i_l, i_r (PlantIndex order)
using Vec5 = Eigen::Matrix<double, kStates, 1>;
using Mat5 = Eigen::Matrix<double, kStates, kStates>;

// The closed loop without its delayed feedback: the true plant driven by layer 1, which
// sees the nominal robot, for a given layer-2 output w2.
class InnerClosedLoop {
 public:
  explicit InnerClosedLoop(const LoopModel& m)
      : truth_(m.truth),
        nominal_(m.nominal),
        controller_(m.nominal, m.inner, derive_gains(m.design).layer2),
        w1_(m.velocity_command) {}

  Vec5 rate(const Vec5& z, double w2) const {
    PlantState x = PlantState::Zero();
    x.head<kStates>() = z;
    // The robot estimates the wheel accelerations from the measured state with its
    // (nominal) model; the true plant responds with its own.
    const Voltages u = controller_.decoupling_layer(nominal_.measure_wheels(x, WheelTorques{}), w1_, w2);
    return truth_.derivative(x, u, WheelTorques{}).head<kStates>();
  }

  const Plant& truth() const { return truth_; }
  double w1() const { return w1_; }

 private:
  Plant truth_, nominal_;
  OnboardController controller_;
  double w1_;
};

// Central-difference step for a state of typical size `scale`. The loop is polynomial of
// degree two in the state, so central differences are exact but for round-off.
double step_for(double value, double scale) { return 1e-6 * std::max(std::abs(value), scale); }

Vec5 state_scales(const Vec5& z) {
  const double omega = std::max({std::abs(z[kOmegaL]), std::abs(z[kOmegaR]), 1.0});
  const double current = std::max({std::abs(z[kCurrentL]), std::abs(z[kCurrentR]), 0.1});
  Vec5 s;
  s << omega, omega, 1.0, current, current;
  return s;
}

Mat5 state_jacobian(const InnerClosedLoop& loop, const Vec5& z, double w2) {
  const Vec5 scales = state_scales(z);
  Mat5 J;
  for (int j = 0; j < kStates; ++j) {
    const double h = step_for(z[j], scales[j]);
    Vec5 plus = z, minus = z;
    plus[j] += h;
    minus[j] -= h;
    J.col(j) = (loop.rate(plus, w2) - loop.rate(minus, w2)) / (plus[j] - minus[j]);
  }
  return J;
}

// Straight motion at rest: omega_l = omega_r and constant currents, with w2 = 0 (the
// heading-layer input is zero when phi' and the estimated phi'' are, by symmetry).
// Newton on the four rates (omega_l', omega_r', i_l', i_r') from the true robot's own
// operating point at w1.
Vec5 equilibrium(const InnerClosedLoop& loop) {
  const PlantState start = loop.truth().operating_point(loop.w1(), 0.0);
  Vec5 z = start.head<kStates>();
  const int rows[4] = {kOmegaL, kOmegaR, kCurrentL, kCurrentR};
  auto residual = [&](const Vec5& at) {
    const Vec5 r = loop.rate(at, 0.0);
    Eigen::Vector4d out;
    for (int i = 0; i < 4; ++i) out[i] = r[rows[i]];
    return out;
  };
  const Vec5 scales = state_scales(z);
  // Converged: the rates are round-off next to those at the start (the size the model
  // error gives them; 1 rad/s^2 or A/s when it gives none). At least one Newton step is
  // taken, so that an exact model's start is polished too.
  const double tolerance = 1e-10 * (1.0 + residual(z).cwiseAbs().maxCoeff() + std::abs(loop.rate(z, 0.0)[kOmegaL]));
  for (int iteration = 0; iteration < 50; ++iteration) {
    const Eigen::Vector4d r = residual(z);
    if (r.cwiseAbs().maxCoeff() <= tolerance && iteration > 0) return z;
    const Mat5 J = state_jacobian(loop, z, 0.0);
    Eigen::Matrix4d Jr;
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) Jr(i, j) = J(rows[i], rows[j]);
    const Eigen::Vector4d dz = Jr.fullPivLu().solve(-r);
    if (!dz.allFinite()) break;
    for (int j = 0; j < 4; ++j) z[rows[j]] += dz[j];
    if ((dz.array().abs() <= 1e-13 * Eigen::Vector4d(scales[0], scales[1], scales[3], scales[4]).array()).all()) {
      return z;
    }
  }
  throw std::runtime_error(
      "the closed loop has no equilibrium of straight motion near the true robot's operating point (w1 = " +
      std::to_string(loop.w1()) + " m/s): Newton's method did not converge");
}

// det(sI - M) for a 2x2 or 3x3 M, ascending coefficients.
Polynomial characteristic(const Eigen::MatrixXd& M) {
  if (M.rows() == 2) return Polynomial({M.determinant(), -M.trace(), 1.0});
  const double c2 = -M.trace();
  const double c1 = M(0, 0) * M(1, 1) - M(0, 1) * M(1, 0) + M(0, 0) * M(2, 2) - M(0, 2) * M(2, 0) +
                    M(1, 1) * M(2, 2) - M(1, 2) * M(2, 1);
  return Polynomial({-M.determinant(), c1, c2, 1.0});
}

// -F adj(sI - A) B for a 3x3 A: adj(sI - A) = s^2 I + s (A + c2 I) + (A^2 + c2 A + c1 I)
// (Faddeev-LeVerrier), with det(sI - A) = s^3 + c2 s^2 + c1 s + c0. Computed this way
// rather than as det(sI - A - BF) - det(sI - A), whose leading terms would cancel.
Polynomial delayed_part(const Eigen::Matrix3d& A, const Eigen::Vector3d& B, const Eigen::RowVector3d& F) {
  const Polynomial p0 = characteristic(A);
  const std::vector<double>& c = p0.coefficients();
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d B1 = A + c[2] * I;
  const Eigen::Matrix3d B0 = A * A + c[2] * A + c[1] * I;
  return Polynomial({-(F * B0 * B).value(), -(F * B1 * B).value(), -(F * B).value()});
}

// Im >= 0 of a conjugate pair; the larger real root of a real pair first.
Complex upper(Complex r) { return Complex(r.real(), std::abs(r.imag())); }

Complex polynomial_rightmost(const Polynomial& p) {
  Complex best(-std::numeric_limits<double>::infinity(), 0.0);
  for (const Complex& r : p.roots()) {
    if (r.real() > best.real()) best = upper(r);
  }
  return best;
}

bool hurwitz(const Polynomial& p) {
  for (const Complex& r : p.roots()) {
    if (!(r.real() < 0.0)) return false;
  }
  return true;
}

// The loop with the relative errors `e`, or nothing when its true robot is not physical.
std::optional<LinearisedLoop> perturbed_loop(const LoopModel& m, const std::array<double, kRobotParamCount>& e) {
  LoopModel p = m;
  p.truth = with_relative_errors(m.nominal, e);
  try {
    p.truth.validate();
  } catch (const ConfigError&) {
    return std::nullopt;
  }
  return linearise_loop(p);
}

// The first error along a ray (errors = direction * r, r in (0, cap]) at which the loop is
// unstable at tau: grid, then bisection between the last stable and the first unstable
// point. capped: none found (or the ray left the physical robots first).
struct RayResult {
  double bound;
  bool capped;
};

template <typename StableAt>
RayResult first_instability(StableAt stable_at, double cap, int grid) {
  if (!(cap > 0.0) || grid < 1) throw std::invalid_argument("tolerance search: cap must be > 0 and grid >= 1");
  double stable = 0.0;
  for (int k = 1; k <= grid; ++k) {
    const double r = cap * k / grid;
    const std::optional<bool> s = stable_at(r);
    if (!s) return {stable, true};  // unphysical from here on
    if (*s) {
      stable = r;
      continue;
    }
    double lo = stable, hi = r;
    while (hi - lo > 1e-4 * cap) {
      const double mid = 0.5 * (lo + hi);
      const std::optional<bool> sm = stable_at(mid);
      (sm && *sm ? lo : hi) = mid;
    }
    return {lo, false};
  }
  return {cap, true};
}

}  // namespace

LinearisedLoop linearise_loop(const LoopModel& model) {
  const InnerClosedLoop loop(model);
  LinearisedLoop out;
  const Vec5 z = equilibrium(loop);
  out.equilibrium = PlantState::Zero();
  out.equilibrium.head<kStates>() = z;
  out.velocity = loop.truth().linear_velocity(out.equilibrium);

  const Mat5 A = state_jacobian(loop, z, 0.0);
  const double h = 1e-6;
  const Vec5 B = (loop.rate(z, h) - loop.rate(z, -h)) / (2.0 * h);  // layer 1 is linear in w2

  // Sum/difference coordinates q = T x: (v, i_sum, phi, phi', i_diff), with the true
  // robot's r_W, b_W (phi' is what the heading sensor reports, and the phi row's rate).
  const double rw = model.truth.wheel_radius, bw = model.truth.half_track;
  Mat5 T = Mat5::Zero();
  T(0, kOmegaL) = T(0, kOmegaR) = rw / 2.0;
  T(1, kCurrentL) = T(1, kCurrentR) = 0.5;
  T(2, kPhi) = 1.0;
  T(3, kOmegaL) = -rw / (2.0 * bw);
  T(3, kOmegaR) = rw / (2.0 * bw);
  T(4, kCurrentL) = -0.5;
  T(4, kCurrentR) = 0.5;
  const Mat5 Tinv = T.inverse();
  const Mat5 Aq = T * A * Tinv;
  const Vec5 Bq = T * B;

  const double off_diagonal = std::max(Aq.block<2, 3>(0, 2).cwiseAbs().maxCoeff(), Aq.block<3, 2>(2, 0).cwiseAbs().maxCoeff());
  out.coupling = std::max(off_diagonal / Aq.cwiseAbs().maxCoeff(), Bq.head<2>().cwiseAbs().maxCoeff() / Bq.cwiseAbs().maxCoeff());

  out.velocity_channel = characteristic(Aq.block<2, 2>(0, 0));
  const Eigen::Matrix3d Ah = Aq.block<3, 3>(2, 2);
  const Eigen::Vector3d Bh = Bq.tail<3>();
  // w2's delayed feedback: layer 2 (-rho0 psi5 - rho1 psi6) plus kappa times the outer
  // layer's k1 psi5 + k2 psi6, both of phi and phi' tau ago.
  const DesignGains g = derive_gains(model.design);
  const Eigen::RowVector3d Fh(g.layer2.kappa * g.k1 - g.layer2.rho0, g.layer2.kappa * g.k2 - g.layer2.rho1, 0.0);
  out.heading_p0 = characteristic(Ah);
  out.heading_p1 = delayed_part(Ah, Bh, Fh);
  return out;
}

LoopRoots loop_roots(const LinearisedLoop& loop, double tau) {
  LoopRoots r;
  const std::vector<Complex> modes = QuasiPolynomial(loop.heading_p0, loop.heading_p1, tau).rightmost_modes(2);
  r.heading = modes.at(0);
  r.heading_second = modes.size() > 1 ? modes[1] : Complex(-std::numeric_limits<double>::infinity(), 0.0);
  r.velocity = polynomial_rightmost(loop.velocity_channel);
  return r;
}

bool loop_stable(const LinearisedLoop& loop, double tau) {
  return hurwitz(loop.velocity_channel) &&
         QuasiPolynomial(loop.heading_p0, loop.heading_p1, tau).count_right_of(0.0) == 0;
}

ParameterTolerance tolerated_error(const LoopModel& model, std::size_t parameter, double tau, double cap, int grid) {
  if (parameter >= kRobotParamCount) throw std::invalid_argument("tolerated_error: no such parameter");
  ParameterTolerance t;
  t.parameter = parameter;
  for (const double sign : {-1.0, 1.0}) {
    auto errors = [&](double r) {
      std::array<double, kRobotParamCount> e{};
      e[parameter] = sign * r;
      return e;
    };
    const RayResult ray = first_instability(
        [&](double r) -> std::optional<bool> {
          const std::optional<LinearisedLoop> l = perturbed_loop(model, errors(r));
          if (!l) return std::nullopt;
          return loop_stable(*l, tau);
        },
        cap, grid);
    // The roots just beyond the bound (or at the last physical point of a capped ray).
    double at = ray.capped ? ray.bound : std::min(cap, ray.bound + 1e-4 * cap);
    std::optional<LinearisedLoop> l = perturbed_loop(model, errors(at));
    const LoopRoots roots = l ? loop_roots(*l, tau) : LoopRoots{};
    (sign < 0 ? t.below : t.above) = ray.bound;
    (sign < 0 ? t.below_capped : t.above_capped) = ray.capped;
    (sign < 0 ? t.root_below : t.root_above) = roots;
  }
  return t;
}

UniformBound uniform_error_bound(const LoopModel& model, const std::vector<std::size_t>& parameters, double tau,
                                 double cap, int grid) {
  if (parameters.empty() || parameters.size() > 16) {
    throw std::invalid_argument("uniform_error_bound: between 1 and 16 parameters");
  }
  for (std::size_t p : parameters) {
    if (p >= kRobotParamCount) throw std::invalid_argument("uniform_error_bound: no such parameter");
  }
  UniformBound u;
  u.vertices = std::size_t{1} << parameters.size();
  // The points checked at radius r: the box's vertices, then its face centres (each
  // parameter alone at -r and +r), so that the bound never exceeds a single parameter's.
  const std::size_t points = u.vertices + 2 * parameters.size();
  auto point = [&](std::size_t index, double r) {
    std::array<double, kRobotParamCount> e{};
    if (index < u.vertices) {
      for (std::size_t k = 0; k < parameters.size(); ++k) e[parameters[k]] = (index >> k & 1U) ? r : -r;
    } else {
      const std::size_t face = index - u.vertices;
      e[parameters[face / 2]] = face % 2 ? r : -r;
    }
    return e;
  };
  // Unstable at r: some point unstable (or not physical: the box has left the robots).
  std::size_t culprit = 0;
  auto all_stable = [&](double r) -> std::optional<bool> {
    // The last culprit first: near the bound it is usually the same point.
    for (std::size_t n = 0; n < points; ++n) {
      const std::size_t i = (culprit + n) % points;
      const std::optional<LinearisedLoop> l = perturbed_loop(model, point(i, r));
      if (!l) return std::nullopt;
      if (!loop_stable(*l, tau)) {
        culprit = i;
        return false;
      }
    }
    return true;
  };
  const RayResult ray = first_instability(all_stable, cap, grid);
  u.epsilon = ray.bound;
  u.capped = ray.capped;
  if (!ray.capped) {
    const double beyond = std::min(cap, ray.bound + 1e-4 * cap);
    all_stable(beyond);  // sets culprit to an unstable point there
    u.worst_point = point(culprit, beyond);
    const std::optional<LinearisedLoop> l = perturbed_loop(model, u.worst_point);
    if (l) u.worst_roots = loop_roots(*l, tau);
  }
  return u;
}

}  // namespace ddmr::core
