#pragma once
// The two ends of the remote loop as pure objects: the control law with its delay holds.
// The node cores (robot_node.hpp, operator_node.hpp) wrap them with the protocol.
//
//   robot:    heading samples -> [loop-back hold tau] -> layer 2 -+
//             commands        -> [downlink hold tau_down] --------+-> layer 1 -> voltages
//   operator: heading samples -> [uplink hold tau_up] -> outer layer + precompensator -> commands
#include <optional>
#include <string>

#include "core/control/command_rebuild.hpp"
#include "core/control/loopback_rebuild.hpp"
#include "core/control/onboard_controller.hpp"
#include "core/control/outer_layer.hpp"
#include "core/control/uplink_rebuild.hpp"
#include "core/model/plant.hpp"
#include "core/safety/safe_mode.hpp"
#include "core/safety/sample_screen.hpp"
#include "core/config/resting.hpp"
#include "core/config/run_timing.hpp"
#include "core/config/scenario.hpp"
#include "core/nodes/node_reports.hpp"
#include "core/record/run_recorder.hpp"

namespace ddmr::core {

class RobotStation {
 public:
  // `join` > 0: the robot (re)starts in a run in progress at that instant. It starts in
  // the safe mode's stop and engages once its inputs are on time; loop-back headings
  // stamped before `join` are a previous incarnation's and are ignored.
  explicit RobotStation(const Scenario& scenario, TimeNs join = 0);
  RobotStation(const RobotStation&) = delete;
  RobotStation& operator=(const RobotStation&) = delete;

  // Samples arrive as the network delivers them; each is used from stamp + hold on.
  // The loop-back heading gets the scenario's measurement noise psi_n5, psi_n6 here
  // (it enters layer 2 only), drawn as a function of the seed and the
  // stamp: the same noise whatever the order or the losses of delivery.
  void receive_heading(TimeNs stamp, const HeadingSample& sample);
  void receive_command(TimeNs stamp, const CommandSample& command);

  struct Control {
    Voltages voltages;    // to hold over [t, t + inner period)
    double w1;            // [m/s] in use (as received in closed loop, the stop ramp in the safe mode)
    double w2_tilde;      // [rad] as received and held
    double w2;            // [rad] layer-2 output in use
    DelayedHeading psi;   // loop-back heading at the evaluation instant
    RobotMode mode;       // after this step's watchdog update
    std::optional<Watchdog::Transition> transition;  // if the mode changed at this step
  };
  // One inner step at t from the state measured on board. Never throws.
  Control control(TimeNs t, const PlantState& measured);

  TimeNs inner_period() const { return inner_.period(); }
  const Voltages& control_voltages() const { return inner_.last_voltages(); }  // the latest step's
  std::uint64_t saturated_steps() const { return inner_.saturated_steps(); }
  RebuildCounts rebuild_counts() const;
  std::uint64_t ignored_before_join() const { return ignored_before_join_; }
  // While refused (a reason is set), the robot stops and stays stopped whatever the data.
  void refuse(std::string reason) { refusal_ = std::move(reason); }
  void lift_refusal() { refusal_.reset(); }
  bool refused() const { return refusal_.has_value(); }
  RobotMode mode() const { return safe_mode_.mode(); }
  const Plant& model() const { return model_; }
  const HeadingLayerGains& layer2_gains() const { return gains_.layer2; }

 private:
  RunTiming timing_;
  Schemes schemes_;
  Noise noise_;
  DesignGains gains_;
  Plant model_;
  OnboardController controller_;
  InnerLoop inner_;
  HeadingHistory loopback_;
  std::optional<LoopbackRebuild> rebuild_;  // schemes.loopback_hold: model
  CommandHistory downlink_;
  std::optional<CommandRebuild> command_rebuild_;  // schemes.downlink_hold: model
  TimeNs tau_up_;
  TimeNs join_;
  SafeMode safe_mode_;
  std::uint64_t ignored_before_join_ = 0;
  std::optional<std::string> refusal_;
};

class OperatorStation {
 public:
  explicit OperatorStation(const Scenario& scenario);
  OperatorStation(const OperatorStation&) = delete;
  OperatorStation& operator=(const OperatorStation&) = delete;

  void receive_heading(TimeNs stamp, const HeadingSample& sample);

  // One outer-layer tick at t: commands from the schedule, heading from the uplink.
  OuterLayerOutput tick(TimeNs t);
  const DelayedHeading& last_heading() const { return last_heading_; }  // psi used by the last tick

  TimeNs period() const { return period_; }
  RebuildCounts rebuild_counts() const;

 private:
  Scenario scenario_;
  RunTiming timing_;
  ReferenceModel model_;
  double resting_r_;
  OuterLayer outer_;
  HeadingHistory uplink_;
  std::optional<UplinkRebuild> uplink_rebuild_;  // schemes.uplink_hold: model
  TimeNs period_;
  // How far ahead a command announces the steps of r: as long as the robot may rebuild
  // from it (lost or late commands after it), up to kCarriedInputChanges steps.
  TimeNs announce_horizon_;
  DelayedHeading last_heading_;
};

// Gaussian measurement noise for the sample stamped `stamp`: a pure function of
// (seed, stamp), so every run and every delivery order sees the same values.
HeadingNoise heading_noise(const Noise& noise, TimeNs stamp);

// The robot as the robot process simulates it: the plant, integrated finely, and its
// on-board station. One inner step at a time. The plant is the TRUE robot
// (scenario.true_robot(): the nominal one with scenario.plant_error); the station's
// controller and model are the nominal scenario.robot.
class SimulatedRobot {
 public:
  // `join`: as for RobotStation; the plant starts at the (true plant's) operating point then.
  explicit SimulatedRobot(const Scenario& scenario, TimeNs join = 0);

  // The remote orientation sensor at t (the plant state's instant): phi, phi' and phi'',
  // with the sensor's quantization and biases (scenario.heading_sensor) on phi and phi':
  // what every heading sample, uplink and loop-back alike, carries.
  HeadingSample sense(TimeNs t) const;
  RobotStation& station() { return station_; }
  const RobotStation& station() const { return station_; }

  struct Step {
    PlantState state;         // at the step's start, as measured
    RobotStation::Control control;
  };
  // Control from the state at t, then the plant over [t, t + inner period).
  Step step(TimeNs t);

  const Plant& plant() const { return plant_; }
  const PlantState& state() const { return x_; }
  TimeNs inner_period() const { return station_.inner_period(); }

 private:
  class TorqueSchedule {
   public:
    explicit TorqueSchedule(const Disturbances& d);
    WheelTorques at(TimeNs t) const;

   private:
    struct Pulse {
      TimeNs start, end;
      WheelTorques torque;
    };
    std::vector<Pulse> pulses_;
  };

  Plant plant_;
  HeadingSensor sensor_;
  RobotStation station_;
  TorqueSchedule torques_;
  int substeps_;
  PlantState x_;
};

// The report of one inner step (what robot telemetry carries).
RobotReport robot_report(TimeNs t, const Plant& plant, const PlantState& x, const RobotStation::Control& c);

// The sample screens of the three consumers, each with its link's hold: the robot and
// operator processes and the in-process simulator build theirs here, so that they
// reject the same samples.
SampleScreen loopback_screen(const Scenario& scenario);  // the robot's loop-back headings (hold tau)
SampleScreen downlink_screen(const Scenario& scenario);  // the robot's commands (hold tau_down)
SampleScreen uplink_screen(const Scenario& scenario);    // the operator's headings (hold tau_up)

}  // namespace ddmr::core
