#pragma once
// The robot process's logic, without its transport: the simulated robot and its on-board
// station, the lockstep promises of its heading samples, the screens of what it
// receives, the refusals of a configuration that changes under the running loop, and
// its report. Inputs come in through the on_* methods, outputs leave through RobotPorts.
//
//   loop-back headings ─► screen ─► [hold tau] ─────┐
//   commands           ─► screen ─► [hold tau_down] ┴─► layers 1+2 (inner rate) ─► plant
//   plant ─► sensor (each sensor period) ─► heading        plant ─► telemetry (record rate)
#include <cstdint>
#include <optional>
#include <string>

#include "core/config/run_timing.hpp"
#include "core/config/scenario.hpp"
#include "core/link/lockstep.hpp"
#include "core/nodes/messages.hpp"
#include "core/nodes/node_reports.hpp"
#include "core/nodes/stations.hpp"
#include "core/safety/sample_screen.hpp"

namespace ddmr::core {

class RobotPorts {
 public:
  virtual ~RobotPorts() = default;
  virtual void heading(const HeadingMessage& sample) = 0;
  // One row at each record instant: the robot's telemetry and its own log.
  virtual void telemetry(const RobotReport& report, const DelayedHeading& psi) = 0;
  virtual void marker(const StepPromise& promise) = 0;
  virtual void event(const Event& event) = 0;
  // The same mode change as the "mode_change" event, as data (the simulator's hook).
  virtual void mode_changed(TimeNs /*t*/, const Watchdog::Transition& /*change*/) {}
};

class RobotNode final : public PeriodicNode {
 public:
  // `scenario`: with the netem's delays adopted. `join` > 0: a run in progress is
  // joined at that instant (real time); the robot starts stopped.
  RobotNode(const Scenario& scenario, RobotPorts& ports, TimeNs join = 0);

  // Inputs. `now`: the run's time in real time, to screen samples from the future or
  // stale ones; nullopt in lockstep, which has no clock to judge by.
  void on_loopback_heading(const HeadingMessage& m, std::optional<TimeNs> now);
  void on_command(const CommandMessage& m, std::optional<TimeNs> now);
  void on_marker(const MarkerMessage& m);  // the netem's loop-back and downlink promises
  // During the run the netem and the operator may be restarted: a change of delays or
  // of design is refused (the robot stops) until it is undone. `t`: for the events.
  void on_link_config(const LinkConfig& c, TimeNs t);
  void on_design(const DesignAnnouncement& d, TimeNs t);

  // PeriodicNode: one step per sensor period.
  TimeNs period() const override { return timing_.sensor; }
  TimeNs first_step() const override { return join_; }
  TimeNs end() const override { return timing_.end; }
  void begin_step(TimeNs t0) override;  // the heading sample of t0
  bool inputs_cover(TimeNs t0) const override;
  void end_step(TimeNs t0) override;    // the inner steps of [t0, t0 + period)
  StepPromise promise() const override;
  void send_marker(const StepPromise& p) override { ports_.marker(p); }

  // The first event of the run: engaged, or joined (stopped until its inputs are on time).
  void announce_engagement();
  // After the last step: the final promise.
  void finish();

  RobotSummary summary() const;
  bool diverged() const { return summary_.non_finite_steps > 0; }
  // Largest voltage step between inner periods, overall and within each
  // re-engagement's transfer (the bumpless check).
  double max_voltage_step() const { return max_voltage_step_; }
  double max_reengage_voltage_step() const { return max_reengage_voltage_step_; }
  std::uint64_t inner_steps() const { return inner_steps_; }
  const Upstream& loopback() const { return loopback_; }
  const Upstream& downlink() const { return downlink_; }
  const SimulatedRobot& robot() const { return robot_; }

 private:
  void inner_step(TimeNs t);
  void report_mode_change(TimeNs t, const Watchdog::Transition& change);
  void apply_refusals(TimeNs t);
  bool admitted(const SampleScreen& screen, Rejection verdict, TimeNs stamp, const char* what);
  void emit(TimeNs t, Severity severity, const char* kind, const std::string& message);

  Scenario scenario_;
  RunTiming timing_;
  RobotPorts& ports_;
  SimulatedRobot robot_;
  TimeNs join_;
  SampleScreen loopback_screen_, downlink_screen_;
  Upstream loopback_, downlink_;
  std::uint64_t heading_seq_ = 0;
  std::optional<std::string> link_refusal_, design_refusal_;
  RobotSummary summary_;
  std::uint64_t inner_steps_ = 0;
  Voltages previous_voltages_;
  double max_voltage_step_ = 0.0, max_reengage_voltage_step_ = 0.0;
  TimeNs transfer_end_;
};

}  // namespace ddmr::core
