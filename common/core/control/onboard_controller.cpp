#include "core/control/onboard_controller.hpp"

#include <algorithm>
#include <cmath>

#include "core/base/config_error.hpp"

namespace ddmr::core {

void InnerTuning::validate() const {
  require(std::isfinite(lambda01) && lambda01 > 0.0, "lambda01", "must be a finite number > 0", lambda01);
  require(std::isfinite(lambda11) && lambda11 > 0.0, "lambda11", "must be a finite number > 0", lambda11);
}

OnboardController::OnboardController(const RobotParams& robot, const InnerTuning& inner,
                                     const HeadingLayerGains& layer2)
    : robot_(robot), inner_(inner), layer2_(layer2), a_(io_coefficients(robot)) {
  robot_.validate();
  inner_.validate();
}

double OnboardController::heading_layer(const DelayedHeading& psi, const HeadingNoise& noise,
                                        double w2_tilde) const {
  return -layer2_.rho1 * (psi.psi6 + noise.psi6) - layer2_.rho0 * (psi.psi5 + noise.psi5) +
         layer2_.kappa * w2_tilde;
}

Voltages OnboardController::decoupling_layer(const WheelMeasurement& m, double w1, double w2) const {
  const double rw = robot_.wheel_radius;
  const double bw = robot_.half_track;
  const double y1 = rw * (m.omega_l + m.omega_r) / 2.0;
  const double y1_dot = rw * (m.omega_l_dot + m.omega_r_dot) / 2.0;
  const double y2_dot = rw * (m.omega_r - m.omega_l) / (2.0 * bw);
  const double y2_ddot = rw * (m.omega_r_dot - m.omega_l_dot) / (2.0 * bw);
  const double l01 = inner_.lambda01, l11 = inner_.lambda11;
  const double l02 = layer2_.lambda02, l12 = layer2_.lambda12;

  // S = u1 + u2 and D = u1 - u2 cancel the nonlinear terms of the I/O relation (a_ij, docs/theory.md §3)
  // and place y1'' + l11 y1' + l01 y1 = l01 w1, y2''' + l12 y2'' + l02 y2' = l02 w2.
  const double S = (l01 * w1 + a_.a13 * y2_dot * y2_ddot + (a_.a11 - l11) * y1_dot +
                    a_.a14 * y2_dot * y2_dot + (a_.a12 - l01) * y1) /
                   a_.a15;
  const double D = (l02 * w2 + a_.a25 * y1_dot * y2_dot + a_.a23 * y1 * y2_ddot + (a_.a21 - l12) * y2_ddot +
                    a_.a24 * y1 * y2_dot + (a_.a22 - l02) * y2_dot) /
                   a_.a26;
  return Voltages{(S + D) / 2.0, (S - D) / 2.0};
}

InnerLoop::InnerLoop(const Plant& model, const OnboardController& controller, InnerLoopScheme scheme,
                     TimeNs period, Voltages initial, double voltage_limit)
    : model_(model),
      controller_(controller),
      scheme_(scheme),
      period_(period),
      last_(initial),
      voltage_limit_(voltage_limit) {
  if (period <= 0 || (scheme == InnerLoopScheme::kMidpointPrediction && period % 2 != 0)) {
    throw ConfigError("rates.inner", "the inner period must be a positive, even number of nanoseconds");
  }
}

TimeNs InnerLoop::evaluation_time(TimeNs t) const {
  return scheme_ == InnerLoopScheme::kMidpointPrediction ? t + period_ / 2 : t;
}

Voltages InnerLoop::step(const PlantState& measured, double w1, double w2) {
  if (scheme_ == InnerLoopScheme::kSampleInstant) {
    last_ = saturate(controller_.decoupling_layer(model_.measure_wheels(measured, WheelTorques{}), w1, w2));
    return last_;
  }
  // With voltages held over the period, the law evaluated at the period's midpoint
  // matches the continuous law to second order. The midpoint state depends on the
  // voltages being computed: the first pass predicts it with the previous voltages
  // (off by O(h), and by much more right after a command step, when they jump); the
  // second with the first pass's, which shrinks the voltage error by a factor of about
  // (a11 - lambda11) h / 2 (0.05 at 10 kHz).
  const double half = to_seconds(period_) / 2.0;
  Voltages u = last_;
  for (int pass = 0; pass < kMidpointPasses; ++pass) {
    const PlantState midpoint = model_.predict_dynamics(measured, u, half);
    u = controller_.decoupling_layer(model_.measure_wheels(midpoint, WheelTorques{}), w1, w2);
  }
  last_ = saturate(u);
  return last_;
}

Voltages InnerLoop::saturate(Voltages u) {
  const double lim = voltage_limit_;
  // A non-finite law output (it cannot arise from screened inputs) is held at zero volts.
  const auto clip = [lim](double v) { return std::isfinite(v) ? std::clamp(v, -lim, lim) : 0.0; };
  const Voltages clipped{clip(u.left), clip(u.right)};
  if (clipped.left != u.left || clipped.right != u.right) ++saturated_;
  return clipped;
}

}  // namespace ddmr::core
