#include "core/config/resting.hpp"

namespace ddmr::core {

HeadingSample resting_heading(const Scenario& scenario) {
  return HeadingSample{scenario.operating_point.heading + scenario.disturbance.heading_history_offset, 0.0};
}

double resting_reference(const Scenario& scenario, const ReferenceModel& model) {
  return scenario.operating_point.heading / model.dc_gain();
}

CommandSample resting_command(const Scenario& scenario, const DesignGains& gains) {
  // At rest w2 = 0 (no turning), so kappa w2_tilde = rho0 phi_bar.
  CommandSample c;
  c.w1 = scenario.operating_point.linear_velocity;
  c.w2_tilde = gains.layer2.rho0 / gains.layer2.kappa * scenario.operating_point.heading;
  return c;
}

}  // namespace ddmr::core
