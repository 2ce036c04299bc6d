#pragma once
// What the three processes must agree on before and during a run, as pure rules: the
// netem announces the delays (LinkConfig), the operator its design, the robot the run
// (RunStart). Each rule either adopts, or refuses with a ConfigError / a message that
// names both sides' values. The processes call these; tests call them directly.
#include <optional>
#include <string>

#include "core/base/config_error.hpp"
#include "core/config/scenario.hpp"
#include "core/nodes/messages.hpp"
#include "core/nodes/netem_links.hpp"

namespace ddmr::core {

// The netem's announcement for one robot (before the run: version 1, no epoch).
LinkConfig announce_links(const Scenario& scenario, const NetemLinks& links);

// The robot adopts the netem's delays, once the netem expects its sensor period.
void adopt_links_as_robot(Scenario& scenario, const LinkConfig& config);
// The operator adopts them, once the netem expects its period; without `force` it
// refuses a delay tau >= tau_max (the loop would be unstable).
void adopt_links_as_operator(Scenario& scenario, const LinkConfig& config, bool force);

// During the run: a link configuration whose delays differ from the adopted ones (a
// netem restarted with another tau) is refused. The message names both, or nullopt.
std::optional<std::string> link_change(const Scenario& adopted, const LinkConfig& config);

// The operator's design and the robot's check of it: the first field that differs,
// with both values, or nullopt.
DesignAnnouncement announce_design(const Scenario& scenario);
std::optional<ConfigError> design_mismatch(const Scenario& robot, const DesignAnnouncement& op);

// Real time. The robot's start: a run the netem already announced (a robot restarted
// during it) is joined at the next sensor period at least 10 ms ahead; else a new run
// starts run.start_delay from `steady_now`. Throws when the run in progress lasts
// otherwise or is over.
struct RobotStart {
  TimeNs epoch = 0;  // steady clock instant of t = 0
  TimeNs join = 0;   // 0: a new run; else the run time it joins at
};
RobotStart robot_start(const Scenario& adopted, const LinkConfig& config, TimeNs steady_now);

// The operator checks the robot's announced delays against those it adopted from the
// netem (ConfigError "links" when they differ), and joins a run already under way at
// its next tick at least 10 ms ahead (0: from the start).
void check_run_start(const Scenario& adopted, const RunStart& start);
TimeNs operator_join(const RunStart& start, TimeNs steady_now, TimeNs operator_period);

}  // namespace ddmr::core
