#pragma once
// Time in the core is an integer count of nanoseconds. Integer stamps make the
// delay rule "a sample is usable from stamp + tau on" exact: with doubles,
// 0.7 + 0.3 < 1.0 can flip the boundary by one sample.
#include <cstdint>

namespace ddmr::core {

using TimeNs = std::int64_t;  // [ns] on the run's clock (simulated or steady)

constexpr TimeNs kNsPerSecond = 1'000'000'000;

constexpr double to_seconds(TimeNs t) { return static_cast<double>(t) * 1e-9; }

// The point of the grid k * period (period > 0) at or before t. Integer division rounds
// towards zero, which for t < 0 would give the point after t.
constexpr TimeNs floor_to_grid(TimeNs t, TimeNs period) {
  const TimeNs g = t / period * period;
  return g > t ? g - period : g;
}

// Nearest whole nanosecond; throws ConfigError(field) if `seconds` is not finite or
// does not fit in TimeNs.
TimeNs seconds_to_ns(double seconds, const char* field);

// The period of a rate [Hz] in ns; throws ConfigError(field) unless the rate is
// positive and its period is a whole number of nanoseconds.
TimeNs period_from_rate(double rate_hz, const char* field);

}  // namespace ddmr::core
