#include "core/link/loop_timing.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace ddmr::core {

void LatencyStats::prepare() {
  if (bins_.empty()) bins_.assign(kBins + 1, 0);
}

void LatencyStats::add(TimeNs value) {
  // Allocated on first use unless prepared: lockstep runs and the simulator never report latencies.
  prepare();
  if (count_ == 0) {
    min_ = max_ = value;
  } else {
    min_ = std::min(min_, value);
    max_ = std::max(max_, value);
  }
  ++count_;
  const double x = static_cast<double>(value);
  const double delta = x - mean_;
  mean_ += delta / static_cast<double>(count_);
  m2_ += delta * (x - mean_);
  const TimeNs bin = std::clamp<TimeNs>(value / kBinWidth, 0, static_cast<TimeNs>(kBins));
  ++bins_[static_cast<std::size_t>(bin)];
}

double LatencyStats::stddev() const {
  return count_ > 1 ? std::sqrt(m2_ / static_cast<double>(count_ - 1)) : 0.0;
}

TimeNs LatencyStats::p99() const {
  if (count_ == 0) return 0;
  const std::uint64_t rank = (99 * count_ + 99) / 100;  // ceil(0.99 n), 1-based
  std::uint64_t below = 0;
  for (std::size_t i = 0; i < kBins; ++i) {
    below += bins_[i];
    if (below >= rank) return std::clamp(static_cast<TimeNs>(i) * kBinWidth, min_, max_);
  }
  return max_;  // in the overflow bin
}

LoopTiming::LoopTiming(TimeNs period) : period_(period) {
  if (period <= 0) throw std::invalid_argument("LoopTiming: period must be > 0");
  lateness_.prepare();
}

bool LoopTiming::record(TimeNs lateness) {
  const bool missed = lateness >= period_;
  if (missed) ++missed_;
  lateness_.add(lateness);
  return missed;
}

LoopTiming::Report LoopTiming::report() const {
  Report r;
  r.period = period_;
  r.samples = lateness_.count();
  r.missed = missed_;
  r.min_ns = static_cast<double>(lateness_.min());
  r.max_ns = static_cast<double>(lateness_.max());
  r.mean_ns = lateness_.mean();
  r.stddev_ns = lateness_.stddev();
  r.p99_ns = static_cast<double>(lateness_.p99());
  return r;
}

SustainedOverrun::SustainedOverrun(TimeNs limit) : limit_(limit) {
  if (limit <= 0) throw std::invalid_argument("SustainedOverrun: limit must be > 0");
}

bool SustainedOverrun::update(TimeNs now, bool behind) {
  if (!behind) {
    behind_ = false;
    return false;
  }
  if (!behind_) {
    behind_ = true;
    behind_since_ = now;
  }
  if (tripped_ || now - behind_since_ < limit_) return false;
  tripped_ = true;
  return true;
}

}  // namespace ddmr::core
