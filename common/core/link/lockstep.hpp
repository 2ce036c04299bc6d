#pragma once
// Lockstep time: simulated time advances by promises, not by a clock. Every writer of samples publishes end-of-step markers that promise "every
// sample I will ever write with a time <= `time` has been written, `sent` in all". A
// consumer may advance to t once it holds a promise covering t and has received all
// `sent` samples. Emulated loss never deadlocks: netem promises over what it dropped.
// Determinism follows: consumers gate samples by stamp, so the moment of arrival is
// irrelevant once the promise is met.
#include <cstdint>
#include <limits>
#include <string>

#include "core/base/time.hpp"

namespace ddmr::core {

struct StepPromise {
  TimeNs time = std::numeric_limits<TimeNs>::min();  // [ns] covered up to and including
  std::uint64_t sent = 0;                            // samples written in all so far
  bool final = false;                                // the writer is done: covers all time
};

// What a consumer knows of one upstream writer.
class Upstream {
 public:
  // Markers from one writer arrive in order (reliable); a stale one changes nothing.
  void on_promise(const StepPromise& p) {
    if (p.time > promise_.time || p.final) promise_ = p;
  }
  void on_samples(std::uint64_t n) { received_ += n; }

  // True when every sample with time <= t is in hand.
  bool covers(TimeNs t) const { return (promise_.final || promise_.time >= t) && received_ >= promise_.sent; }
  bool finished() const { return promise_.final && received_ >= promise_.sent; }
  const StepPromise& promise() const { return promise_; }
  std::uint64_t received() const { return received_; }

 private:
  StepPromise promise_;
  std::uint64_t received_ = 0;
};

// What a consumer has of an upstream, for a stall message: "no marker, 0 of 0 samples",
// "a marker up to t = 0.805 s, 805 of its 805 promised samples", or "its final marker, ...".
inline std::string describe(const Upstream& u) {
  const StepPromise& p = u.promise();
  const std::string marker = p.final ? "its final marker"
                             : p.time == std::numeric_limits<TimeNs>::min()
                                 ? "no marker"
                                 : "a marker up to t = " + std::to_string(to_seconds(p.time)) + " s";
  return marker + ", " + std::to_string(u.received()) + " of its " + std::to_string(p.sent) + " promised samples";
}


// A node that steps periodically: the robot (each sensor period: a heading sample, then
// the period's inner steps) and the operator (each tick: a command). The same node runs
// on the steady clock (app/clock_driver.hpp) or in lockstep (LockstepStepper below, in
// the processes and in the in-process simulator alike).
class PeriodicNode {
 public:
  virtual ~PeriodicNode() = default;
  virtual TimeNs period() const = 0;
  virtual TimeNs first_step() const = 0;  // 0, or the instant a restarted node joins at
  virtual TimeNs end() const = 0;
  // The step at t in two halves: what needs no input of t (the robot's heading sample),
  // then, once the inputs of t are in hand, the rest.
  virtual void begin_step(TimeNs t) = 0;
  virtual bool inputs_cover(TimeNs t) const = 0;  // lockstep only
  virtual void end_step(TimeNs t) = 0;
  // What the samples written so far promise (the robot's after begin_step, the
  // operator's after end_step), and how it is sent.
  virtual StepPromise promise() const = 0;
  virtual void send_marker(const StepPromise& promise) = 0;
};

// Runs a PeriodicNode in lockstep, as far as its inputs allow. Markers cost a write
// each: one goes out every kMarkerInterval of simulated time, the final one at once,
// and the pending one before the node waits, so that nobody ever waits on a promise
// that was made but not sent.
class LockstepStepper {
 public:
  static constexpr TimeNs kMarkerInterval = 50'000'000;  // [ns] simulated

  explicit LockstepStepper(PeriodicNode& node) : node_(node), next_(node.first_step()) {}

  // Steps until the inputs of the next step are missing or the run is over; true once over.
  bool advance() {
    while (next_ < node_.end()) {
      if (!begun_) {
        node_.begin_step(next_);
        pace();
        begun_ = true;
      }
      if (!node_.inputs_cover(next_)) return false;
      node_.end_step(next_);
      pace();
      next_ += node_.period();
      begun_ = false;
    }
    return true;
  }
  bool ready() const { return next_ >= node_.end() || node_.inputs_cover(next_); }
  // The node is about to wait for its inputs.
  void before_wait() {
    const StepPromise p = node_.promise();
    if (p.time > last_marker_) send(p);
    ++waits_;
  }
  TimeNs next_step() const { return next_; }
  std::uint64_t waits() const { return waits_; }

 private:
  void pace() {
    const StepPromise p = node_.promise();
    if (p.final || p.time >= last_marker_ + kMarkerInterval) send(p);
  }
  void send(const StepPromise& p) {
    node_.send_marker(p);
    last_marker_ = p.time;
  }

  PeriodicNode& node_;
  TimeNs next_;
  bool begun_ = false;
  TimeNs last_marker_ = std::numeric_limits<TimeNs>::min() / 2;
  std::uint64_t waits_ = 0;
};

}  // namespace ddmr::core
