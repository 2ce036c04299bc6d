#pragma once
// The scenario's YAML schema: one field table per section of scenario.hpp, built from
// the field engine in yaml_fields.hpp. A new section is a new table plus one
// `section(...)` line in the Scenario table.
//
// Internal to common/core/config (it exposes yaml-cpp through yaml_fields.hpp): include it
// only from config/*.cpp (tests/core_layering_check.cmake checks it).
#include "core/config/scenario.hpp"
#include "core/config/yaml_fields.hpp"

namespace ddmr::core {

// The whole file: every section, with its keys, defaults and the cross-key rules
// that only the YAML keys can see (e.g. reference_model.gain only with time_constants).
const yaml_fields::Table<Scenario>& scenario_table();

}  // namespace ddmr::core
