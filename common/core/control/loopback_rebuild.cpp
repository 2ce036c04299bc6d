#include "core/control/loopback_rebuild.hpp"

#include <stdexcept>
#include <string>

namespace ddmr::core {

LoopbackRebuild::LoopbackRebuild(const HeadingLayerGains& gains, TimeNs delay, TimeNs inner, TimeNs memory)
    : channel_(gains, inner), delay_(delay), inner_(inner) {
  if (delay < inner) throw std::invalid_argument("loop-back rebuild: needs a delay of at least one inner period");
  if (memory < 0) throw std::invalid_argument("loop-back rebuild: needs a memory >= 0");
  // The steps between the oldest usable stamp (now - delay - memory) and now, and a few more.
  ring_.assign(static_cast<std::size_t>((delay + memory) / inner + 8), 0.0);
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

TimeNs LoopbackRebuild::grid_at_or_before(TimeNs t) const { return origin_ + floor_to_grid(t - origin_, inner_); }

bool LoopbackRebuild::recorded_from(TimeNs t) const {
  return started_ && t >= origin_ && (t - origin_) / inner_ >= first_;
}

double LoopbackRebuild::w2_at(TimeNs t) const {
  if (!recorded_from(t)) return 0.0;  // only a first anchor older than the record (see at())
  const std::int64_t k = (t - origin_) / inner_;
  if (k >= first_ + count_) {
    // Cannot happen: at() moves to now - delay, and delay >= one inner period.
    throw std::logic_error("loop-back rebuild: w2 at t = " + std::to_string(t) + " ns is not recorded yet");
  }
  return ring_[static_cast<std::size_t>(k % static_cast<std::int64_t>(ring_.size()))];
}

LoopbackRebuild::State LoopbackRebuild::advance(State z, TimeNs from, TimeNs to) const {
  while (from < to) {
    // The inner step holding `from`, and where it ends.
    const TimeNs step_start = grid_at_or_before(from);
    const TimeNs end = std::min(step_start + inner_, to);
    z = channel_.step(z, end - from, w2_at(from));
    from = end;
  }
  return z;
}

DelayedHeading LoopbackRebuild::at(TimeNs now, TimeNs stamp, const HeadingSample& sample) {
  const TimeNs target = now - delay_;
  const bool newer = !anchored_ || stamp > anchor_stamp_;
  const bool in_record = recorded_from(stamp);
  if (newer && !in_record && stamp != last_late_stamp_) {  // offered again each step until a newer one
    ++late_samples_;
    last_late_stamp_ = stamp;
  }
  if (newer && (in_record || !anchored_)) {
    anchored_ = true;
    anchor_stamp_ = stamp;
    cursor_ = stamp;
    z_cursor_ = State(sample.phi, sample.phi_rate, sample.phi_acc);
  }
  // Move the cursor to the last grid point at or before the target (it only moves forward),
  // then the rest of the way on a copy.
  const TimeNs grid = grid_at_or_before(target);
  if (grid > cursor_) {
    z_cursor_ = advance(z_cursor_, cursor_, grid);
    cursor_ = grid;
  }
  const State z = advance(z_cursor_, cursor_, target);
  return as_delayed_heading(z, anchor_stamp_);
}

}  // namespace ddmr::core
