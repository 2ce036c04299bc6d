// The scenario's rules: every section's validate(), the cross rules, the real-time rules
// and the tau_max refusal. The YAML side (reading, writing, overrides) is scenario_yaml.cpp.
#include "core/config/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "core/base/config_error.hpp"
#include "core/config/field_text.hpp"
#include "core/control/signals.hpp"

namespace ddmr::core {

using namespace field_text;

// ---------------------------------------------------------------------------
// Rules of the sections defined in scenario.hpp.

void LinkDelays::validate() const {
  for (const auto& [v, name] : {std::pair{tau_up, "tau_up"}, std::pair{tau_down, "tau_down"}}) {
    require(std::isfinite(v) && v >= 0.0, name, "must be a finite delay >= 0 s", v);
    seconds_to_ns(v, name);  // representable on the ns clock
  }
  validate_within("uplink", [&] { uplink.validate(); });
  validate_within("loopback", [&] { loopback.validate(); });
  validate_within("downlink", [&] { downlink.validate(); });
}

void Rates::validate() const {
  const TimeNs inner_ns = period_from_rate(inner, "inner");
  // Layers 1+2 run on the inner grid; every other periodic event must fall on it, or
  // the event times drift against the zero-order-hold intervals.
  for (const auto& [rate, name] :
       {std::pair{sensor, "sensor"}, std::pair{outer, "operator"}, std::pair{record, "record"}}) {
    const TimeNs period = period_from_rate(rate, name);
    require(period % inner_ns == 0, name,
            "must have a period that is a whole multiple of the inner period (" + std::to_string(inner_ns) +
                " ns); its period is " + std::to_string(period) + " ns",
            rate);
  }
  require(plant_substeps >= 1 && plant_substeps <= 1000, "plant_substeps", "must be an integer in [1, 1000]",
          plant_substeps);
}

void OperatingPoint::validate() const {
  require(std::isfinite(linear_velocity), "linear_velocity", "must be a finite number", linear_velocity);
  require(std::isfinite(heading), "heading", "must be a finite number", heading);
}

void StepSchedule::validate() const {
  // Field names start with "[i]" so the owner's prefix gives "commands.heading[i].at".
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const std::string at_field = indexed("", i) + ".at";
    const Step& s = steps[i];
    require(std::isfinite(s.at) && s.at >= 0.0, at_field, "must be a finite time >= 0 s", s.at);
    seconds_to_ns(s.at, at_field.c_str());
    if (i > 0) {
      require(s.at > steps[i - 1].at, at_field,
              "must be strictly increasing (the previous step is at " + show(steps[i - 1].at) + " s)",
              s.at);
    }
    require(std::isfinite(s.value), indexed("", i) + ".value", "must be a finite number", s.value);
  }
}

double StepSchedule::value_at(double t_seconds, double before_first) const {
  // The last step with at <= t: upper_bound finds the first with at > t.
  const auto after = std::upper_bound(steps.begin(), steps.end(), t_seconds,
                                      [](double t, const Step& s) { return t < s.at; });
  return after == steps.begin() ? before_first : std::prev(after)->value;
}

void Disturbances::validate() const {
  require(std::isfinite(heading_history_offset), "heading_history_offset", "must be a finite number",
          heading_history_offset);
  for (std::size_t i = 0; i < torque_pulses.size(); ++i) {
    const TorquePulse& p = torque_pulses[i];
    const std::string item = indexed("torque_pulses", i);
    require(std::isfinite(p.start) && p.start >= 0.0, item + ".start", "must be a finite time >= 0 s", p.start);
    require(std::isfinite(p.duration) && p.duration > 0.0, item + ".duration", "must be a finite time > 0 s",
            p.duration);
    require(std::isfinite(p.left), item + ".left", "must be a finite torque", p.left);
    require(std::isfinite(p.right), item + ".right", "must be a finite torque", p.right);
  }
}

void Noise::validate() const {
  require(std::isfinite(heading_std) && heading_std >= 0.0, "heading_std", "must be a finite number >= 0",
          heading_std);
  require(std::isfinite(heading_rate_std) && heading_rate_std >= 0.0, "heading_rate_std",
          "must be a finite number >= 0", heading_rate_std);
}

void HeadingSensor::validate() const {
  constexpr double kPi = 3.14159265358979323846;
  // An encoder has at least 4 counts a turn; a bias beyond half a turn is another zero.
  require(std::isfinite(resolution) && resolution >= 0.0 && resolution <= kPi / 2.0, "resolution",
          "must be a heading quantum in [0, pi/2] rad (0: exact)", resolution);
  require(std::isfinite(bias) && std::abs(bias) <= kPi, "bias", "must be a finite offset of at most pi rad in magnitude",
          bias);
  require(std::isfinite(rate_bias), "rate_bias", "must be a finite offset [rad/s]", rate_bias);
}

