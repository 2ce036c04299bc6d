#include "core/stations.hpp"

namespace ddmr::core {

HeadingSample resting_heading(const Scenario& scenario) {
  return HeadingSample{scenario.operating_point.heading + scenario.disturbance.heading_history_offset, 0.0};
}

CommandSample resting_command(const Scenario& scenario, const DesignGains& gains) {
  // At rest w2 = 0 (no turning), so kappa w2_tilde = rho0 phi_bar.
  CommandSample c;
  c.w1 = scenario.operating_point.linear_velocity;
  c.w2_tilde = gains.layer2.rho0 / gains.layer2.kappa * scenario.operating_point.heading;
  return c;
}

namespace {
TimeNs link_ns(double seconds, const char* field) { return seconds_to_ns(seconds, field); }
}  // namespace

RobotStation::RobotStation(const Scenario& scenario)
    : schemes_(scenario.schemes),
      gains_(derive_gains(scenario.design)),
      model_(scenario.robot),
      controller_(scenario.robot, scenario.inner, gains_.layer2),
      inner_(model_, controller_, scenario.schemes.inner_loop, period_from_rate(scenario.rates.inner, "rates.inner"),
             model_.operating_voltages(scenario.operating_point.linear_velocity)),
      loopback_(link_ns(scenario.links.total(), "links.tau_up"), resting_heading(scenario)),
      downlink_(link_ns(scenario.links.tau_down, "links.tau_down"), resting_command(scenario, gains_)) {}

void RobotStation::receive_heading(TimeNs stamp, const HeadingSample& sample) { loopback_.insert(stamp, sample); }

void RobotStation::receive_command(TimeNs stamp, const CommandSample& command) {
  downlink_.insert(stamp, command);
}

RobotStation::Control RobotStation::control(TimeNs t, const PlantState& measured) {
  const TimeNs at = inner_.evaluation_time(t);
  Control c{};
  c.psi = delayed_heading(loopback_, at, schemes_.heading_hold);
  const HeldCommand command = held_command(downlink_, at, schemes_.command_hold);
  c.w1 = command.w1;
  c.w2_tilde = command.w2_tilde;
  c.w2 = controller_.heading_layer(c.psi, HeadingNoise{}, c.w2_tilde);
  c.voltages = inner_.step(measured, c.w1, c.w2);
  loopback_.forget_before(at);
  downlink_.forget_before(at);
  return c;
}

OperatorStation::OperatorStation(const Scenario& scenario)
    : scenario_(scenario),
      model_(scenario.reference_model),
      resting_r_(scenario.operating_point.heading / model_.dc_gain()),
      outer_(scenario.design, model_, link_ns(scenario.links.total(), "links.tau_up"), resting_r_),
      uplink_(link_ns(scenario.links.tau_up, "links.tau_up"), resting_heading(scenario)),
      period_(period_from_rate(scenario.rates.outer, "rates.operator")) {}

void OperatorStation::receive_heading(TimeNs stamp, const HeadingSample& sample) { uplink_.insert(stamp, sample); }

OuterLayerOutput OperatorStation::tick(TimeNs t) {
  const double seconds = to_seconds(t);
  const double r = scenario_.commands.heading.value_at(seconds, resting_r_);
  const double w1 = scenario_.commands.linear_velocity.value_at(seconds, scenario_.operating_point.linear_velocity);
  const DelayedHeading psi = delayed_heading(uplink_, t, scenario_.schemes.heading_hold);
  uplink_.forget_before(t);
  return outer_.step(t, r, w1, psi);
}

}  // namespace ddmr::core
