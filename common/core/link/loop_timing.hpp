#pragma once
// Latency statistics for the real-time processes, and the loop timing built on them.
//
// LatencyStats: min, max and mean are exact, the standard deviation is Welford's; the
// p99 comes from a fixed histogram of 1 us bins over [0, 100 ms) plus an overflow bin
// (800 kB, allocated on the first sample, whatever the run length), so it is exact to
// 1 us, rounded down and clamped to [min, max]; a p99 in the overflow bin is the max.
// Negative values count in the first bin. The netem uses it for release errors (actual
// minus scheduled release), the loops for their period error.
#include <cstdint>
#include <vector>

#include "core/base/time.hpp"

namespace ddmr::core {

class LatencyStats {
 public:
  // Allocates the histogram now rather than at the first add(): a real-time loop's
  // first cycle then neither allocates nor faults in its 800 kB.
  void prepare();
  void add(TimeNs value);  // [ns]
  std::uint64_t count() const { return count_; }
  TimeNs min() const { return count_ > 0 ? min_ : 0; }  // [ns], 0 before the first
  TimeNs max() const { return count_ > 0 ? max_ : 0; }  // [ns], 0 before the first
  double mean() const { return mean_; }                 // [ns], 0 before the first
  double stddev() const;                                // [ns], sample standard deviation
  TimeNs p99() const;                                   // [ns], 0 before the first

  static constexpr TimeNs kBinWidth = 1'000;     // [ns] 1 us
  static constexpr std::size_t kBins = 100'000;  // up to 100 ms, + 1 overflow bin

 private:
  std::vector<std::uint64_t> bins_;
  std::uint64_t count_ = 0;
  TimeNs min_ = 0, max_ = 0;
  double mean_ = 0.0, m2_ = 0.0;  // Welford's running mean and sum of squared deviations
};

// rttest's report: after each deadline, how late the loop woke up (period error), and
// how many deadlines it missed (woke when the next one had already passed).
class LoopTiming {
 public:
  explicit LoopTiming(TimeNs period);  // prepared (LatencyStats::prepare): used in real time only

  // `lateness` = actual wake-up time - deadline [ns] (negative if early). True if the
  // deadline was missed: the next one has passed too, so the loop will not sleep.
  bool record(TimeNs lateness);

  struct Report {
    TimeNs period = 0;
    std::uint64_t samples = 0;
    std::uint64_t missed = 0;  // lateness >= period
    double min_ns = 0, mean_ns = 0, stddev_ns = 0, p99_ns = 0, max_ns = 0;
  };
  Report report() const;

 private:
  TimeNs period_;
  std::uint64_t missed_ = 0;
  LatencyStats lateness_;
};

// Whether a real-time loop has fallen behind for good: at every wake-up for `limit` it
// found its deadline already past, so it never slept. A SCHED_FIFO process in that state
// owns its core (the kernel leaves the rest of the host 5 % of it), which is why the
// nodes then go back to the normal scheduler (app::leave_fifo).
class SustainedOverrun {
 public:
  explicit SustainedOverrun(TimeNs limit);  // [ns] > 0, else std::invalid_argument

  // At each wake-up: the time, and whether the loop is behind. True once, at the first
  // wake-up `limit` or more after the start of an unbroken run of behind ones.
  bool update(TimeNs now, bool behind);
  bool tripped() const { return tripped_; }

 private:
  TimeNs limit_;
  bool behind_ = false;
  TimeNs behind_since_ = 0;
  bool tripped_ = false;
};

}  // namespace ddmr::core
