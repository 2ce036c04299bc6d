#include "core/math/linear_model.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <iterator>
#include <stdexcept>

namespace ddmr::core {

ZohDiscretization discretize_zoh(const StateSpace& model, double dt) {
  // exp([[A, B], [0, 0]] dt) = [[Phi, Gamma], [0, 1]]: exact for a held input.
  const Eigen::Index n = model.A.rows();
  Eigen::MatrixXd augmented = Eigen::MatrixXd::Zero(n + 1, n + 1);
  augmented.topLeftCorner(n, n) = model.A * dt;
  augmented.topRightCorner(n, 1) = model.B * dt;
  const Eigen::MatrixXd e = matrix_exponential(augmented);
  return ZohDiscretization{e.topLeftCorner(n, n), e.topRightCorner(n, 1)};
}

Eigen::VectorXd steady_state(const StateSpace& model, double u) {
  Eigen::FullPivLU<Eigen::MatrixXd> lu(model.A);
  if (!lu.isInvertible()) throw std::invalid_argument("steady_state: A is singular (model has a pole at 0)");
  return -lu.solve(model.B * u);
}

SampledTrajectory::SampledTrajectory(StateSpace model, double initial_input)
    : model_(std::move(model)), rest_(steady_state(model_, initial_input)), initial_input_(initial_input) {
  entries_.push_back(Entry{0, rest_, initial_input});
}

void SampledTrajectory::advance(TimeNs t, double input) {
  if (!started_) {
    // The rest state holds for all time before the first sample.
    entries_.back().t = t;
    entries_.back().input = input;
    started_ = true;
    return;
  }
  if (t < entries_.back().t) throw std::invalid_argument("SampledTrajectory::advance: time went backwards");
  if (t == entries_.back().t) {
    entries_.back().input = input;
    return;
  }
  Entry& next = entries_.push_back_slot();  // first: it may move the entries
  const Entry& last = entries_[entries_.size() - 2];
  const ZohDiscretization& d = discretization(t - last.t).zoh;
  // Phi x + Gamma u into the slot's own vector (the same sums, in the same order, as
  // evaluating the expression into a new vector).
  next.x.noalias() = d.Phi * last.x;
  next.x += d.Gamma * last.input;
  next.t = t;
  next.input = input;
}

const SampledTrajectory::Entry& SampledTrajectory::entry_at_or_before(TimeNs t) const {
  if (entries_.back().t <= t) return entries_.back();  // the common case: after the latest sample
  const std::size_t after = entries_.partition_point([t](const Entry& e) { return e.t <= t; });
  return entries_[after - 1];
}

SampledTrajectory::Point SampledTrajectory::at(TimeNs t) const {
  Point p;
  at(t, p);
  return p;
}

void SampledTrajectory::at(TimeNs t, Point& out) const {
  if (!started_ || t < entries_.front().t) {
    if (forgotten_) throw std::logic_error("SampledTrajectory::at: queried before the entries it kept");
    out.x = rest_;
    out.input = initial_input_;
    return;
  }
  const Entry& e = entry_at_or_before(t);
  out.input = e.input;
  if (e.t == t) {
    out.x = e.x;
    return;
  }
  const ZohDiscretization& d = discretization(t - e.t).zoh;
  out.x.noalias() = d.Phi * e.x;
  out.x += d.Gamma * e.input;
}

double SampledTrajectory::output_at(TimeNs t) const {
  if (!started_ || t < entries_.front().t) {
    if (forgotten_) throw std::logic_error("SampledTrajectory::output_at: queried before the entries it kept");
    return model_.C.dot(rest_) + model_.D * initial_input_;
  }
  const Entry& e = entry_at_or_before(t);
  if (e.t == t) return model_.C.dot(e.x) + model_.D * e.input;
  const Step& d = discretization(t - e.t);
  return d.C_Phi.dot(e.x) + (d.C_Gamma + model_.D) * e.input;
}

void SampledTrajectory::forget_before(TimeNs t) {
  while (entries_.size() > 1 && entries_[1].t <= t) {
    entries_.pop_front();
    forgotten_ = true;
  }
}

const SampledTrajectory::Step& SampledTrajectory::discretization(TimeNs dt) const {
  auto it = cache_.find(dt);
  if (it == cache_.end()) {
    if (cache_.size() > 64) cache_.clear();  // bounded: irregular gaps must not grow memory
    ZohDiscretization zoh = discretize_zoh(model_, to_seconds(dt));
    Eigen::RowVectorXd c_phi = model_.C * zoh.Phi;
    const double c_gamma = model_.C.dot(zoh.Gamma);
    it = cache_.emplace(dt, Step{std::move(zoh), std::move(c_phi), c_gamma}).first;
  }
  return it->second;
}

}  // namespace ddmr::core
