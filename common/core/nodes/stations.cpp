#include "core/nodes/stations.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace ddmr::core {

SampleScreen loopback_screen(const Scenario& s) { return SampleScreen(s.safety.screen, resolve_timing(s).tau); }
SampleScreen downlink_screen(const Scenario& s) { return SampleScreen(s.safety.screen, resolve_timing(s).tau_down); }
SampleScreen uplink_screen(const Scenario& s) { return SampleScreen(s.safety.screen, resolve_timing(s).tau_up); }

namespace {

// SplitMix64: a fast, well-mixed hash of (seed, stamp) into independent uniforms.
std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}
double unit_interval(std::uint64_t bits) {  // (0, 1], never 0 (log below)
  return (static_cast<double>(bits >> 11) + 1.0) * 0x1.0p-53;
}
// The steps of r at the operator's ticks in (instant, instant + horizon], from its
// schedule, at most kCarriedInputChanges of them: what a command announces to the
// model-based downlink. For the delayed point these ticks are past; for the point at the
// tick they are the schedule's next steps, which this operator knows ahead. Walks the
// schedule's steps, not the ticks, and finds for each the first tick that sees it, as
// the operator's own value_at does.
void announce_input_changes(ModelPoint& p, TimeNs instant, TimeNs period, TimeNs horizon,
                            const StepSchedule& schedule, double resting_r) {
  p.change_count = 0;
  double current = p.input;
  const TimeNs first_tick = instant < 0 ? 0 : (instant / period + 1) * period;  // ticks are k periods, k >= 0
  for (const StepSchedule::Step& step : schedule.steps) {
    if (p.change_count == kCarriedInputChanges) break;
    TimeNs tick = std::max(first_tick, (static_cast<TimeNs>(step.at * 1e9) / period - 1) * period);
    while (to_seconds(tick) < step.at) tick += period;
    if (tick > instant + horizon) break;
    const double r = schedule.value_at(to_seconds(tick), resting_r);
    if (r != current) {
      p.changes[static_cast<std::size_t>(p.change_count++)] = InputChange{tick - instant, r};
      current = r;
    }
  }
}

// How long after its instant a command or a sample can still be rebuilt from: until the
// watchdog would leave closed loop for it anyway (overdue_after + grace), and a period.
TimeNs rebuild_memory(const Scenario& s, const RunTiming& timing) {
  return seconds_to_ns(s.safety.watchdog.overdue_after + s.safety.watchdog.grace, "safety.watchdog") +
         std::max(timing.outer, timing.sensor);
}

}  // namespace

HeadingNoise heading_noise(const Noise& noise, TimeNs stamp) {
  // Box-Muller from two uniforms of the hashed (seed, stamp).
  const std::uint64_t a = splitmix64(noise.seed ^ splitmix64(static_cast<std::uint64_t>(stamp)));
  const std::uint64_t b = splitmix64(a);
  const double radius = std::sqrt(-2.0 * std::log(unit_interval(a)));
  const double angle = 2.0 * 3.14159265358979323846 * unit_interval(b);
  return HeadingNoise{noise.heading_std * radius * std::cos(angle), noise.heading_rate_std * radius * std::sin(angle)};
}

SimulatedRobot::TorqueSchedule::TorqueSchedule(const Disturbances& d) {
  for (const TorquePulse& p : d.torque_pulses) {
    const TimeNs start = seconds_to_ns(p.start, "disturbance.torque_pulses.start");
    pulses_.push_back({start, start + seconds_to_ns(p.duration, "disturbance.torque_pulses.duration"),
                       WheelTorques{p.left, p.right}});
  }
}

// Pulses on the integer time grid: an edge on a grid point acts from that inner step
// on, never from inside one.
WheelTorques SimulatedRobot::TorqueSchedule::at(TimeNs t) const {
  WheelTorques sum;
  for (const Pulse& p : pulses_) {
    if (t >= p.start && t < p.end) {
      sum.left += p.torque.left;
      sum.right += p.torque.right;
    }
  }
  return sum;
}

SimulatedRobot::SimulatedRobot(const Scenario& scenario, TimeNs join)
    : plant_(scenario.true_robot()),
      sensor_(scenario.heading_sensor),
      station_(scenario, join),
      torques_(scenario.disturbance),
      substeps_(scenario.rates.plant_substeps),
      x_(plant_.operating_point(scenario.operating_point.linear_velocity, scenario.operating_point.heading)) {}

