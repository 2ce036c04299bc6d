#pragma once
// One YAML file describes a run. Loading checks every key: unknown keys (with the nearest
// valid name), missing required keys, wrong types and violated rules are ConfigErrors
// naming the key, e.g. "links.tau_up". The only part of the core that knows YAML.
#include <string>
#include <utility>
#include <vector>

#include "core/config/scenario.hpp"

namespace ddmr::core {

// Parse and validate; `source` names the text in messages (usually the file path).
Scenario parse_scenario(const std::string& yaml_text, const std::string& source);
Scenario load_scenario(const std::string& path);  // unreadable file: ConfigError("scenario", ...)

// Overrides one value by its dotted key, e.g. "links.tau_up" = "0.45" or
// "design.k2" = "0.2", with the same type checks as the file; re-validates.
void apply_override(Scenario& scenario, const std::string& key, const std::string& value);
// Several overrides as one change (what repeated --set options make): each value is
// type-checked as it is set, the rules between fields once all are set, so their order
// does not matter.
void apply_overrides(Scenario& scenario, const std::vector<std::pair<std::string, std::string>>& overrides);

// The resolved scenario (every value, defaults included) as YAML that parse_scenario
// accepts and that round-trips to an equal scenario.
std::string to_yaml(const Scenario& scenario);

}  // namespace ddmr::core
