#pragma once
// The loop-back heading rebuilt by the robot from its own layer-2 output
// (schemes.loopback_hold: model; docs/holds.md, "Model-based loop-back").
//
// Layer 1 makes the heading channel y2''' + lambda12 y2'' + lambda02 y2' = lambda02 w2,
// and the robot knows every w2 it applied. So from the newest usable loop-back sample
// (phi, phi', phi'' at its stamp s) it can propagate that model exactly to any later
// instant with the recorded w2, instead of extrapolating a polynomial. The error no
// longer grows with the span bridged: a lost sample costs nothing while the model holds
// (exact robot, no disturbance). The sample stays the anchor: every value layer 2 uses
// comes from the looped-back heading, moved forward by the robot's own inputs.
#include <cstdint>
#include <limits>
#include <vector>

#include <Eigen/Core>

#include "core/base/time.hpp"
#include "core/control/heading_channel.hpp"
#include "core/control/signals.hpp"
#include "core/design/design.hpp"

namespace ddmr::core {

class LoopbackRebuild {
 public:
  // delay: the loop-back hold tau [ns] (>= inner); inner: the inner period [ns], the
  // grid on which w2 is held; memory [ns] >= 0: how long after it was due (stamp + delay)
  // a sample can still be moved forward exactly (the record keeps delay + memory of w2).
  // Throws std::invalid_argument otherwise.
  LoopbackRebuild(const HeadingLayerGains& gains, TimeNs delay, TimeNs inner, TimeNs memory);

  // The w2 held over [t, t + inner). Once per inner step, t advancing by `inner`.
  void record(TimeNs t, double w2);

  // phi, phi', phi'' at now - delay, from the sample stamped `stamp` (usable at now:
  // stamp + delay <= now) moved forward with the recorded w2. A sample older than the
  // current anchor is not used (the newest wins); the result's stamp is the anchor's.
  // A sample that arrives more than `memory` after it was due (real time: a stalled
  // loop or release) finds the w2 it needs gone from the record: it is not used while an
  // anchor exists, and is counted; the very first anchor uses it anyway, with the rest
  // value w2 = 0 over the span the record does not hold (a robot that joins a run).
  // No allocation.
  DelayedHeading at(TimeNs now, TimeNs stamp, const HeadingSample& sample);

  // Samples that needed w2 the record did not hold, each counted once.
  std::uint64_t late_samples() const { return late_samples_; }

 private:
  using State = HeadingChannel::State;
  State advance(State z, TimeNs from, TimeNs to) const;  // over the recorded steps
  double w2_at(TimeNs t) const;  // the w2 held at t (a recorded step; 0 before the record)
  bool recorded_from(TimeNs t) const;  // whether the record holds every step from t on
  TimeNs grid_at_or_before(TimeNs t) const;  // the inner grid through the first recorded step

  HeadingChannel channel_;
  TimeNs delay_, inner_;

  // Recorded w2, a ring over the steps [first_, first_ + count_ inner periods).
  std::vector<double> ring_;
  TimeNs origin_ = 0;      // the first recorded step's t (the grid's origin)
  std::int64_t first_ = 0; // step index of the oldest kept
  std::int64_t count_ = 0;
  bool started_ = false;

  // The propagation so far: the anchor's stamp and the state at cursor_ (on the grid).
  bool anchored_ = false;
  TimeNs anchor_stamp_ = 0;
  TimeNs cursor_ = 0;
  State z_cursor_ = State::Zero();
  std::uint64_t late_samples_ = 0;
  TimeNs last_late_stamp_ = std::numeric_limits<TimeNs>::min();
};

}  // namespace ddmr::core
