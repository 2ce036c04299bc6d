#include "core/control/outer_layer.hpp"

#include <stdexcept>

namespace ddmr::core {

OuterLayer::OuterLayer(const DesignParams& design, const ReferenceModel& model, TimeNs tau_total,
                       double initial_heading, HoldOrder command_hold)
    : gains_(derive_gains(design)),
      command_hold_(command_hold),
      model_(model),
      p0_(characteristic_p0(design)),
      p1_(characteristic_p1(design)),
      tau_total_(tau_total),
      trajectory_(model.realization(), initial_heading / model.dc_gain()) {
  if (tau_total < 0) throw std::invalid_argument("OuterLayer: tau_total must be >= 0");
}

double OuterLayer::precompensator(const SampledTrajectory::Point& now, const SampledTrajectory::Point& delayed,
                                  int extra) const {
  double sum = 0.0;
  const auto& c0 = p0_.coefficients();
  const auto& c1 = p1_.coefficients();
  for (std::size_t i = 0; i < c0.size(); ++i) {
    sum += c0[i] * model_.output_derivative(now.x, now.input, static_cast<int>(i) + extra);
  }
  for (std::size_t i = 0; i < c1.size(); ++i) {
    sum += c1[i] * model_.output_derivative(delayed.x, delayed.input, static_cast<int>(i) + extra);
  }
  return gains_.c * sum;
}

OuterLayerOutput OuterLayer::step(TimeNs t, double r, double w1, const DelayedHeading& psi) {
  if (ticked_ && t < last_tick_) throw std::invalid_argument("OuterLayer::step: time went backwards");
  ticked_ = true;
  last_tick_ = t;
  trajectory_.advance(t, r);
  trajectory_.at(t, now_);
  trajectory_.at(t - tau_total_, delayed_);
  const SampledTrajectory::Point& now = now_;
  const SampledTrajectory::Point& delayed = delayed_;
  // Keep what the next ticks (t - tau onwards) and model_output_at(t - tau_down) need.
  trajectory_.forget_before(t - tau_total_);

  OuterLayerOutput out{};
  out.r = r;
  out.y_m = model_.output_derivative(now.x, now.input, 0);
  out.g = precompensator(now, delayed, 0);
  out.g_rate = precompensator(now, delayed, 1);
  out.g_acc = precompensator(now, delayed, 2);

  const double k1 = gains_.k1, k2 = gains_.k2;
  out.command.w1 = w1;
  out.command.w2_tilde = k1 * psi.psi5 + k2 * psi.psi6 + out.g;
  // d/dt of w2_tilde with psi5' = psi6 and psi6' = phi''. For the fourth-order command
  // hold, also the next two derivatives, with phi''' and phi'''' from the fourth-order
  // heading hold (phi''''' is not known here); the other holds need none of them.
  out.command.w2_tilde_rate = k1 * psi.psi6 + k2 * psi.phi_ddot + out.g_rate;
  out.command.w2_tilde_acc = k1 * psi.phi_ddot + out.g_acc;
  if (command_hold_ == HoldOrder::kFourth) {
    out.command.w2_tilde_acc += k2 * psi.phi_jerk;
    out.command.w2_tilde_jerk = k1 * psi.phi_jerk + k2 * psi.phi_snap + precompensator(now, delayed, 3);
    out.command.w2_tilde_snap = k1 * psi.phi_snap + precompensator(now, delayed, 4);
  }
  out.command.heading_stamp = psi.stamp;
  return out;
}

}  // namespace ddmr::core
