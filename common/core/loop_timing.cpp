#include "core/loop_timing.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace ddmr::core {

LoopTiming::LoopTiming(TimeNs period) : period_(period), histogram_(kBins + 1, 0) {
  if (period <= 0) throw std::invalid_argument("LoopTiming: period must be > 0");
}

void LoopTiming::record(TimeNs lateness) {
  if (samples_ == 0) {
    min_ = max_ = lateness;
  } else {
    min_ = std::min(min_, lateness);
    max_ = std::max(max_, lateness);
  }
  ++samples_;
  const double x = static_cast<double>(lateness);
  const double delta = x - mean_;
  mean_ += delta / static_cast<double>(samples_);
  m2_ += delta * (x - mean_);
  if (lateness >= period_) ++missed_;
  if (lateness < 0) {
    ++early_;
  } else {
    const auto bin = static_cast<std::size_t>(lateness / kBinNs);
    ++histogram_[std::min(bin, kBins)];
  }
}

LoopTiming::Report LoopTiming::report() const {
  Report r;
  r.period = period_;
  r.samples = samples_;
  r.missed = missed_;
  if (samples_ == 0) return r;
  r.min_ns = static_cast<double>(min_);
  r.max_ns = static_cast<double>(max_);
  r.mean_ns = mean_;
  r.stddev_ns = samples_ > 1 ? std::sqrt(m2_ / static_cast<double>(samples_ - 1)) : 0.0;
  // The smallest lateness below which 99 % of the samples fall, to the bin's upper edge.
  const auto target = static_cast<std::uint64_t>(std::ceil(0.99 * static_cast<double>(samples_)));
  std::uint64_t seen = early_;
  if (seen >= target) {
    r.p99_ns = 0.0;
  } else {
    for (std::size_t b = 0; b <= kBins; ++b) {
      seen += histogram_[b];
      if (seen >= target) {
        // The overflow bin has no upper edge: the maximum bounds it.
        r.p99_ns = b == kBins ? r.max_ns
                              : std::min(static_cast<double>((static_cast<TimeNs>(b) + 1) * kBinNs), r.max_ns);
        break;
      }
    }
  }
  return r;
}

}  // namespace ddmr::core
