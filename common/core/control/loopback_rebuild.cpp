#include "core/control/loopback_rebuild.hpp"

#include <stdexcept>
#include <string>

namespace ddmr::core {

LoopbackRebuild::LoopbackRebuild(const HeadingLayerGains& gains, TimeNs delay, TimeNs inner)
    : channel_(gains, inner), delay_(delay), inner_(inner) {
  if (delay < inner) throw std::invalid_argument("loop-back rebuild: needs a delay of at least one inner period");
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

LoopbackRebuild::State LoopbackRebuild::advance(State z, TimeNs from, TimeNs to) const {
  while (from < to) {
    // The inner step holding `from`, and where it ends.
    const TimeNs step_start = origin_ + ((from - origin_) / inner_) * inner_;
    const TimeNs end = std::min(step_start + inner_, to);
    z = channel_.step(z, end - from, w2_at(from));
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
