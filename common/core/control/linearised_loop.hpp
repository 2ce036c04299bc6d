#pragma once
// The closed loop linearised at straight motion, for a true robot that differs from the
// nominal one that layers 1-2 and the design assume (docs/robustness.md, "Robust
// stability"). With an exact model, layer 1 decouples exactly and the heading loop's
// characteristic function is the design's p_a(s, e^{-s tau}); with model error it is not,
// and this is what it becomes.
//
// How: the loop "true plant + layer 1 (nominal a_ij, wheel accelerations estimated with
// the nominal model, as the robot does) + layer 2 + outer layer" is linearised at its own
// equilibrium of straight motion, from the very functions the robot runs (Plant and
// OnboardController), by central differences. Sampling is left out: the continuous law,
// as the midpoint scheme approximates to second order in the inner period.
// At straight motion the left-right symmetry splits the linear loop exactly into
//   - a velocity channel (v, i_l + i_r): delay-free, its polynomial det(sI - A_v);
//   - a heading channel (phi, phi', i_r - i_l), closed through both delayed feedbacks
//     (layer 2 and the outer layer's k1, k2 terms, each delayed by tau):
//       det(sI - A_h - B_h F_h e^{-s tau}) = p0(s) + e^{-s tau} p1(s).
// y2 - y_m sees the heading channel only (to first order).
#include <array>
#include <cstddef>
#include <vector>

#include "core/control/onboard_controller.hpp"
#include "core/design/design.hpp"
#include "core/math/quasi_polynomial.hpp"
#include "core/model/plant.hpp"
#include "core/model/robot_params.hpp"

namespace ddmr::core {

// What the linearised loop is made of.
struct LoopModel {
  RobotParams nominal;            // what layers 1-2 and the design assume
  RobotParams truth;              // what the plant is
  InnerTuning inner;              // lambda01, lambda11
  DesignParams design;            // chi1, chi2, chi3, k2 (layer 2 and the outer gains)
  double velocity_command = 0.5;  // w1 [m/s] at the operating point
};

struct LinearisedLoop {
  PlantState equilibrium;             // straight motion (omega_l = omega_r), phi = 0, w2 = 0
  double velocity = 0.0;              // [m/s] y1 there: w1 only when the model is exact
  Polynomial velocity_channel;        // det(sI - A_v)
  Polynomial heading_p0, heading_p1;  // the heading channel's quasi-polynomial
  // Largest |entry| coupling the two channels, relative to the largest |entry| of the
  // linear loop: 0 up to round-off (left-right symmetry); checked, not assumed.
  double coupling = 0.0;
};

// Throws std::runtime_error when the loop has no equilibrium of straight motion that
// Newton's method finds from the true robot's operating point.
LinearisedLoop linearise_loop(const LoopModel& model);

struct LoopRoots {
  Complex heading;   // the heading channel's rightmost root at tau (Im >= 0)
  Complex heading_second;  // its next mode (one per conjugate pair); -inf if none found
  Complex velocity;  // the velocity channel's rightmost root (Im >= 0)
  Complex rightmost() const { return heading.real() >= velocity.real() ? heading : velocity; }
  bool stable() const { return rightmost().real() < 0.0; }
};
LoopRoots loop_roots(const LinearisedLoop& loop, double tau);

// Stable at tau: the velocity polynomial Hurwitz and no root of the heading channel in
// Re s >= 0 (argument principle). Cheaper than loop_roots.
bool loop_stable(const LinearisedLoop& loop, double tau);

// How far one parameter's error may go alone, each way, before the loop loses stability
// at tau: the first unstable error along each ray from 0 (true = nominal (1 + error)),
// found on a grid of `grid` steps up to `cap` and refined by bisection to 1e-4 of the
// cap. A true robot that is not physical (RobotParams::validate) ends the ray: capped.
struct ParameterTolerance {
  std::size_t parameter = 0;  // index into robot_param_fields()
  double below = 0.0;         // [-] stable for errors in (-below, above); `cap` if not lost
  double above = 0.0;
  bool below_capped = false;  // stable up to -cap (or to the smallest physical value)
  bool above_capped = false;
  LoopRoots root_below, root_above;  // roots just beyond the bound (at the cap if capped)
};
ParameterTolerance tolerated_error(const LoopModel& model, std::size_t parameter, double tau, double cap,
                                   int grid = 50);

// The largest e such that the loop is stable at tau at every vertex of the box
// [-e, e]^n over `parameters` and at every centre of its faces (each parameter alone at
// +-e), by grid and bisection as tolerated_error. The vertices are where first-order
// effects add up worst; a point inside can be worse only through the curvature of the
// stability boundary, so this is a bound over those points, and reported as such.
struct UniformBound {
  double epsilon = 0.0;  // [-]
  bool capped = false;   // every point stable up to the cap
  std::array<double, kRobotParamCount> worst_point{};  // an unstable point just beyond e
  LoopRoots worst_roots;                               // its roots
  std::size_t vertices = 0;                            // 2^n
};
// parameters: at most 16 (2^16 vertices).
UniformBound uniform_error_bound(const LoopModel& model, const std::vector<std::size_t>& parameters, double tau,
                                 double cap, int grid = 50);

}  // namespace ddmr::core
