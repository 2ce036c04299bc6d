#pragma once
// The operator's command rebuilt by the robot between commands (schemes.downlink_hold:
// model; docs/holds.md, "Model-based downlink").
//
// The operator computed w2~ = k1 psi5 + k2 psi6 + g at its tick c from the heading
// phi(c - tau_up) it received. The robot needs w2~ at the later instants at - tau_down of
// its inner steps, and it knows how each term has moved since:
//  - the heading part: its own loop-back heading at `at` is phi(at - tau), the very signal
//    the operator's psi is, tau_down later. It adds k1 and k2 times the change of its
//    loop-back heading since the command's instant (at = c + tau_down);
//  - g: a linear function of the reference model's state at c and at c - tau (with the
//    inputs r in force there), which the command carries with the inputs' next steps; the
//    robot moves both states on exactly.
//
//   w2~(at) = w2~(c) + k1 [psi5(at) - psi5(c + tau_down)] + k2 [psi6(at) - psi6(c + tau_down)]
//             + g(at - tau_down) - g(c)
//
// The operator's value stays the anchor: an error in the heading the operator used stays
// in w2~ as an offset, it is not replaced by the robot's own view. With an exact
// loop-back heading the rebuild is exact whatever the span (a lost command costs
// nothing), but for a step of r that the command could not announce (beyond the
// watchdog's overdue time, past kCarriedInputChanges steps, or not known to the operator).
#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "core/base/time.hpp"
#include "core/control/outer_layer.hpp"
#include "core/control/signals.hpp"
#include "core/math/linear_model.hpp"

namespace ddmr::core {

class CommandRebuild {
 public:
  // k1 [-], k2 [s]: the outer layer's gains; g: the operator's precompensator.
  // tau_down [ns] >= 0: the downlink hold. inner [ns] > 0: the spacing of the robot's
  // evaluation instants. memory [ns] >= 0: how late after its instant a command can still
  // find its base (the loop-back heading at c + tau_down) in the record. Throws
  // std::invalid_argument otherwise, or for a model above kMaxCarriedModelOrder.
  CommandRebuild(double k1, double k2, const Precompensator& g, TimeNs tau_down, TimeNs inner, TimeNs memory);

  // The loop-back heading layer 2 uses at `at`. Once per inner step (at advancing by
  // `inner`), before w2_tilde() of the same step.
  void record(TimeNs at, const DelayedHeading& psi);

  // w2~ at `at` from the newest usable command (stamp c, c + tau_down <= at). No
  // allocation once the steps it needs are known (the first calls; a step of r off the
  // inner grid adds its own).
  double w2_tilde(TimeNs at, TimeNs stamp, const CommandSample& command);

  // Commands only partly rebuilt, each counted once:
  // - first used so late that their base had left the record: their heading increments
  //   start from their first use (in closed loop this needs a command later than
  //   `memory`, which the watchdog does not let pass);
  // - carrying a reference model of another order than the robot's (an operator with
  //   another design, which the design agreement refuses): g is held at the command's.
  std::uint64_t late_bases() const { return late_bases_; }
  std::uint64_t foreign_models() const { return foreign_models_; }

 private:
  struct Recorded {
    double psi5, psi6, phi_ddot;
  };
  // The loop-back heading at the robot's instant b, from the recorded step nearest to it
  // (Taylor over at most an inner period); false if b is older than the record.
  bool heading_at(TimeNs b, double& psi5, double& psi6) const;
  // One model point moved on with its input's steps.
  struct Moving {
    Eigen::VectorXd x;
    double input = 0.0;
    int next_change = 0;
  };
  void move(Moving& m, const ModelPoint& carried, TimeNs from, TimeNs to);  // times relative to the stamp
  const ZohDiscretization& step_over(TimeNs dt);  // cached by span
  void anchor(TimeNs stamp, const CommandSample& c);

  double k1_, k2_;
  Precompensator g_;
  TimeNs tau_down_, inner_;

  std::vector<Recorded> ring_;
  TimeNs origin_ = 0;          // the first recorded instant
  std::int64_t newest_ = -1;   // index (from origin) of the newest recorded step
  Recorded latest_{};

  // The command in use: its stamp, the heading base, and the reference model's two
  // states moved on to cursor_ (on the command's inner grid).
  bool anchored_ = false;
  bool model_usable_ = false;
  TimeNs anchor_stamp_ = 0;
  double base5_ = 0.0, base6_ = 0.0, g_anchor_ = 0.0;
  TimeNs cursor_ = 0;  // relative to the stamp, on the inner grid
  Moving now_, delayed_, now_rest_, delayed_rest_;
  Eigen::VectorXd scratch_;
  struct CachedStep {
    TimeNs dt = -1;
    ZohDiscretization zoh;
  };
  std::array<CachedStep, 4> steps_;  // the few spans that recur (whole, remainder, around steps of r)
  std::size_t next_evicted_ = 0;

  std::uint64_t late_bases_ = 0, foreign_models_ = 0;
};

}  // namespace ddmr::core
