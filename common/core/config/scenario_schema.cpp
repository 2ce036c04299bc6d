#include "core/config/scenario_schema.hpp"

#include <string>
#include <vector>

#include "core/base/config_error.hpp"
#include "core/config/field_text.hpp"

namespace ddmr::core {

using namespace yaml_fields;
using field_text::join;

namespace {

// The robot's keys and the plant error's are the same names (robot_param_fields()).
const Table<RobotParams>& robot_table() {
  static const Table<RobotParams> t = [] {
    Table<RobotParams> fields;
    for (const RobotParamField& f : robot_param_fields()) fields.push_back(number(f.name, f.member));
    return fields;
  }();
  return t;
}

const Table<PlantError>& plant_error_table() {
  static const Table<PlantError> t = [] {
    Table<PlantError> fields;
    for (std::size_t i = 0; i < kRobotParamCount; ++i) {
      fields.push_back({robot_param_fields()[i].name, Need::kOptional,
                        [i](const YAML::Node& n, const std::string& path, PlantError& e) {
                          e.relative[i] = read_number(n, path);
                        },
                        [i](YAML::Emitter& e, const PlantError& p) { emit_number(e, p.relative[i]); },
                        {}});
    }
    return fields;
  }();
  return t;
}

const Table<InnerTuning>& inner_table() {
  static const Table<InnerTuning> t = {
      number("lambda01", &InnerTuning::lambda01),
      number("lambda11", &InnerTuning::lambda11),
  };
  return t;
}

const Table<DesignParams>& design_table() {
  using D = DesignParams;
  static const Table<D> t = {
      number("chi1", &D::chi1, Need::kRequired),
      number("chi2", &D::chi2, Need::kRequired),
      number("chi3", &D::chi3, Need::kRequired),
      number("k2", &D::k2, Need::kRequired),
  };
  return t;
}

// Which form to_yaml writes: exactly the keys the user would have written (a mixed
// struct writes both, so the round trip reproduces its validation error).
bool by_time_constants(const ReferenceModelParams& p) {
  return !p.time_constants.empty() || (p.numerator.empty() && p.denominator.empty());
}
bool by_coefficients(const ReferenceModelParams& p) { return !p.numerator.empty() || !p.denominator.empty(); }

const Table<ReferenceModelParams>& reference_model_table() {
  using M = ReferenceModelParams;
  static const Table<M> t = {
      emitted_if(numbers("time_constants", &M::time_constants), by_time_constants),
      emitted_if(number("gain", &M::gain), by_time_constants),
      emitted_if(numbers("numerator", &M::numerator), by_coefficients),
      emitted_if(numbers("denominator", &M::denominator), by_coefficients),
  };
  return t;
}

const Table<LinkEpisode>& episode_table() {
  using E = LinkEpisode;
  static const Table<E> t = {
      word("kind", &E::kind, {{"outage", E::Kind::kOutage}, {"delay", E::Kind::kDelay}}, Need::kRequired),
      number("start", &E::start, Need::kRequired),
      number("duration", &E::duration, Need::kRequired),
      number("extra_delay", &E::extra_delay),
  };
  return t;
}

const Table<ImpairmentParams>& impairment_table() {
  using I = ImpairmentParams;
  static const Table<I> t = {
      number("delay", &I::delay),
      number("jitter", &I::jitter),
      number("delay_correlation", &I::delay_correlation),
      word("distribution", &I::distribution,
           {{"uniform", DelayDistribution::kUniform},
            {"normal", DelayDistribution::kNormal},
            {"pareto", DelayDistribution::kPareto},
            {"paretonormal", DelayDistribution::kParetoNormal}}),
      word("loss_model", &I::loss_model,
           {{"none", LossModel::kNone},
            {"bernoulli", LossModel::kBernoulli},
            {"gilbert_elliott", LossModel::kGilbertElliott},
            {"four_state", LossModel::kFourState}}),
      number("loss", &I::loss),
      number("loss_correlation", &I::loss_correlation),
      number("ge_p", &I::ge_p),
      number("ge_r", &I::ge_r),
      number("ge_h", &I::ge_h),
      number("ge_k", &I::ge_k),
      number("p13", &I::p13),
      number("p31", &I::p31),
      number("p32", &I::p32),
      number("p23", &I::p23),
      number("p14", &I::p14),
      number("duplicate", &I::duplicate),
      number("duplicate_correlation", &I::duplicate_correlation),
      number("reorder", &I::reorder),
      number("reorder_correlation", &I::reorder_correlation),
      number("reorder_delay", &I::reorder_delay),
      items("episodes", &I::episodes, episode_table()),
  };
  return t;
}

const Table<LinkDelays>& links_table() {
  static const Table<LinkDelays> t = {
      number("tau_up", &LinkDelays::tau_up, Need::kRequired),
      number("tau_down", &LinkDelays::tau_down, Need::kRequired),
      section("uplink", &LinkDelays::uplink, impairment_table()),
      section("loopback", &LinkDelays::loopback, impairment_table()),
      section("downlink", &LinkDelays::downlink, impairment_table()),
      integer("seed", &LinkDelays::seed),
  };
  return t;
}

const Table<Rates>& rates_table() {
  static const Table<Rates> t = {
      number("inner", &Rates::inner),
      number("sensor", &Rates::sensor),
      number("operator", &Rates::outer),
      number("record", &Rates::record),
      integer("plant_substeps", &Rates::plant_substeps),
  };
  return t;
}

const std::vector<Word<HoldOrder>>& hold_words() {
  static const std::vector<Word<HoldOrder>> w = {
      {"zero_order", HoldOrder::kZero}, {"first_order", HoldOrder::kFirst}, {"second_order", HoldOrder::kSecond},
      {"fourth_order", HoldOrder::kFourth}};
  return w;
}

const Table<Schemes>& schemes_table() {
  static const Table<Schemes> t = {
      word("inner_loop", &Schemes::inner_loop,
           {{"sample_instant", InnerLoopScheme::kSampleInstant},
            {"midpoint_prediction", InnerLoopScheme::kMidpointPrediction}}),
      word("command_hold", &Schemes::command_hold, hold_words()),
      word("heading_hold", &Schemes::heading_hold, hold_words()),
      word("loopback_hold", &Schemes::loopback_hold,
           {{"heading_hold", LoopbackHold::kHeadingHold}, {"model", LoopbackHold::kModel}}),
      word("downlink_hold", &Schemes::downlink_hold,
           {{"command_hold", DownlinkHold::kCommandHold}, {"model", DownlinkHold::kModel}}),
      word("uplink_hold", &Schemes::uplink_hold,
           {{"heading_hold", UplinkHold::kHeadingHold}, {"model", UplinkHold::kModel}}),
  };
  return t;
}

const Table<OperatingPoint>& operating_point_table() {
  static const Table<OperatingPoint> t = {
      number("linear_velocity", &OperatingPoint::linear_velocity),
      number("heading", &OperatingPoint::heading),
  };
  return t;
}

const Table<StepSchedule::Step>& step_table() {
  using St = StepSchedule::Step;
  static const Table<St> t = {
      number("at", &St::at, Need::kRequired),
      number("value", &St::value, Need::kRequired),
  };
  return t;
}

// A schedule is written as its list of steps ("heading: [{at, value}, ...]").
Field<Commands> schedule(const char* key, StepSchedule Commands::*m) {
  return {key, Need::kRequired,
          [m](const YAML::Node& n, const std::string& path, Commands& c) {
            read_items(n, path, step_table(), (c.*m).steps);
          },
          [m](YAML::Emitter& e, const Commands& c) { write_items(e, step_table(), (c.*m).steps); }, {}};
}

const Table<Commands>& commands_table() {
  static const Table<Commands> t = {
      schedule("linear_velocity", &Commands::linear_velocity),
      schedule("heading", &Commands::heading),
  };
  return t;
}

const Table<TorquePulse>& pulse_table() {
  static const Table<TorquePulse> t = {
      number("start", &TorquePulse::start, Need::kRequired),
      number("duration", &TorquePulse::duration, Need::kRequired),
      number("left", &TorquePulse::left),
      number("right", &TorquePulse::right),
  };
  return t;
}

const Table<Disturbances>& disturbance_table() {
  static const Table<Disturbances> t = {
      number("heading_history_offset", &Disturbances::heading_history_offset),
      items("torque_pulses", &Disturbances::torque_pulses, pulse_table()),
  };
  return t;
}

const Table<Noise>& noise_table() {
  static const Table<Noise> t = {
      number("heading_std", &Noise::heading_std),
      number("heading_rate_std", &Noise::heading_rate_std),
      integer("seed", &Noise::seed),
  };
  return t;
}

const Table<HeadingSensor>& heading_sensor_table() {
  static const Table<HeadingSensor> t = {
      number("resolution", &HeadingSensor::resolution),
      number("bias", &HeadingSensor::bias),
      number("rate_bias", &HeadingSensor::rate_bias),
  };
  return t;
}

const Table<RunParams>& run_table() {
  using R = RunParams;
  static const Table<R> t = {
      word("clock", &R::clock, {{"realtime", ClockMode::kRealTime}, {"lockstep", ClockMode::kLockstep}}),
      integer("robot_id", &R::robot_id),
      integer("domain_id", &R::domain_id),
      number("release_lead", &R::release_lead),
      number("discovery_timeout", &R::discovery_timeout),
      number("start_delay", &R::start_delay),
  };
  return t;
}

const Table<ScreenParams>& screen_table() {
  using P = ScreenParams;
  static const Table<P> t = {
      number("max_abs_heading", &P::max_abs_heading),
      number("max_abs_heading_rate", &P::max_abs_heading_rate),
      number("max_abs_speed_command", &P::max_abs_speed_command),
      number("max_abs_heading_command", &P::max_abs_heading_command),
      number("max_abs_command_rate", &P::max_abs_command_rate),
      number("future_tolerance", &P::future_tolerance),
      number("stale_after", &P::stale_after),
  };
  return t;
}

const Table<WatchdogParams>& watchdog_table() {
  static const Table<WatchdogParams> t = {
      number("overdue_after", &WatchdogParams::overdue_after),
      number("grace", &WatchdogParams::grace),
      number("recover_after", &WatchdogParams::recover_after),
  };
  return t;
}

const Table<SafetyParams>& safety_table() {
  static const Table<SafetyParams> t = {
      number("voltage_limit", &SafetyParams::voltage_limit),
      section("screen", &SafetyParams::screen, screen_table()),
      section("watchdog", &SafetyParams::watchdog, watchdog_table()),
      number("stop_deceleration", &SafetyParams::stop_deceleration),
      number("reengage_time", &SafetyParams::reengage_time),
      number("heading_hold_rate", &SafetyParams::heading_hold_rate),
  };
  return t;
}

}  // namespace

const Table<Scenario>& scenario_table() {
  using Sc = Scenario;
  static const Table<Sc> t = [] {
    Table<Sc> fields = {
        text("name", &Sc::name),
        section("robot", &Sc::robot, robot_table()),
        section("plant_error", &Sc::plant_error, plant_error_table()),
        section("inner_loop", &Sc::inner, inner_table()),
        section("design", &Sc::design, design_table(), Need::kRequired),
        section("reference_model", &Sc::reference_model, reference_model_table(), Need::kRequired),
        section("links", &Sc::links, links_table(), Need::kRequired),
        section("rates", &Sc::rates, rates_table()),
        section("schemes", &Sc::schemes, schemes_table()),
        section("operating_point", &Sc::operating_point, operating_point_table()),
        section("commands", &Sc::commands, commands_table(), Need::kRequired),
        section("disturbance", &Sc::disturbance, disturbance_table()),
        section("noise", &Sc::noise, noise_table()),
        section("heading_sensor", &Sc::heading_sensor, heading_sensor_table()),
        section("run", &Sc::run, run_table()),
        section("safety", &Sc::safety, safety_table()),
        number("duration", &Sc::duration, Need::kRequired),
        text("output", &Sc::output),
    };
    // The struct cannot tell "gain: 1" from no gain, so mixing gain into the
    // numerator/denominator form is caught here, where the keys are still visible.
    for (Field<Sc>& f : fields) {
      if (f.key != "reference_model") continue;
      f.read = [read = f.read](const YAML::Node& n, const std::string& path, Sc& s) {
        read(n, path, s);
        if (n.IsMap() && n["gain"] && !n["time_constants"]) {
          throw ConfigError(join(path, "gain"),
                            "is only used with time_constants (numerator and denominator carry their own gain)");
        }
      };
    }
    return fields;
  }();
  return t;
}

}  // namespace ddmr::core
