#include "core/base/config_error.hpp"

namespace ddmr::core {

ConfigError::ConfigError(std::string field, std::string rule)
    : std::runtime_error(field.empty() ? rule : field + ": " + rule), field_(std::move(field)), rule_(std::move(rule)) {}

ConfigError ConfigError::within(const std::string& prefix) const {
  if (field_.empty()) return ConfigError(prefix, rule_);
  if (field_.front() == '[') return ConfigError(prefix + field_, rule_);  // "heading[1]", not "heading.[1]"
  return ConfigError(prefix + "." + field_, rule_);
}

}  // namespace ddmr::core
