#include "core/control/signals.hpp"

namespace ddmr::core {

DelayedHeading delayed_heading(const HeadingHistory& history, TimeNs now, HoldOrder order) {
  const HeadingHistory::Entry* previous = nullptr;
  const HeadingHistory::Entry* latest = history.latest_usable(now, &previous);
  if (latest == nullptr) {
    const HeadingSample& rest = history.before_first();
    return DelayedHeading{rest.phi, rest.phi_rate, 0.0, 0.0, 0.0, std::nullopt};
  }
  const double age = to_seconds(now - history.delay() - latest->stamp);
  if (order == HoldOrder::kFourth) {
    // The samples carry phi''. The parabola through the three latest phi'' gives phi'''
    // and phi'''' at the latest stamp (divided differences: the stamps need not be
    // evenly spaced, a lost sample leaves a gap), so phi is held to fourth order.
    const double acc = latest->payload.phi_acc;
    double jerk = 0.0, snap = 0.0;
    if (previous != nullptr) {
      const double h1 = to_seconds(latest->stamp - previous->stamp);
      const double d01 = (acc - previous->payload.phi_acc) / h1;
      jerk = d01;
      if (const HeadingHistory::Entry* before = history.usable(now, 2)) {
        const double h2 = to_seconds(previous->stamp - before->stamp);
        const double d12 = (previous->payload.phi_acc - before->payload.phi_acc) / h2;
        const double d012 = (d01 - d12) / (h1 + h2);
        jerk = d01 + d012 * h1;
        snap = 2.0 * d012;
      }
    }
    const Extrapolated e = extrapolate_fourth(latest->payload.phi, latest->payload.phi_rate, acc, jerk, snap, age);
    const Extrapolated acc_now = extrapolate(acc, jerk, snap, age, HoldOrder::kSecond);
    return DelayedHeading{e.value, e.rate, acc_now.value, acc_now.rate, snap, latest->stamp};
  }
  double phi_ddot = 0.0;
  if (previous != nullptr) {
    phi_ddot = (latest->payload.phi_rate - previous->payload.phi_rate) / to_seconds(latest->stamp - previous->stamp);
  }
  const Extrapolated e = extrapolate(latest->payload.phi, latest->payload.phi_rate, phi_ddot, age, order);
  return DelayedHeading{e.value, e.rate, phi_ddot, 0.0, 0.0, latest->stamp};
}

HeldCommand held_command(const CommandHistory& history, TimeNs now, HoldOrder order) {
  const CommandHistory::Entry* latest = history.latest_usable(now);
  if (latest == nullptr) {
    const CommandSample& rest = history.before_first();
    return HeldCommand{rest.w1, rest.w2_tilde};
  }
  const CommandSample& c = latest->payload;
  const double age = to_seconds(now - history.delay() - latest->stamp);
  if (order == HoldOrder::kFourth) {
    return HeldCommand{
        c.w1, extrapolate_fourth(c.w2_tilde, c.w2_tilde_rate, c.w2_tilde_acc, c.w2_tilde_jerk, c.w2_tilde_snap, age)
                  .value};
  }
  return HeldCommand{c.w1, extrapolate(c.w2_tilde, c.w2_tilde_rate, c.w2_tilde_acc, age, order).value};
}

}  // namespace ddmr::core
