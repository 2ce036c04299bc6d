#pragma once
// The netem process's logic for one served robot, without its transport: three emulated
// links with their constant-delay playout, the announcement of the delays, and when to
// release what.
//
//   raw headings ─► [impairment, hold tau_up]            ─► uplink   (operator)
//                └► [impairment, hold tau_up + tau_down] ─► loop-back (robot)
//   raw commands ─► [impairment, hold tau_down]          ─► downlink (robot)
//
// Real time: each sample is released release_lead before stamp + hold (its consumer
// gates at stamp + hold); one that arrives later than stamp + hold is late and dropped.
// Lockstep: on each source's marker everything it promised is offered, every decided
// sample released, and a marker promises it onward (the transport takes no emulated time).
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/config/scenario.hpp"
#include "core/link/lockstep.hpp"
#include "core/nodes/messages.hpp"
#include "core/nodes/netem_links.hpp"
#include "core/nodes/node_reports.hpp"

namespace ddmr::core {

class NetemPorts {
 public:
  virtual ~NetemPorts() = default;
  virtual void uplink(const HeadingMessage& sample) = 0;
  virtual void loopback(const HeadingMessage& sample) = 0;
  virtual void downlink(const CommandMessage& command) = 0;
  virtual void marker(MarkerSource link, const StepPromise& promise) = 0;
  virtual void link_config(const LinkConfig& config) = 0;
  virtual void stats(LinkId link, TimeNs t, const LinkStats& stats) = 0;
  virtual void event(const Event& event) = 0;
  // One row per offer: what the emulated network did to it (the delay histograms).
  virtual void offered(TimeNs /*stamp*/, LinkId /*link*/, int /*fate*/, TimeNs /*network_delay*/) {}
};

class NetemNode {
 public:
  NetemNode(const Scenario& scenario, NetemPorts& ports);

  std::uint32_t robot_id() const { return id_; }
  const Scenario& scenario() const { return scenario_; }
  // The link configuration (a state topic: late joiners get the newest).
  void announce() { ports_.link_config(config_); }

  // Samples from the robot and the operator, at `received` on the run's clock (lockstep:
  // their stamp). Real time: nothing counts before the run has started. Samples naming
  // another robot are counted and dropped.
  void on_raw_heading(const HeadingMessage& m, TimeNs received);
  void on_raw_command(const CommandMessage& m, TimeNs received);
  void on_marker(const MarkerMessage& m);  // the robot's and the operator's promises

  // Lockstep: release what the sources' promises decided and promise it onward.
  void advance_lockstep();
  bool lockstep_finished() const { return robot_.finished() && operator_.finished(); }
  std::string describe_unfinished() const;  // for a stall message

  // Real time. The robot's announcement starts the service: its epoch goes into the
  // link configuration (a robot restarted during the run joins it). `now`: run time at
  // the announcement (> 0: the netem joined late). Returns true the first time.
  bool on_run_start(const RunStart& start, TimeNs now);
  bool started() const { return epoch_.has_value(); }
  TimeNs epoch() const { return *epoch_; }
  // When to wake next [run time], nullopt once everything is served.
  std::optional<TimeNs> next_wake(TimeNs now) const;
  // Releases what is due at `now` [run time]; `clock` reads the run time after each
  // write, for the release-error statistics. Periodic statistics when due.
  void advance_realtime(TimeNs now, const std::function<TimeNs()>& clock);

  // The final statistics (stamped at the run's end or later: readers tell them apart).
  void finish(TimeNs t);
  NetemSummary summary() const;
  std::uint64_t foreign_samples() const { return foreign_; }
  NetemLinks& links() { return links_; }

 private:
  template <typename Message>
  bool ours(const Message& m);
  template <typename Offered>
  void log(LinkId link, TimeNs stamp, const Offered& o);
  void release_headings(PlayoutBuffer<HeadingSample>& link, bool to_uplink, TimeNs now,
                        const std::function<TimeNs()>* clock);
  void release_commands(TimeNs now, const std::function<TimeNs()>* clock);
  void publish_stats(TimeNs t);

  Scenario scenario_;
  NetemPorts& ports_;
  NetemLinks links_;
  std::uint32_t id_;
  LinkConfig config_;
  // Lockstep.
  Upstream robot_, operator_;
  TimeNs robot_done_, operator_done_;
  // Real time.
  std::optional<TimeNs> epoch_;
  std::optional<ServeSchedule> schedule_;
  ClockOffset offset_;
  std::optional<double> joined_at_;
  std::uint64_t uplink_sent_ = 0, loopback_sent_ = 0, downlink_sent_ = 0, foreign_ = 0;
  std::vector<PlayoutBuffer<HeadingSample>::Released> released_headings_;
  std::vector<PlayoutBuffer<CommandMessage>::Released> released_commands_;
};

}  // namespace ddmr::core
