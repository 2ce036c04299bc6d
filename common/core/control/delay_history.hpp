#pragma once
// The consumer side of the constant-delay links (docs/theory.md §5): timestamped
// samples, each usable from stamp + delay on and never before; before the first
// usable sample the history answers with a defined value (the operating point).
// Samples may arrive out of order (they are kept sorted by stamp); a second sample
// with a stamp already held is a duplicate and is ignored.
#include <algorithm>
#include <cstddef>
#include <stdexcept>
#include <utility>

#include "core/base/ring_deque.hpp"
#include "core/base/time.hpp"

namespace ddmr::core {

template <typename Payload>
class DelayHistory {
 public:
  struct Entry {
    TimeNs stamp;  // [ns] when the sample was taken at its source
    Payload payload;
  };

  DelayHistory(TimeNs delay, Payload before_first) : delay_(delay), before_first_(std::move(before_first)) {
    if (delay < 0) throw std::invalid_argument("DelayHistory: delay must be >= 0");
  }

  TimeNs delay() const { return delay_; }
  std::size_t size() const { return entries_.size(); }
  const Payload& before_first() const { return before_first_; }

  // Returns false (and keeps the held one) for a duplicate stamp.
  bool insert(TimeNs stamp, Payload payload) {
    std::size_t pos = entries_.size();
    while (pos > 0 && entries_[pos - 1].stamp > stamp) --pos;  // usually already at the end
    if (pos > 0 && entries_[pos - 1].stamp == stamp) return false;
    entries_.insert(pos, Entry{stamp, std::move(payload)});
    return true;
  }

  // The latest sample with stamp + delay <= now, or nullptr before the first one; with
  // `previous`, also the one before it (for finite differences), or nullptr.
  const Entry* latest_usable(TimeNs now, const Entry** previous = nullptr) const {
    const std::size_t n = count_usable(now);
    if (previous != nullptr) *previous = n > 1 ? &entries_[n - 2] : nullptr;
    return n > 0 ? &entries_[n - 1] : nullptr;
  }

  // The usable sample `back` places before the latest one (0: the latest), or nullptr.
  const Entry* usable(TimeNs now, std::size_t back) const {
    const std::size_t n = count_usable(now);
    return back < n ? &entries_[n - 1 - back] : nullptr;
  }

  // Drops samples older than the latest usable one at `now` and `keep` before it:
  // a consumer whose queries never go back in time needs nothing older. O(1) amortised.
  void forget_before(TimeNs now, std::size_t keep = 1) {
    while (entries_.size() > keep + 1 && entries_[keep + 1].stamp <= now - delay_) {
      entries_.pop_front();
      if (hint_ > 0) --hint_;
    }
  }

 private:
  // How many entries have stamp <= now - delay. Entries are sorted by stamp, and a long
  // delay holds many not-yet-usable ones (in process: every sample of the last tau). The
  // count is unique, so where the search starts changes nothing but its cost: from the
  // previous answer (the robot asks three times per inner step for nearly the same time),
  // a step or two; a binary search over a deque costs ten times more.
  std::size_t count_usable(TimeNs now) const {
    const TimeNs newest_usable_stamp = now - delay_;
    const std::size_t size = entries_.size();
    std::size_t n = std::min(hint_, size);
    for (int step = 0; step < kHintSteps; ++step) {
      if (n < size && entries_[n].stamp <= newest_usable_stamp) {
        ++n;
      } else if (n > 0 && entries_[n - 1].stamp > newest_usable_stamp) {
        --n;
      } else {
        return hint_ = n;
      }
    }
    return hint_ = entries_.partition_point([&](const Entry& e) { return e.stamp <= newest_usable_stamp; });
  }
  static constexpr int kHintSteps = 4;
  TimeNs delay_;
  Payload before_first_;
  RingDeque<Entry> entries_;  // a loop's history allocates nothing once at its steady length
  mutable std::size_t hint_ = 0;  // the last count_usable(), shifted with pop_front
};

// How a consumer fills the time between samples. Zero to second order use what a sample
// carries (value, rate, and for headings phi'' from the two latest samples' rates);
// fourth order needs samples that carry one derivative more (a heading's phi'', a
// command's w2_tilde''' and w2_tilde''''), see signals.hpp.
enum class HoldOrder { kZero = 0, kFirst = 1, kSecond = 2, kFourth = 4 };

struct Extrapolated {
  double value;
  double rate;
};

// Fourth order: the Taylor polynomial value + rate a + acc a^2/2 + jerk a^3/6 + snap a^4/24
// at age a [s], and its rate.
constexpr Extrapolated extrapolate_fourth(double value, double rate, double acc, double jerk, double snap,
                                          double a) {
  return {value + a * (rate + a * (acc / 2.0 + a * (jerk / 6.0 + a * snap / 24.0))),
          rate + a * (acc + a * (jerk / 2.0 + a * snap / 6.0))};
}

// value + rate*age (+ acc*age^2/2 at second order); rate + acc*age at second order.
// age [s] >= 0 is the time since the sample's stamp, minus nothing: the caller passes
// (now - delay) - stamp.
constexpr Extrapolated extrapolate(double value, double rate, double acceleration, double age,
                                   HoldOrder order) {
  switch (order) {
    case HoldOrder::kZero:
      return {value, rate};
    case HoldOrder::kFirst:
      return {value + rate * age, rate};
    case HoldOrder::kSecond:
    case HoldOrder::kFourth:  // extrapolate_fourth, with what the sample carries
      break;
  }
  return {value + rate * age + 0.5 * acceleration * age * age, rate + acceleration * age};
}

}  // namespace ddmr::core
