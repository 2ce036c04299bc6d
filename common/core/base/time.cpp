#include "core/base/time.hpp"

#include <cmath>
#include <limits>
#include <sstream>

#include "core/base/config_error.hpp"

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
  // Whole up to round-off: the whole period must give back the rate as written. (A
  // looser test rounded 10000.5 Hz to 99995 ns, and the error then fell on the sensor
  // rate, whose period was no multiple of it.)
  if (!(whole >= 1.0 && std::abs(1e9 / whole - rate_hz) <= 1e-12 * rate_hz)) {
    std::ostringstream rule;
    rule.precision(12);
    rule << "must have a period of a whole number of nanoseconds (1e9 / " << rate_hz << " Hz = " << period_ns
         << " ns)";
    throw ConfigError(field, rule.str());
  }
  return static_cast<TimeNs>(whole);
}

}  // namespace ddmr::core