double HeadingSensor::heading(double phi) const {
  // Exact when no error is set: not even the sign of a zero changes.
  const double quantized = resolution > 0.0 ? resolution * std::round(phi / resolution) : phi;
  return bias != 0.0 ? quantized + bias : quantized;
}

double HeadingSensor::heading_rate(double phi_rate) const {
  return rate_bias != 0.0 ? phi_rate + rate_bias : phi_rate;
}

bool PlantError::any() const {
  return std::any_of(relative.begin(), relative.end(), [](double e) { return e != 0.0; });
}

RobotParams PlantError::true_robot(const RobotParams& nominal) const {
  return with_relative_errors(nominal, relative);
}

void PlantError::validate(const RobotParams& nominal) const {
  const auto& fields = robot_param_fields();
  for (std::size_t i = 0; i < fields.size(); ++i) {
    require(std::isfinite(relative[i]), fields[i].name, "must be a finite relative error", relative[i]);
  }
  const RobotParams actual = true_robot(nominal);
  try {
    actual.validate();
  } catch (const ConfigError& e) {
    // The rule is the true parameter's; the field is the error that broke it.
    for (std::size_t i = 0; i < fields.size(); ++i) {
      if (e.field() != fields[i].name) continue;
      throw ConfigError(fields[i].name,
                        "makes the true " + std::string(fields[i].name) + " = robot." + fields[i].name + " * (1 + " +
                            show(relative[i]) + ") = " + show(actual.*fields[i].member) + " " + fields[i].unit +
                            ", which " + e.rule());
    }
    throw;
  }
}

void RunParams::validate() const {
  require(robot_id >= 1, "robot_id", "must be >= 1", robot_id);
  require(domain_id >= 0 && domain_id <= 232, "domain_id", "must be a DDS domain id in [0, 232]", domain_id);
  require(std::isfinite(release_lead) && release_lead >= 0.0 && release_lead <= 1.0, "release_lead",
          "must be a time in [0, 1] s", release_lead);
  require(std::isfinite(discovery_timeout) && discovery_timeout > 0.0 && discovery_timeout <= 600.0,
          "discovery_timeout", "must be a time in (0, 600] s", discovery_timeout);
  require(std::isfinite(start_delay) && start_delay >= 0.0 && start_delay <= 60.0, "start_delay",
          "must be a time in [0, 60] s", start_delay);
}

void validate_for_realtime(const Scenario& s) {
  const double lead = s.run.release_lead;
  const auto hold_rule = [&](double hold, const char* field) {
    require(hold >= lead, field,
            "must be at least run.release_lead = " + show(lead) +
                " s in real time (a sample cannot be delivered before it is sent; the paper's tau_down = 0 "
                "runs in lockstep, or split tau as e.g. tau_up = 0.295, tau_down = 0.005)",
            hold);
  };
  hold_rule(s.links.tau_up, "links.tau_up");
  hold_rule(s.links.tau_down, "links.tau_down");
  const double longest_period = std::max(1.0 / s.rates.sensor, 1.0 / s.rates.outer);
  require(lead >= longest_period, "run.release_lead",
          "must cover a sensor and an operator period (" + show(longest_period) + " s) in real time", lead);
}

