#include "core/control/loopback_rebuild.hpp"

#include <cmath>
#include <stdexcept>

#include "core/math/linear_model.hpp"

namespace ddmr::core {
namespace {

// The ZOH step of the 3-state model over dt: exp([[A dt, B dt], [0, 0]]) = [[Phi, Gamma], [0, 1]],
// fixed size (no allocation).
void zoh(const Eigen::Matrix3d& A, const Eigen::Vector3d& B, double dt, Eigen::Matrix3d& Phi, Eigen::Vector3d& Gamma) {
  Eigen::Matrix4d M = Eigen::Matrix4d::Zero();
  M.topLeftCorner<3, 3>() = A * dt;
  M.topRightCorner<3, 1>() = B * dt;
  const Eigen::Matrix4d E = matrix_exponential(M);
  Phi = E.topLeftCorner<3, 3>();
  Gamma = E.topRightCorner<3, 1>();
}

}  // namespace

LoopbackRebuild::LoopbackRebuild(const HeadingLayerGains& gains, TimeNs delay, TimeNs inner)
    : delay_(delay), inner_(inner) {
  if (inner <= 0 || inner % 2 != 0 || delay < inner) {
    throw std::invalid_argument("loop-back rebuild: needs an even inner period > 0 and a delay of at least one");
  }
  A_ << 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, -gains.lambda02, -gains.lambda12;
  B_ << 0.0, 0.0, gains.lambda02;
  zoh(A_, B_, to_seconds(inner), phi_full_, gamma_full_);
  zoh(A_, B_, to_seconds(inner / 2), phi_half_, gamma_half_);
  // The steps between the cursor (about now - delay) and now, and a few more.
  ring_.assign(static_cast<std::size_t>(delay / inner + 8), 0.0);
}

void LoopbackRebuild::record(TimeNs t, double w2) {
  if (!started_) {
    origin_ = t;
    started_ = true;
  }
  const std::int64_t k = (t - origin_) / inner_;
  const auto size = static_cast<std::int64_t>(ring_.size());
  ring_[static_cast<std::size_t>(k % size)] = w2;
  count_ = k - first_ + 1;
  if (count_ > size) {  // the oldest falls out; the cursor never needs it (see at())
    first_ = k - size + 1;
    count_ = size;
  }
}

double LoopbackRebuild::w2_at(TimeNs t) const {
  const std::int64_t k = (t - origin_) / inner_;
  if (!started_ || k < first_ || k >= first_ + count_) {
    // Cannot happen for a usable sample: the cursor stays within delay of now.
    throw std::logic_error("loop-back rebuild: w2 at t = " + std::to_string(t) + " ns was not recorded");
  }
  return ring_[static_cast<std::size_t>(k % static_cast<std::int64_t>(ring_.size()))];
}

LoopbackRebuild::State LoopbackRebuild::step(const State& z, TimeNs dt, double w2) const {
  if (dt == inner_) return phi_full_ * z + gamma_full_ * w2;
  if (2 * dt == inner_) return phi_half_ * z + gamma_half_ * w2;
  Eigen::Matrix3d Phi;
  Eigen::Vector3d Gamma;
  zoh(A_, B_, to_seconds(dt), Phi, Gamma);
  return Phi * z + Gamma * w2;
}

LoopbackRebuild::State LoopbackRebuild::advance(State z, TimeNs from, TimeNs to) const {
  while (from < to) {
    // The inner step holding `from`, and where it ends.
    const TimeNs step_start = origin_ + ((from - origin_) / inner_) * inner_;
    const TimeNs end = std::min(step_start + inner_, to);
    z = step(z, end - from, w2_at(from));
    from = end;
  }
  return z;
}

DelayedHeading LoopbackRebuild::at(TimeNs now, TimeNs stamp, const HeadingSample& sample) {
  const TimeNs target = now - delay_;
  if (!anchored_ || stamp > anchor_stamp_) {
    anchored_ = true;
    anchor_stamp_ = stamp;
    cursor_ = stamp;
    z_cursor_ = State(sample.phi, sample.phi_rate, sample.phi_acc);
  }
  // Move the cursor to the last grid point at or before the target (it only moves forward),
  // then the rest of the way on a copy.
  const TimeNs grid = origin_ + ((target - origin_) / inner_) * inner_;
  if (grid > cursor_) {
    z_cursor_ = advance(z_cursor_, cursor_, grid);
    cursor_ = grid;
  }
  const State z = advance(z_cursor_, cursor_, target);
  DelayedHeading d;
  d.psi5 = z[0];
  d.psi6 = z[1];
  d.phi_ddot = z[2];
  d.stamp = anchor_stamp_;
  return d;
}

}  // namespace ddmr::core
