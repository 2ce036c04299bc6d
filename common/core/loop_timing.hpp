#pragma once
// Real-time loop timing as rttest reports it: after each deadline, how late the loop
// woke up (period error). min / mean / standard deviation / p99 / max and the number
// of missed deadlines (woke when the next deadline had already passed).
#include <cstdint>
#include <vector>

#include "core/time.hpp"

namespace ddmr::core {

class LoopTiming {
 public:
  explicit LoopTiming(TimeNs period);

  // `lateness` = actual wake-up time - deadline [ns] (negative if early).
  void record(TimeNs lateness);

  struct Report {
    TimeNs period = 0;
    std::uint64_t samples = 0;
    std::uint64_t missed = 0;  // lateness >= period
    double min_ns = 0, mean_ns = 0, stddev_ns = 0, p99_ns = 0, max_ns = 0;
  };
  Report report() const;

 private:
  // p99 from a fixed histogram of 1 us bins up to 100 ms, the last bin collecting the
  // rest: memory stays bounded whatever the run length.
  static constexpr TimeNs kBinNs = 1'000;
  static constexpr std::size_t kBins = 100'000;

  TimeNs period_;
  std::uint64_t samples_ = 0, missed_ = 0, early_ = 0;
  double mean_ = 0, m2_ = 0;  // Welford's running mean and sum of squares
  TimeNs min_ = 0, max_ = 0;
  std::vector<std::uint32_t> histogram_;
};

}  // namespace ddmr::core
