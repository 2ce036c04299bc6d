#pragma once
// SISO linear models in state space, their exact zero-order-hold discretisation,
// and a sampled trajectory that can be evaluated exactly at any past instant
// (the input being piecewise constant between samples).
#include <Eigen/Core>
#include <cmath>
#include <map>

#include "core/base/ring_deque.hpp"
#include "core/base/time.hpp"

namespace ddmr::core {

struct StateSpace {
  Eigen::MatrixXd A;
  Eigen::VectorXd B;
  Eigen::RowVectorXd C;
  double D = 0.0;
  int order() const { return static_cast<int>(A.rows()); }
};

// exp(M) by scaling and squaring of a Taylor series (small dense matrices). Any Eigen
// matrix: a fixed-size one allocates nothing (the robot's loop-back rebuild steps with it).
template <typename Derived>
typename Derived::PlainObject matrix_exponential(const Eigen::MatrixBase<Derived>& M) {
  using Matrix = typename Derived::PlainObject;
  // Scale so that ||M / 2^s|| <= 0.5, sum the Taylor series to round-off, square back.
  const double norm = M.cwiseAbs().rowwise().sum().maxCoeff();
  int squarings = 0;
  if (norm > 0.5) squarings = static_cast<int>(std::ceil(std::log2(norm / 0.5)));
  const Matrix scaled = M / std::ldexp(1.0, squarings);
  Matrix result = Matrix::Identity(M.rows(), M.cols());
  Matrix term = Matrix::Identity(M.rows(), M.cols());
  for (int k = 1; k < 40; ++k) {
    term = term * scaled / static_cast<double>(k);
    result += term;
    if (term.cwiseAbs().maxCoeff() <= 1e-18 * result.cwiseAbs().maxCoeff()) break;
  }
  for (int i = 0; i < squarings; ++i) result = result * result;
  return result;
}

struct ZohDiscretization {
  Eigen::MatrixXd Phi;    // exp(A dt)
  Eigen::VectorXd Gamma;  // int_0^dt exp(A s) ds B
};
// Exact for an input held constant over dt [s].
ZohDiscretization discretize_zoh(const StateSpace& model, double dt);

// Steady state for a constant input u (A must be invertible).
Eigen::VectorXd steady_state(const StateSpace& model, double u);

// The states of a model driven by a zero-order-held input: one entry per sample
// instant, each holding the state there and the input applied from it on.
// state_at(t) is exact for any t at or after the oldest entry kept; before the first
// sample the model rests at the initial steady state.
class SampledTrajectory {
 public:
  SampledTrajectory(StateSpace model, double initial_input);

  const StateSpace& model() const { return model_; }

  // Advances to sample instant t (>= the previous one) and applies `input` from t on.
  void advance(TimeNs t, double input);

  struct Point {
    Eigen::VectorXd x;
    double input;  // the input in force at that instant
  };
  Point at(TimeNs t) const;
  // The same into `out`, whose vector is reused: no allocation once it has the model's order.
  void at(TimeNs t, Point& out) const;
  double output_at(TimeNs t) const;

  // Forgets entries no query at or after `t` needs.
  void forget_before(TimeNs t);

 private:
  struct Entry {
    TimeNs t;
    Eigen::VectorXd x;
    double input;
  };
  // A discretisation with its output rows, so that output_at needs no temporaries.
  struct Step {
    ZohDiscretization zoh;
    Eigen::RowVectorXd C_Phi;
    double C_Gamma;
  };
  const Step& discretization(TimeNs dt) const;
  const Entry& entry_at_or_before(TimeNs t) const;  // requires t >= the first entry

  StateSpace model_;
  Eigen::VectorXd rest_;        // the state at rest under initial_input_, before any sample
  double initial_input_;
  // Never empty; sorted by t. A ring whose slots keep their vectors: advancing and
  // forgetting allocate nothing once it is at its steady length (the operator's loop).
  RingDeque<Entry> entries_;
  bool started_ = false;
  bool forgotten_ = false;
  mutable std::map<TimeNs, Step> cache_;  // dt -> discretisation (few distinct dt)
};

}  // namespace ddmr::core
