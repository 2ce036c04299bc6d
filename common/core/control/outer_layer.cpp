#include "core/control/outer_layer.hpp"

#include <stdexcept>
#include <string>

namespace ddmr::core {

Precompensator::Precompensator(const DesignParams& design, const ReferenceModel& model)
    : model_(model), p0_(characteristic_p0(design)), p1_(characteristic_p1(design)), c_(derive_gains(design).c) {}

double Precompensator::value(const Eigen::VectorXd& x_now, double r_now, const Eigen::VectorXd& x_delayed,
                             double r_delayed, int extra) const {
  double sum = 0.0;
  const auto& c0 = p0_.coefficients();
  const auto& c1 = p1_.coefficients();
  for (std::size_t i = 0; i < c0.size(); ++i) {
    sum += c0[i] * model_.output_derivative(x_now, r_now, static_cast<int>(i) + extra);
  }
  for (std::size_t i = 0; i < c1.size(); ++i) {
    sum += c1[i] * model_.output_derivative(x_delayed, r_delayed, static_cast<int>(i) + extra);
  }
  return c_ * sum;
}

namespace {
ModelPoint carried(const SampledTrajectory::Point& p) {
  ModelPoint m;
  m.order = static_cast<int>(p.x.size());
  for (int i = 0; i < m.order; ++i) m.x[static_cast<std::size_t>(i)] = p.x(i);
  m.input = p.input;
  return m;
}
}  // namespace

OuterLayer::OuterLayer(const DesignParams& design, const ReferenceModel& model, TimeNs tau_total,
                       double initial_heading, HoldOrder command_hold, bool carry_model_points)
    : gains_(derive_gains(design)),
      command_hold_(command_hold),
      carry_model_points_(carry_model_points),
      model_(model),
      precompensator_(design, model),
      tau_total_(tau_total),
      trajectory_(model.realization(), initial_heading / model.dc_gain()) {
  if (tau_total < 0) throw std::invalid_argument("OuterLayer: tau_total must be >= 0");
  if (carry_model_points && model.realization().order() > kMaxCarriedModelOrder) {
    throw std::invalid_argument("OuterLayer: a command carries a reference model of order at most " +
                                std::to_string(kMaxCarriedModelOrder));
  }
}

OuterLayerOutput OuterLayer::step(TimeNs t, double r, double w1, const DelayedHeading& psi) {
  if (ticked_ && t < last_tick_) throw std::invalid_argument("OuterLayer::step: time went backwards");
  ticked_ = true;
  last_tick_ = t;
  trajectory_.advance(t, r);
  trajectory_.at(t, now_);
  trajectory_.at(t - tau_total_, delayed_);
  const SampledTrajectory::Point& now = now_;
  // Keep what the next ticks (t - tau onwards) and model_output_at(t - tau_down) need.
  trajectory_.forget_before(t - tau_total_);

  OuterLayerOutput out{};
  out.r = r;
  out.y_m = model_.output_derivative(now.x, now.input, 0);
  out.g = precompensator(0);
  out.g_rate = precompensator(1);
  out.g_acc = precompensator(2);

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
    out.command.w2_tilde_jerk = k1 * psi.phi_jerk + k2 * psi.phi_snap + precompensator(3);
    out.command.w2_tilde_snap = k1 * psi.phi_snap + precompensator(4);
  }
  if (carry_model_points_) {
    out.command.reference_now = carried(now_);
    out.command.reference_delayed = carried(delayed_);
  }
  out.command.heading_stamp = psi.stamp;
  return out;
}

}  // namespace ddmr::core
