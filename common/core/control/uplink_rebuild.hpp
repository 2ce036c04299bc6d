#pragma once
// The uplink heading rebuilt by the operator between samples (schemes.uplink_hold: model;
// docs/holds.md, "Model-based uplink").
//
// At each tick c the operator needs phi(c - tau_up), from uplink samples that come at the
// sensor's rate and may be lost. The robot's heading obeys the heading channel of layer 1,
// driven by layer 2's w2 = -rho1 psi6 - rho0 psi5 + kappa w2~, and the operator has every
// term of that w2:
//  - psi = phi(t - tau) is older heading: the trajectory this rebuild itself built, tau
//    earlier;
//  - w2~ is the robot's rebuild of the operator's own commands (the model-based downlink),
//    which it mirrors with the commands it sent.
// So it moves the newest uplink sample forward through the channel with that w2, and keeps
// the trajectory it builds. The sample stays the anchor: each new one restarts the
// trajectory at its own value, so nothing accumulates. Exact while the robot is the model
// and no command is lost on the downlink (then the robot used an older command's rebuild,
// which differs only by what the operator's headings got wrong).
#include <cstdint>
#include <optional>
#include <vector>

#include "core/base/time.hpp"
#include "core/control/command_rebuild.hpp"
#include "core/control/heading_channel.hpp"
#include "core/control/signals.hpp"

namespace ddmr::core {

struct UplinkRebuildParams {
  HeadingLayerGains layer2;
  double k1 = 0.0, k2 = 0.0;     // the outer layer's gains [-], [s]
  TimeNs tau_up = 0, tau_down = 0;  // the link holds [ns]; tau_up + tau_down >= inner
  TimeNs inner = 0;              // the robot's inner period [ns], even
  TimeNs operator_period = 0;    // [ns] > 0
  TimeNs evaluation_offset = 0;  // where in its inner step the robot evaluates layer 2: 0 or inner / 2
  HeadingSample resting;         // the heading before the run (and before the first sample)
  double resting_w2_tilde = 0.0; // the robot's w2~ before its first command [rad]
  void validate() const;         // throws std::invalid_argument
};

class UplinkRebuild {
 public:
  UplinkRebuild(const UplinkRebuildParams& params, const Precompensator& g);

  // phi, phi', phi'' at tick - tau_up from the newest usable uplink sample (none: the
  // resting heading). Ticks do not go back. No allocation once running.
  DelayedHeading at(TimeNs tick, const HeadingHistory::Entry* newest);

  // Each command the operator sent, in order: the robot's w2~ is rebuilt from them.
  void sent(TimeNs stamp, const CommandSample& command);

  // Samples that arrived after the rebuild had moved past their stamp (real time, out of
  // order): they are not used.
  std::uint64_t late_samples() const { return late_samples_; }

 private:
  using State = HeadingChannel::State;
  void advance_to(TimeNs grid);           // the trajectory, whole inner steps up to `grid`
  double w2_of_step(TimeNs step_start);   // the robot's w2 over [step_start, + inner)
  State trajectory_at(TimeNs theta) const;  // phi, phi', phi'' at theta <= cursor
  std::size_t ring_index(TimeNs grid_time) const;
  State& slot(TimeNs grid_time);

  UplinkRebuildParams p_;
  HeadingChannel channel_;
  CommandRebuild mirror_;
  CommandHistory sent_;
  std::vector<State> ring_;  // the trajectory on the inner grid, the last tau and a few steps

  bool started_ = false;
  TimeNs start_ = 0;          // the first anchor's stamp: before it, the resting heading
  TimeNs anchor_stamp_ = 0;   // of the sample the trajectory restarted from last
  TimeNs newest_seen_ = 0;    // the newest stamp looked at (each sample is looked at once)
  TimeNs cursor_ = 0;         // the trajectory is built up to here (on the grid)
  State z_ = State::Zero();   // at cursor_
  std::optional<TimeNs> w2_step_;  // the step whose w2 is cached
  double w2_cached_ = 0.0;
  std::uint64_t late_samples_ = 0;
};

}  // namespace ddmr::core
