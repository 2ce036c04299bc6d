#include "core/safety/safe_mode.hpp"

#include <algorithm>
#include <cmath>

#include "core/base/config_error.hpp"

namespace ddmr::core {

void SafetyParams::validate() const {
  require(std::isfinite(voltage_limit) && voltage_limit > 0.0, "voltage_limit", "must be a finite voltage > 0 V",
          voltage_limit);
  validate_within("screen", [&] { screen.validate(); });
  validate_within("watchdog", [&] { watchdog.validate(); });
  require(std::isfinite(stop_deceleration) && stop_deceleration > 0.0, "stop_deceleration",
          "must be a finite deceleration > 0 m/s^2", stop_deceleration);
  require(std::isfinite(reengage_time) && reengage_time > 0.0 && reengage_time <= 60.0, "reengage_time",
          "must be a time in (0, 60] s", reengage_time);
  require(std::isfinite(heading_hold_rate) && heading_hold_rate > 0.0, "heading_hold_rate",
          "must be a finite rate > 0 1/s", heading_hold_rate);
}

HoldGains hold_gains(const SafetyParams& params, const HeadingLayerGains& layer2) {
  const double p = params.heading_hold_rate, l12 = layer2.lambda12, l02 = layer2.lambda02;
  require(p > 0.0 && 2.0 * p < l12, "safety.heading_hold_rate",
          "must be in (0, lambda12 / 2 = " + std::to_string(l12 / 2.0) + ") 1/s", p);
  // (s + p)^2 (s + q) = s^3 + (2p + q) s^2 + (p^2 + 2pq) s + p^2 q with 2p + q = lambda12.
  const double q = l12 - 2.0 * p;
  return HoldGains{p * p * q / l02, (p * p + 2.0 * p * q) / l02 - 1.0};
}

namespace {
const SafetyParams& validated(const SafetyParams& p) {
  p.validate();
  return p;
}
}  // namespace

SafeMode::SafeMode(const SafetyParams& params, const HeadingLayerGains& layer2, RobotMode initial, TimeNs start)
    : params_(validated(params)), hold_(hold_gains(params, layer2)), watchdog_(params.watchdog, initial, start) {}

void SafeMode::enter_stop(const Inputs& in) {
  stop_w1_ = last_w1_;
  // w2 = held - r1 phi' - r0 phi equals the last w2 now, so it does not jump.
  held_ = last_w2_ + hold_.r1 * in.phi_rate + hold_.r0 * in.phi;
}

SafeMode::Output SafeMode::step(TimeNs t, const Inputs& in) {
  if (!started_) {
    started_ = true;
    last_t_ = t;
    // A robot that starts stopping (joined a run) stops from its own state.
    last_w1_ = mode() == RobotMode::kClosedLoop ? in.w1 : in.v;
    last_w2_ = mode() == RobotMode::kClosedLoop ? in.w2 : 0.0;
    if (mode() != RobotMode::kClosedLoop) enter_stop(in);
  }
  const double dt = to_seconds(t - last_t_);
  last_t_ = t;

  const bool in_stop = mode() == RobotMode::kStopping || mode() == RobotMode::kStopped;
  Output out{0.0, 0.0, watchdog_.update(t, in.late, in_stop && stop_w1_ == 0.0, in.refusal)};
  if (out.transition) {
    const RobotMode from = out.transition->from, to = out.transition->to;
    if (to == RobotMode::kStopping) enter_stop(in);
    if (to == RobotMode::kClosedLoop && (from == RobotMode::kStopping || from == RobotMode::kStopped)) {
      engaged_at_ = t;
      offset_w1_ = last_w1_ - in.w1;
      offset_w2_ = last_w2_ - in.w2;
    }
  }

  switch (mode()) {
    case RobotMode::kClosedLoop:
    case RobotMode::kGrace: {
      const double decay = std::exp(-to_seconds(t - engaged_at_) / params_.reengage_time);
      out.w1 = in.w1 + offset_w1_ * decay;
      out.w2 = in.w2 + offset_w2_ * decay;
      break;
    }
    case RobotMode::kStopping:
    case RobotMode::kStopped: {
      const double step = params_.stop_deceleration * dt;
      stop_w1_ = std::abs(stop_w1_) <= step ? 0.0 : stop_w1_ - std::copysign(step, stop_w1_);
      out.w1 = stop_w1_;
      out.w2 = held_ - hold_.r1 * in.phi_rate - hold_.r0 * in.phi;
      break;
    }
  }
  last_w1_ = out.w1;
  last_w2_ = out.w2;
  return out;
}

}  // namespace ddmr::core
