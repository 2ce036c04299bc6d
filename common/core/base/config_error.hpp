#pragma once
// Errors of the configuration phase. Every violated rule names the field (as the
// user wrote it, e.g. "design.chi3") and the rule, so a bad scenario is fixed in one go.
#include <sstream>
#include <stdexcept>
#include <string>

namespace ddmr::core {

class ConfigError : public std::runtime_error {
 public:
  ConfigError(std::string field, std::string rule);
  const std::string& field() const { return field_; }
  const std::string& rule() const { return rule_; }
  // The same error with `prefix.` in front of the field, for nested structs. An empty
  // field stands for the struct as a whole (it becomes `prefix`); a list index
  // "[1].at" joins without the dot.
  ConfigError within(const std::string& prefix) const;

 private:
  std::string field_;
  std::string rule_;
};

// Throws ConfigError(field, rule + " (got value)") unless `ok`.
template <typename T>
void require(bool ok, const std::string& field, const std::string& rule, const T& value) {
  if (ok) return;
  std::ostringstream got;
  got.precision(10);
  got << rule << " (got " << value << ")";
  throw ConfigError(field, got.str());
}

// Re-throws a ConfigError from `fn` with `prefix.` in front of its field.
template <typename Fn>
void validate_within(const std::string& prefix, Fn&& fn) {
  try {
    fn();
  } catch (const ConfigError& e) {
    throw e.within(prefix);
  }
}

}  // namespace ddmr::core
