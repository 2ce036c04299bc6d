#pragma once
// Lockstep time (architecture.md, "Time"): simulated time advances by promises, not by
// a clock. Every writer of samples publishes end-of-step markers that promise "every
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

}  // namespace ddmr::core
