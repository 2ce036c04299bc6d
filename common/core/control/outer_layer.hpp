#pragma once
// The operator's outer layer (docs/theory.md §4.4, §6.3): w2_tilde = k1 psi5 + k2 psi6 + g, with
// the precompensator g = c [p0(d/dt) y_m(t) + p1(d/dt) y_m(t - tau)] realised exactly from
// the reference model's state, for an orientation command r held between ticks.
#include "core/design/design.hpp"
#include "core/math/linear_model.hpp"
#include "core/model/reference_model.hpp"
#include "core/control/signals.hpp"

namespace ddmr::core {

// g = c [p0(d/dt) y_m(t) + p1(d/dt) y_m(t - tau)] from the reference model's state at t
// and at t - tau, each with the input r in force there (held: r' = 0). A linear function
// of the two states, so whoever has them has g exactly: the operator, and the robot that
// rebuilds commands (CommandRebuild).
class Precompensator {
 public:
  Precompensator(const DesignParams& design, const ReferenceModel& model);
  // g differentiated `extra` more times (0..4). No allocation.
  double value(const Eigen::VectorXd& x_now, double r_now, const Eigen::VectorXd& x_delayed, double r_delayed,
               int extra = 0) const;
  const ReferenceModel& model() const { return model_; }

 private:
  ReferenceModel model_;
  Polynomial p0_, p1_;
  double c_;
};

struct OuterLayerOutput {
  CommandSample command;  // what is sent to the robot
  double r;               // [rad] orientation command in force from this tick on
  double y_m;             // [rad] model output at this tick
  double g, g_rate, g_acc;  // precompensator output and its derivatives
};

class OuterLayer {
 public:
  // tau_total [ns] = tau_up + tau_down, the delay every feedback path sees. The model
  // starts at rest with output `initial_heading` (the operating point). `command_hold`:
  // how the robot holds the commands, hence which derivatives they must carry;
  // `carry_model_points`: whether they also carry the reference model's state at the tick
  // and tau before it (the model-based downlink's).
  OuterLayer(const DesignParams& design, const ReferenceModel& model, TimeNs tau_total, double initial_heading,
             HoldOrder command_hold = HoldOrder::kSecond, bool carry_model_points = false);

  // One tick at t (non-decreasing): r and w1 are the commands in force from t on,
  // psi the delayed heading seen at t.
  OuterLayerOutput step(TimeNs t, double r, double w1, const DelayedHeading& psi);

  // y_m at an instant not after the latest tick (exact).
  double model_output_at(TimeNs t) const { return trajectory_.output_at(t); }
  const DesignGains& gains() const { return gains_; }
  TimeNs tau_total() const { return tau_total_; }

 private:
  double precompensator(int extra) const {  // at this tick's model points
    return precompensator_.value(now_.x, now_.input, delayed_.x, delayed_.input, extra);
  }

  DesignGains gains_;
  HoldOrder command_hold_;
  bool carry_model_points_;
  const ReferenceModel& model_;
  Precompensator precompensator_;
  TimeNs tau_total_;
  SampledTrajectory trajectory_;
  SampledTrajectory::Point now_, delayed_;  // each tick's model states, reused (no allocation per tick)
  TimeNs last_tick_ = 0;
  bool ticked_ = false;
};

}  // namespace ddmr::core
