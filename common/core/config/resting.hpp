#pragma once
// A system resting at the scenario's operating point: what every history holds before
// its first sample, and the references before the first commanded step.
#include "core/config/scenario.hpp"
#include "core/control/signals.hpp"
#include "core/design/design.hpp"
#include "core/model/reference_model.hpp"

namespace ddmr::core {

// The states, samples and commands of a system resting at the operating point.
HeadingSample resting_heading(const Scenario& scenario);
// The orientation command r that holds the reference model at the operating heading.
double resting_reference(const Scenario& scenario, const ReferenceModel& model);
CommandSample resting_command(const Scenario& scenario, const DesignGains& gains);

}  // namespace ddmr::core
