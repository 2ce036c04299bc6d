#include "core/nodes/agreement.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/config/run_timing.hpp"
#include "core/design/design.hpp"
#include "core/model/reference_model.hpp"

namespace ddmr::core {

namespace {
// Time to build the node before its first step, when it joins a run in progress.
constexpr TimeNs kJoinMargin = 10'000'000;

TimeNs next_multiple(TimeNs t, TimeNs period) { return (t + period - 1) / period * period; }

void adopt_delays(Scenario& s, const LinkConfig& c) {
  s.links.tau_up = to_seconds(c.tau_up);
  s.links.tau_down = to_seconds(c.tau_down);
}
}  // namespace

LinkConfig announce_links(const Scenario& s, const NetemLinks& links) {
  const RunTiming timing = resolve_timing(s);
  LinkConfig c;
  c.robot_id = s.run.robot_id;
  c.tau_up = links.uplink_hold();
  c.tau_down = links.downlink_hold();
  c.release_lead = timing.release_lead;
  c.sensor_period = timing.sensor;
  c.operator_period = timing.outer;
  c.impairment_up = NetemLinks::describe(s.links.uplink, links.uplink_hold());
  c.impairment_loopback = NetemLinks::describe(s.links.loopback, links.loopback_hold());
  c.impairment_down = NetemLinks::describe(s.links.downlink, links.downlink_hold());
  return c;
}

void adopt_links_as_robot(Scenario& s, const LinkConfig& c) {
  const TimeNs sensor = resolve_timing(s).sensor;
  if (c.sensor_period != sensor) {
    throw ConfigError("rates.sensor", "the netem expects a sensor period of " + std::to_string(c.sensor_period) +
                                          " ns, the robot's is " + std::to_string(sensor) + " ns");
  }
  adopt_delays(s, c);
}

void adopt_links_as_operator(Scenario& s, const LinkConfig& c, bool force) {
  const TimeNs period = resolve_timing(s).outer;
  if (c.operator_period != period) {
    throw ConfigError("rates.operator", "the netem expects an operator period of " +
                                            std::to_string(c.operator_period) + " ns, the operator's is " +
                                            std::to_string(period) + " ns");
  }
  adopt_delays(s, c);
  if (!force) refuse_tau_beyond_tau_max(s, "the netem's", "use --force to engage anyway");
}

std::optional<std::string> link_change(const Scenario& s, const LinkConfig& c) {
  const RunTiming in_use = resolve_timing(s);
  if (c.tau_up == in_use.tau_up && c.tau_down == in_use.tau_down) return std::nullopt;
  return "the netem's link configuration changed during the run: tau_up " + std::to_string(to_seconds(c.tau_up)) +
         " s, tau_down " + std::to_string(to_seconds(c.tau_down)) + " s (new) vs tau_up " +
         std::to_string(s.links.tau_up) + " s, tau_down " + std::to_string(s.links.tau_down) + " s (in use)";
}

DesignAnnouncement announce_design(const Scenario& s) {
  const DesignGains g = derive_gains(s.design);
  DesignAnnouncement d;
  d.robot_id = s.run.robot_id;
  d.chi1 = s.design.chi1;
  d.chi2 = s.design.chi2;
  d.chi3 = s.design.chi3;
  d.k2 = s.design.k2;
  d.lambda02 = g.layer2.lambda02;
  d.lambda12 = g.layer2.lambda12;
  d.rho0 = g.layer2.rho0;
  d.rho1 = g.layer2.rho1;
  d.kappa = g.layer2.kappa;
  d.k1 = g.k1;
  d.tau_max = tau_max(s.design);
  const ReferenceModel model(s.reference_model);
  const auto& num = model.numerator().coefficients();
  const auto& den = model.denominator().coefficients();
  d.model_numerator.assign(num.rbegin(), num.rend());
  d.model_denominator.assign(den.rbegin(), den.rend());
  return d;
}

std::optional<ConfigError> design_mismatch(const Scenario& s, const DesignAnnouncement& d) {
  const DesignGains mine = derive_gains(s.design);
  const struct {
    const char* name;
    double robot, op;
  } fields[] = {{"chi1", s.design.chi1, d.chi1},       {"chi2", s.design.chi2, d.chi2},
                {"chi3", s.design.chi3, d.chi3},       {"k2", s.design.k2, d.k2},
                {"lambda02", mine.layer2.lambda02, d.lambda02}, {"lambda12", mine.layer2.lambda12, d.lambda12},
                {"rho0", mine.layer2.rho0, d.rho0},    {"rho1", mine.layer2.rho1, d.rho1},
                {"kappa", mine.layer2.kappa, d.kappa}, {"k1", mine.k1, d.k1}};
  for (const auto& f : fields) {
    if (std::abs(f.robot - f.op) > 1e-12 * std::max(1.0, std::abs(f.robot))) {
      std::ostringstream msg;
      msg.precision(17);
      msg << "the operator's design differs from the robot's: " << f.name << " = " << f.op << " (operator) vs "
          << f.robot << " (robot); refusing to engage";
      return ConfigError(std::string("design.") + f.name, msg.str());
    }
  }
  return std::nullopt;
}

RobotStart robot_start(const Scenario& s, const LinkConfig& c, TimeNs steady_now) {
  const RunTiming timing = resolve_timing(s);
  if (c.run_epoch < 0) return RobotStart{steady_now + timing.start_delay, 0};
  if (c.run_duration != timing.end) {
    throw ConfigError("duration", "the run in progress lasts " + std::to_string(to_seconds(c.run_duration)) +
                                      " s, this robot's scenario " + std::to_string(s.duration) + " s");
  }
  const TimeNs join = std::max<TimeNs>(timing.sensor, next_multiple(steady_now - c.run_epoch + kJoinMargin, timing.sensor));
  if (join >= timing.end) {
    throw std::runtime_error("the run in progress ends at t = " + std::to_string(s.duration) +
                             " s: nothing left to join");
  }
  return RobotStart{c.run_epoch, join};
}

void check_run_start(const Scenario& s, const RunStart& start) {
  const RunTiming timing = resolve_timing(s);
  if (start.tau_up == timing.tau_up && start.tau_down == timing.tau_down) return;
  throw ConfigError("links", "the robot runs with tau_up " + std::to_string(to_seconds(start.tau_up)) +
                                 " s, tau_down " + std::to_string(to_seconds(start.tau_down)) +
                                 " s, the operator adopted tau_up " + std::to_string(s.links.tau_up) +
                                 " s, tau_down " + std::to_string(s.links.tau_down) + " s: refusing to engage");
}

TimeNs operator_join(const RunStart& start, TimeNs steady_now, TimeNs period) {
  const TimeNs now = steady_now - start.epoch;
  return now > 0 ? next_multiple(now + kJoinMargin, period) : 0;
}

}  // namespace ddmr::core