HeadingSample SimulatedRobot::sense(TimeNs t) const {
  return HeadingSample{sensor_.heading(x_[kPhi]), sensor_.heading_rate(plant_.heading_rate(x_)),
                       plant_.heading_acceleration(x_, torques_.at(t))};
}

SimulatedRobot::Step SimulatedRobot::step(TimeNs t) {
  Step s{x_, station_.control(t, x_)};
  x_ = plant_.integrate(x_, s.control.voltages, torques_.at(t), to_seconds(inner_period()), substeps_);
  return s;
}

RobotStation::RobotStation(const Scenario& scenario, TimeNs join)
    : timing_(resolve_timing(scenario)),
      schemes_(scenario.schemes),
      noise_(scenario.noise),
      gains_(derive_gains(scenario.design)),
      model_(scenario.robot),
      controller_(scenario.robot, scenario.inner, gains_.layer2),
      inner_(model_, controller_, scenario.schemes.inner_loop, timing_.inner,
             model_.operating_voltages(scenario.operating_point.linear_velocity), scenario.safety.voltage_limit),
      loopback_(timing_.tau, resting_heading(scenario)),
      downlink_(timing_.tau_down, resting_command(scenario, gains_)),
      tau_up_(timing_.tau_up),
      join_(join),
      safe_mode_(scenario.safety, gains_.layer2, join > 0 ? RobotMode::kStopping : RobotMode::kClosedLoop, join) {
  const TimeNs memory = rebuild_memory(scenario, timing_);
  if (schemes_.loopback_hold == LoopbackHold::kModel) rebuild_.emplace(gains_.layer2, timing_.tau, timing_.inner, memory);
  if (schemes_.downlink_hold == DownlinkHold::kModel) {
    command_rebuild_.emplace(gains_.k1, gains_.k2,
                             Precompensator(scenario.design, ReferenceModel(scenario.reference_model)),
                             timing_.tau_down, timing_.inner, memory);
  }
}

void RobotStation::receive_heading(TimeNs stamp, const HeadingSample& sample) {
  if (stamp < join_) {
    ++ignored_before_join_;
    return;
  }
  HeadingSample noisy = sample;
  if (noise_.heading_std > 0.0 || noise_.heading_rate_std > 0.0) {
    const HeadingNoise n = heading_noise(noise_, stamp);
    noisy.phi += n.psi5;
    noisy.phi_rate += n.psi6;
  }
  loopback_.insert(stamp, noisy);
}

void RobotStation::receive_command(TimeNs stamp, const CommandSample& command) {
  downlink_.insert(stamp, command);
}

RobotStation::Control RobotStation::control(TimeNs t, const PlantState& measured) {
  const TimeNs at = inner_.evaluation_time(t);
  Control c{};
  const HeadingHistory::Entry* newest_heading = rebuild_ ? loopback_.latest_usable(at) : nullptr;
  // Before the first usable sample both schemes give the resting heading.
  c.psi = newest_heading ? rebuild_->at(at, newest_heading->stamp, newest_heading->payload)
                         : delayed_heading(loopback_, at, schemes_.heading_hold);
  const HeldCommand command = held_command(downlink_, at, schemes_.command_hold);
  c.w1 = command.w1;
  c.w2_tilde = command.w2_tilde;
  if (command_rebuild_) {
    command_rebuild_->record(at, c.psi);
    if (const CommandHistory::Entry* newest = downlink_.latest_usable(at)) {
      c.w2_tilde = command_rebuild_->w2_tilde(at, newest->stamp, newest->payload);
    }
  }
  const double closed_loop_w2 = controller_.heading_layer(c.psi, HeadingNoise{}, c.w2_tilde);

  // How late each input of the remote loop is: the watchdog's view.
  // A robot that joined a run has nothing to go on before its first sample of its own.
  const auto late_by = [&](std::optional<TimeNs> newest, TimeNs hold) {
    return !newest && join_ > 0 ? kNoSampleSinceJoining : lateness(at, newest, hold);
  };
  Lateness late;
  late.heading = late_by(c.psi.stamp, loopback_.delay());
  const CommandHistory::Entry* newest_command = downlink_.latest_usable(at);
  late.command = late_by(newest_command ? std::optional<TimeNs>(newest_command->stamp) : std::nullopt,
                         downlink_.delay());
  if (newest_command != nullptr) {
    late.uplink = lateness(newest_command->stamp, newest_command->payload.heading_stamp, tau_up_);
  }
  SafeMode::Inputs in{c.w1, closed_loop_w2, model_.linear_velocity(measured), measured[kPhi],
                      model_.heading_rate(measured), late, refusal_ ? &*refusal_ : nullptr};
  const SafeMode::Output safe = safe_mode_.step(at, in);
  c.w1 = safe.w1;
  c.w2 = safe.w2;
  c.mode = safe_mode_.mode();
  c.transition = safe.transition;
  c.voltages = inner_.step(measured, c.w1, c.w2);
  if (rebuild_) rebuild_->record(t, c.w2);
  loopback_.forget_before(at, 2);  // the fourth-order hold looks two samples back
  downlink_.forget_before(at);
  return c;
}

