#pragma once
// The operator's outer layer (docs/theory.md §4.4, §6.3): w2_tilde = k1 psi5 + k2 psi6 + g, with
// the precompensator g = c [p0(d/dt) y_m(t) + p1(d/dt) y_m(t - tau)] realised exactly from
// the reference model's state, for an orientation command r held between ticks.
#include "core/design/design.hpp"
#include "core/math/linear_model.hpp"
#include "core/model/reference_model.hpp"
#include "core/control/signals.hpp"

namespace ddmr::core {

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
  // how the robot holds the commands, hence which derivatives they must carry.
  OuterLayer(const DesignParams& design, const ReferenceModel& model, TimeNs tau_total, double initial_heading,
             HoldOrder command_hold = HoldOrder::kSecond);

  // One tick at t (non-decreasing): r and w1 are the commands in force from t on,
  // psi the delayed heading seen at t.
  OuterLayerOutput step(TimeNs t, double r, double w1, const DelayedHeading& psi);

  // y_m at an instant not after the latest tick (exact).
  double model_output_at(TimeNs t) const { return trajectory_.output_at(t); }
  const DesignGains& gains() const { return gains_; }
  TimeNs tau_total() const { return tau_total_; }

 private:
  // c [p0(D) y_m + p1(D) y_m(-tau)] differentiated `extra` more times.
  double precompensator(const SampledTrajectory::Point& now, const SampledTrajectory::Point& delayed,
                        int extra) const;

  DesignGains gains_;
  HoldOrder command_hold_;
  const ReferenceModel& model_;
  Polynomial p0_, p1_;
  TimeNs tau_total_;
  SampledTrajectory trajectory_;
  SampledTrajectory::Point now_, delayed_;  // each tick's model states, reused (no allocation per tick)
  TimeNs last_tick_ = 0;
  bool ticked_ = false;
};

}  // namespace ddmr::core
