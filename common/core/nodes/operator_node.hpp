#pragma once
// The operator process's logic, without its transport: the outer layer and its
// precompensator on the uplink headings, the lockstep promises of its commands, the
// screen of what it receives, and the refusal of a netem that changes tau under the
// running loop (it withholds its commands; the robot then stops).
//
//   uplink headings ─► screen ─► [hold tau_up] ─► outer layer + precompensator ─► command
//   the scenario's schedule (w1, r) ──────────────┘                           └─► telemetry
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

class OperatorPorts {
 public:
  virtual ~OperatorPorts() = default;
  virtual void command(const CommandMessage& command) = 0;
  // Each tick's outputs and the heading they used (operator telemetry).
  virtual void telemetry(TimeNs t, const OuterLayerOutput& out, const DelayedHeading& psi) = 0;
  // A tick before the operator joined a run in progress: only its model references
  // matter to the records (nothing is sent).
  virtual void model_tick(TimeNs /*t*/, const OuterLayerOutput& /*out*/) {}
  virtual void marker(const StepPromise& promise) = 0;
  virtual void event(const Event& event) = 0;
};

class OperatorNode final : public PeriodicNode {
 public:
  // `scenario`: with the netem's delays adopted. `join` > 0: the run is in progress;
  // catch_up() brings the model to it.
  OperatorNode(const Scenario& scenario, OperatorPorts& ports, TimeNs join = 0);

  void on_uplink_heading(const HeadingMessage& m, std::optional<TimeNs> now);
  void on_marker(const MarkerMessage& m);  // the netem's uplink promises
  void on_link_config(const LinkConfig& c, TimeNs t);

  // The ticks before `join`, model only (real time, a restarted operator).
  void catch_up();
  // A forced engagement beyond tau_max (--force) is said once, before the run.
  void announce_forced_engagement();

  TimeNs period() const override { return timing_.outer; }
  TimeNs first_step() const override { return join_; }
  TimeNs end() const override { return timing_.end; }
  void begin_step(TimeNs) override {}
  bool inputs_cover(TimeNs t) const override { return uplink_.covers(t); }
  void end_step(TimeNs t) override;  // one tick
  StepPromise promise() const override { return promise_; }
  void send_marker(const StepPromise& p) override { ports_.marker(p); }

  OperatorSummary summary() const;
  const Upstream& uplink() const { return uplink_; }
  const OperatorStation& station() const { return station_; }

 private:
  void emit(TimeNs t, Severity severity, const char* kind, const std::string& message);

  Scenario scenario_;
  RunTiming timing_;
  OperatorPorts& ports_;
  OperatorStation station_;
  TimeNs join_;
  SampleScreen uplink_screen_;
  Upstream uplink_;
  std::uint64_t command_seq_ = 0;
  StepPromise promise_;
  std::optional<std::string> refusal_;
  OperatorSummary summary_;
};

}  // namespace ddmr::core