RebuildCounts RobotStation::rebuild_counts() const {
  RebuildCounts n;
  if (rebuild_) n.late_samples = rebuild_->late_samples();
  if (command_rebuild_) {
    n.late_commands = command_rebuild_->late_bases();
    n.foreign_models = command_rebuild_->foreign_models();
  }
  return n;
}

OperatorStation::OperatorStation(const Scenario& scenario)
    : scenario_(scenario),
      timing_(resolve_timing(scenario)),
      model_(scenario.reference_model),
      resting_r_(resting_reference(scenario, model_)),
      outer_(scenario.design, model_, timing_.tau, resting_r_, scenario.schemes.command_hold,
             scenario.schemes.downlink_hold == DownlinkHold::kModel),
      uplink_(timing_.tau_up, resting_heading(scenario)),
      period_(timing_.outer),
      announce_horizon_(rebuild_memory(scenario, timing_)) {
  if (scenario.schemes.uplink_hold == UplinkHold::kModel) {
    const DesignGains gains = derive_gains(scenario.design);
    UplinkRebuildParams p;
    p.layer2 = gains.layer2;
    p.k1 = gains.k1;
    p.k2 = gains.k2;
    p.tau_up = timing_.tau_up;
    p.tau_down = timing_.tau_down;
    p.inner = timing_.inner;
    p.operator_period = timing_.outer;
    p.evaluation_offset = scenario.schemes.inner_loop == InnerLoopScheme::kMidpointPrediction ? timing_.inner / 2 : 0;
    p.resting = resting_heading(scenario);
    p.resting_w2_tilde = resting_command(scenario, gains).w2_tilde;
    uplink_rebuild_.emplace(p, Precompensator(scenario.design, model_));
  }
}

void OperatorStation::receive_heading(TimeNs stamp, const HeadingSample& sample) { uplink_.insert(stamp, sample); }

OuterLayerOutput OperatorStation::tick(TimeNs t) {
  const double seconds = to_seconds(t);
  const double r = scenario_.commands.heading.value_at(seconds, resting_r_);
  const double w1 = scenario_.commands.linear_velocity.value_at(seconds, scenario_.operating_point.linear_velocity);
  last_heading_ = uplink_rebuild_ ? uplink_rebuild_->at(t, uplink_.latest_usable(t))
                                  : delayed_heading(uplink_, t, scenario_.schemes.heading_hold);
  uplink_.forget_before(t, 2);
  OuterLayerOutput out = outer_.step(t, r, w1, last_heading_);
  if (scenario_.schemes.downlink_hold == DownlinkHold::kModel) {
    announce_input_changes(out.command.reference_now, t, period_, announce_horizon_, scenario_.commands.heading,
                           resting_r_);
    announce_input_changes(out.command.reference_delayed, t - timing_.tau, period_, announce_horizon_,
                           scenario_.commands.heading, resting_r_);
  }
  if (uplink_rebuild_) uplink_rebuild_->sent(t, out.command);
  return out;
}

RebuildCounts OperatorStation::rebuild_counts() const {
  RebuildCounts n;
  if (uplink_rebuild_) n.late_samples = uplink_rebuild_->late_samples();
  return n;
}

RobotReport robot_report(TimeNs t, const Plant& plant, const PlantState& x, const RobotStation::Control& c) {
  RobotReport r;
  r.t = t;
  r.omega_l = x[kOmegaL];
  r.omega_r = x[kOmegaR];
  r.phi = x[kPhi];
  r.current_l = x[kCurrentL];
  r.current_r = x[kCurrentR];
  r.pos_x = x[kPosX];
  r.pos_y = x[kPosY];
  r.v = plant.linear_velocity(x);
  r.phi_rate = plant.heading_rate(x);
  r.voltage_l = c.voltages.left;
  r.voltage_r = c.voltages.right;
  r.w1 = c.w1;
  r.w2 = c.w2;
  r.w2_tilde = c.w2_tilde;
  r.mode = c.mode;
  return r;
}

}  // namespace ddmr::core
