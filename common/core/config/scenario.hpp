#pragma once
// What one run is: every component's parameters, with their rules (validate()). Read
// from and written to YAML by scenario_yaml.hpp; the control core sees only this struct.
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "core/control/delay_history.hpp"
#include "core/control/linearised_loop.hpp"
#include "core/design/design.hpp"
#include "core/link/netem.hpp"
#include "core/control/onboard_controller.hpp"
#include "core/model/reference_model.hpp"
#include "core/safety/safe_mode.hpp"
#include "core/model/robot_params.hpp"
#include "core/base/time.hpp"

namespace ddmr::core {

// The three links (docs/theory.md §5): each an emulated network
// (impairment) followed by a constant-delay playout that holds every sample until
// stamp + its tau.
struct LinkDelays {
  double tau_up = 0.3;    // [s] heading samples robot -> operator (required key)
  double tau_down = 0.0;  // [s] commands operator -> robot (required key)
  double total() const { return tau_up + tau_down; }  // tau, the loop-back hold [s]
  ImpairmentParams uplink;    // heading samples robot -> operator (optional; default: perfect)
  ImpairmentParams loopback;  // heading samples robot -> robot's layer 2
  ImpairmentParams downlink;  // commands operator -> robot
  std::uint64_t seed = 1;     // the impairments' random streams derive from it
  void validate() const;      // finite, >= 0; each impairment's rules
};

struct Rates {
  double inner = 10000.0;    // [Hz] robot layers 1+2, zero-order-hold voltages
  double sensor = 1000.0;    // [Hz] remote orientation sensor (heading samples)
  double outer = 1000.0;     // [Hz] operator outer layer (commands); YAML key "operator"
  double record = 1000.0;    // [Hz] rows of the recorded CSV
  int plant_substeps = 2;    // RK4 substeps of the plant per inner period (>= 1)
  // Whole-ns periods; sensor, operator and record periods are multiples of the inner one.
  void validate() const;
};

// How the robot's layer 2 gets phi(t - tau) between loop-back samples.
enum class LoopbackHold {
  kHeadingHold,  // extrapolates the newest sample as schemes.heading_hold says
  kModel,        // propagates the newest sample with the robot's own w2 (LoopbackRebuild)
};

// How the robot gets w2~(t - tau_down) between commands.
enum class DownlinkHold {
  kCommandHold,  // extrapolates the newest command as schemes.command_hold says
  kModel,        // moves it on with the robot's own loop-back heading and g's derivatives (CommandRebuild)
};

// How the operator gets phi(t - tau_up) between uplink samples.
enum class UplinkHold {
  kHeadingHold,  // extrapolates the newest sample as schemes.heading_hold says
  kModel,        // propagates it with the robot's w2 rebuilt from older headings and its own commands (UplinkRebuild)
};

struct Schemes {
  InnerLoopScheme inner_loop = InnerLoopScheme::kMidpointPrediction;  // sample_instant | midpoint_prediction
  HoldOrder command_hold = HoldOrder::kSecond;  // zero_order | first_order | second_order | fourth_order (docs/holds.md)
  HoldOrder heading_hold = HoldOrder::kSecond;  // zero_order | first_order | second_order | fourth_order
  LoopbackHold loopback_hold = LoopbackHold::kHeadingHold;  // heading_hold | model (docs/holds.md)
  DownlinkHold downlink_hold = DownlinkHold::kCommandHold;  // command_hold | model (docs/holds.md)
  UplinkHold uplink_hold = UplinkHold::kHeadingHold;  // heading_hold | model; model needs downlink_hold model
};

struct OperatingPoint {
  double linear_velocity = 0.5;  // y1_bar [m/s]: the robot rests here before t = 0
  double heading = 1.0;          // y2_bar [rad]
  void validate() const;         // finite
};

// A piecewise-constant command: `value` holds from `at` on; before the first step the
// command is the operating point's.
struct StepSchedule {
  struct Step {
    double at;     // [s] >= 0, strictly increasing
    double value;  // finite
  };
  std::vector<Step> steps;
  void validate() const;
  double value_at(double t_seconds, double before_first) const;
};

struct Commands {
  StepSchedule linear_velocity;  // w1 [m/s]
  StepSchedule heading;          // r [rad]
};

// Wheel-torque disturbance d_l, d_r [N m] applied over [start, start + duration).
struct TorquePulse {
  double start = 0.0;     // [s] >= 0
  double duration = 0.0;  // [s] > 0
  double left = 0.0;      // [N m]
  double right = 0.0;     // [N m]
};

struct Disturbances {
  // [rad] added to every delayed-heading history before its first sample: an initial
  // mismatch phi(theta) != phi(0) on [-tau, 0] that excites the loop's modes.
  double heading_history_offset = 0.0;
  std::vector<TorquePulse> torque_pulses;
  void validate() const;
};

// Measurement noise psi_n5, psi_n6: added by the robot's station to the loop-back
// heading only (RobotStation::receive_heading), so layer 2 sees it and the operator's
// uplink does not.
struct Noise {
  double heading_std = 0.0;       // psi_n5 [rad], Gaussian, one draw per heading sample
  double heading_rate_std = 0.0;  // psi_n6 [rad/s]
  std::uint64_t seed = 1;         // the run is reproducible for a given seed
  void validate() const;          // finite, >= 0
};

// The remote orientation sensor's own errors, applied where the heading is sensed
// (SimulatedRobot::sense): every heading sample carries them, so the uplink (outer
// layer) and the loop-back (layer 2) see the same erroneous heading. Default: exact.
//   sensed phi  = resolution * round(phi / resolution) + bias   (resolution 0: phi + bias)
//   sensed phi' = phi' + rate_bias
struct HeadingSensor {
  double resolution = 0.0;  // [rad] quantum of the sensed heading, e.g. 2 pi / N for an N-count encoder; 0: exact
  double bias = 0.0;        // [rad] constant offset of the sensed heading
  double rate_bias = 0.0;   // [rad/s] constant offset of the sensed heading rate
  void validate() const;    // resolution in [0, pi/2]; |bias| <= pi; rate_bias finite
  bool exact() const { return resolution == 0.0 && bias == 0.0 && rate_bias == 0.0; }
  double heading(double phi) const;           // [rad] what the sensor reports for phi
  double heading_rate(double phi_rate) const;  // [rad/s]
};

// Model error: the TRUE robot differs from the nominal one (Scenario::robot) that
// layers 1-2, the robot's prediction model and the design use. Per parameter, the
// relative error of its true value: true = nominal * (1 + error), e.g. 0.05 = 5 % more.
// Only the simulated plant integrates the true robot (SimulatedRobot); the controller
// never sees it. Default: no error (the true robot is the nominal one).
struct PlantError {
  std::array<double, kRobotParamCount> relative{};  // [-] in robot_param_fields() order
  bool any() const;
  RobotParams true_robot(const RobotParams& nominal) const;
  // Each error finite, and the true robot physical (RobotParams' rules: masses,
  // inertias, resistances, ... > 0): the field named is the parameter's error.
  void validate(const RobotParams& nominal) const;
};

// How the three processes run a scenario (ignored by the in-process simulator).
enum class ClockMode {
  kRealTime,  // steady clock, absolute deadlines: what a deployment runs
  kLockstep,  // simulated time advanced by end-of-step promises: deterministic, fast
};

struct RunParams {
  ClockMode clock = ClockMode::kRealTime;  // YAML: realtime | lockstep
  std::uint32_t robot_id = 1;              // keys every topic (several robots share a domain)
  int domain_id = 0;                       // DDS domain [0, 232]; flag --domain and DDMR_DOMAIN_ID override
  double release_lead = 0.002;             // [s] netem releases a sample this long before stamp + tau
  double discovery_timeout = 10.0;         // [s] how long a process waits for its peers
  double start_delay = 0.2;                // [s] real time: from agreement to t = 0, so all loops start together
  void validate() const;
};

struct Scenario {
  std::string name = "scenario";         // optional; default: the file's stem
  RobotParams robot;                     // optional section (defaults: robot_params.hpp): the nominal robot
  PlantError plant_error;                // optional section: the true plant's relative errors
  InnerTuning inner;                     // optional section "inner_loop"
  DesignParams design;                   // required section
  ReferenceModelParams reference_model;  // required section
  LinkDelays links;                      // required section
  Rates rates;                           // optional section
  Schemes schemes;                       // optional section
  OperatingPoint operating_point;        // optional section
  Commands commands;                     // required section (both schedules required)
  Disturbances disturbance;              // optional section
  Noise noise;                           // optional section
  HeadingSensor heading_sensor;          // optional section
  RunParams run;                         // optional section
  SafetyParams safety;                   // optional section
  double duration = 4.0;                 // [s] required, > 0, at least one inner period
  std::string output = "out/scenario";   // optional; default "out/<name>"

