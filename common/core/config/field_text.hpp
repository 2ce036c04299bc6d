#pragma once
// How scenario field paths and numbers are written in messages and in YAML: shared by
// the rules (scenario.cpp) and the YAML reader and writer.
#include <charconv>
#include <cmath>
#include <sstream>
#include <string>

#include "core/base/config_error.hpp"

namespace ddmr::core::field_text {

// ---------------------------------------------------------------------------
// Field paths as the user writes them: "links.tau_up", "commands.heading[1].at".

inline std::string join(const std::string& prefix, const std::string& field) {
  if (prefix.empty()) return field;
  return ConfigError(field, "").within(prefix).field();  // the one rule for joining paths
}

inline std::string indexed(const std::string& path, std::size_t i) { return path + "[" + std::to_string(i) + "]"; }

// Shortest text that parses back to exactly the same double (std::to_chars guarantees
// the round trip, and reads better than max_digits10: 0.3, not 0.29999999999999999).
inline std::string format_double(double v) {
  if (std::isnan(v)) return ".nan";
  if (std::isinf(v)) return v > 0 ? ".inf" : "-.inf";
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}

// A number in a message, as require() prints it: 0.0001, not 1e-04.
inline std::string show(double v) {
  std::ostringstream out;
  out.precision(10);
  out << v;
  return out.str();
}

}  // namespace ddmr::core::field_text
