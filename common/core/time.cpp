#include "core/time.hpp"

#include <cmath>
#include <limits>

#include "core/config_error.hpp"

namespace ddmr::core {

TimeNs seconds_to_ns(double seconds, const char* field) {
  require(std::isfinite(seconds), field, "must be a finite number of seconds", seconds);
  const double ns = std::round(seconds * 1e9);
  require(std::abs(ns) < 9.0e18, field, "is too large to represent in nanoseconds", seconds);
  return static_cast<TimeNs>(ns);
}

TimeNs period_from_rate(double rate_hz, const char* field) {
  require(std::isfinite(rate_hz) && rate_hz > 0.0, field, "must be a positive rate in Hz", rate_hz);
  const double period_ns = 1e9 / rate_hz;
  const double whole = std::round(period_ns);
  require(whole >= 1.0 && std::abs(period_ns - whole) < 1e-3, field,
          "must have a period of a whole number of nanoseconds", rate_hz);
  return static_cast<TimeNs>(whole);
}

}  // namespace ddmr::core