  // Every section's rules (field names prefixed with their section) and the cross rules.
  void validate() const;
  RobotParams true_robot() const { return plant_error.true_robot(robot); }  // what the plant integrates
};

// The scenario's loop as core::linearise_loop takes it: the nominal and the true robot,
// linearised at the velocity command in force at the end of the run (where a decay or
// growth rate is fitted).
LoopModel loop_model(const Scenario& scenario);

// The extra rules of a real-time run, checked by the processes (not by validate(): the
// in-process simulator runs any scenario). A sample cannot arrive before it is sent, so
// every hold must leave the netem its release lead, and the lead must cover a sensor
// and an operator period (the robot runs a period's inner steps as one burst).
void validate_for_realtime(const Scenario& scenario);

// Bounds on the input itself, so that a huge or garbage file is refused at once instead
// of being parsed for minutes into gigabytes (paper.yaml is 4 KB with lists of 3 items).
constexpr std::size_t kMaxScenarioBytes = 1024 * 1024;  // a scenario file, and a --set value
constexpr std::size_t kMaxListItems = 10000;            // every list: steps, pulses, episodes, coefficients

// tau = tau_up + tau_down >= tau_max: the loop is unstable (docs/theory.md §7). Throws
// ConfigError("links") naming `whose` delay ("the scenario's", "the netem's"), tau and
// tau_max with enough digits to tell them apart, and `remedy` (e.g. "use --force to engage
// anyway").
void refuse_tau_beyond_tau_max(const Scenario& scenario, const std::string& whose, const std::string& remedy);

}  // namespace ddmr::core