void Scenario::validate() const {
  require(!name.empty(), "name", "must not be empty", "\"\"");
  validate_within("robot", [&] { robot.validate(); });
  validate_within("plant_error", [&] { plant_error.validate(robot); });
  validate_within("inner_loop", [&] { inner.validate(); });
  validate_within("design", [&] { design.validate(); });
  validate_within("reference_model", [&] { reference_model.validate(); });
  validate_within("links", [&] { links.validate(); });
  validate_within("rates", [&] { rates.validate(); });
  validate_within("operating_point", [&] { operating_point.validate(); });
  validate_within("commands.linear_velocity", [&] { commands.linear_velocity.validate(); });
  validate_within("commands.heading", [&] { commands.heading.validate(); });
  validate_within("disturbance", [&] { disturbance.validate(); });
  validate_within("noise", [&] { noise.validate(); });
  validate_within("heading_sensor", [&] { heading_sensor.validate(); });
  validate_within("run", [&] { run.validate(); });
  validate_within("safety", [&] { safety.validate(); });
  require(std::isfinite(duration) && duration > 0.0, "duration", "must be a finite time > 0 s", duration);
  const TimeNs inner_ns = period_from_rate(rates.inner, "rates.inner");  // valid: checked above
  require(seconds_to_ns(duration, "duration") >= inner_ns, "duration",
          "must be at least one inner period (" + show(to_seconds(inner_ns)) + " s)", duration);
  require(schemes.inner_loop != InnerLoopScheme::kMidpointPrediction || inner_ns % 2 == 0, "rates.inner",
          "must give an even number of nanoseconds per period for schemes.inner_loop midpoint_prediction (it "
          "evaluates at half a period)",
          rates.inner);
  // The model-based holds move samples through the heading channel in whole and half
  // inner periods, and need the w2 of at least one inner period before the sample is due.
  const bool loop_delay_too_short = seconds_to_ns(links.tau_up + links.tau_down, "links") < inner_ns;
  const std::pair<bool, const char*> model_holds[] = {
      {schemes.loopback_hold == LoopbackHold::kModel, "schemes.loopback_hold"},
      {schemes.uplink_hold == UplinkHold::kModel, "schemes.uplink_hold"}};
  for (const auto& [model, key] : model_holds) {
    if (!model) continue;
    require(!loop_delay_too_short, key,
            "model needs a loop delay tau_up + tau_down of at least one inner period (" + show(to_seconds(inner_ns)) +
                " s)",
            "model");
    require(inner_ns % 2 == 0, "rates.inner",
            std::string("must give an even number of nanoseconds per period for ") + key + " model", rates.inner);
  }
  // A command carries the reference model's state in a fixed capacity.
  const int model_order = ReferenceModel(reference_model).realization().order();
  require(schemes.downlink_hold != DownlinkHold::kModel || model_order <= kMaxCarriedModelOrder,
          "schemes.downlink_hold",
          "model needs a reference model of order at most " + std::to_string(kMaxCarriedModelOrder) +
              " (a command carries its state); reference_model has order " + std::to_string(model_order),
          "model");
  require(schemes.uplink_hold != UplinkHold::kModel || schemes.downlink_hold == DownlinkHold::kModel,
          "schemes.uplink_hold",
          "model needs schemes.downlink_hold model (the operator rebuilds the robot's w2 from the robot's rebuild of "
          "its commands)",
          "model");
  require(!output.empty(), "output", "must not be empty", "\"\"");
  hold_gains(safety, derive_gains(design).layer2);  // the safe mode's heading loop exists for this design

  // Headings and speeds that the robot's sample screen rejects as out of physical range
  // cannot be tracked; finite but absurd values (1e308) also overflow the law. Refused
  // here, so the in-process simulator and the processes never meet them.
  const ScreenParams& screen = safety.screen;
  const auto within = [](double bound, const char* bound_name, const char* unit, const char* what) {
    return [=](double v, const std::string& field) {
      require(std::abs(v) <= bound, field,
              std::string("must be at most safety.screen.") + bound_name + " = " + show(bound) + " " + unit +
                  " in magnitude (the robot's sample screen rejects " + what + " beyond it)",
              v);
    };
  };
  const auto heading_rule = within(screen.max_abs_heading, "max_abs_heading", "rad", "headings");
  const auto speed_rule = within(screen.max_abs_speed_command, "max_abs_speed_command", "m/s", "speed commands");
  heading_rule(operating_point.heading, "operating_point.heading");
  speed_rule(operating_point.linear_velocity, "operating_point.linear_velocity");
  for (std::size_t i = 0; i < commands.heading.steps.size(); ++i) {
    heading_rule(commands.heading.steps[i].value, indexed("commands.heading", i) + ".value");
  }
  for (std::size_t i = 0; i < commands.linear_velocity.steps.size(); ++i) {
    speed_rule(commands.linear_velocity.steps[i].value, indexed("commands.linear_velocity", i) + ".value");
  }
  // The delayed-heading histories start at this heading (stations.cpp, resting_heading).
  require(std::abs(operating_point.heading + disturbance.heading_history_offset) <= screen.max_abs_heading,
          "disturbance.heading_history_offset",
          "must keep operating_point.heading + heading_history_offset at most safety.screen.max_abs_heading = " +
              show(screen.max_abs_heading) + " rad in magnitude (the robot's sample screen rejects headings beyond it)",
          disturbance.heading_history_offset);
  require(std::abs(operating_point.heading + heading_sensor.bias) <= screen.max_abs_heading, "heading_sensor.bias",
          "must keep operating_point.heading + bias at most safety.screen.max_abs_heading = " +
              show(screen.max_abs_heading) + " rad in magnitude (the screens reject sensed headings beyond it)",
          heading_sensor.bias);
}

LoopModel loop_model(const Scenario& s) {
  LoopModel m;
  m.nominal = s.robot;
  m.truth = s.true_robot();
  m.inner = s.inner;
  m.design = s.design;
  m.velocity_command = s.commands.linear_velocity.value_at(s.duration, s.operating_point.linear_velocity);
  return m;
}

void refuse_tau_beyond_tau_max(const Scenario& s, const std::string& whose, const std::string& remedy) {
  const double tau = s.links.total(), bound = tau_max(s.design);
  if (tau < bound) return;
  // Shortest round-trip digits: "0.5 s is not below tau_max = 0.4999999908642113 s" (the
  // paper's design) shows the difference that six digits hid ("0.500000 ... 0.500000").
  throw ConfigError("links", whose + " delay tau = tau_up + tau_down = " + format_double(tau) +
                                 " s is not below tau_max = " + format_double(bound) +
                                 " s: the loop would be unstable (" + remedy + ")");
}


}  // namespace ddmr::core
