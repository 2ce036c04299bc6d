#include "core/control/signals.hpp"

namespace ddmr::core {

DelayedHeading delayed_heading(const HeadingHistory& history, TimeNs now, HoldOrder order) {
  const HeadingHistory::Entry* previous = nullptr;
  const HeadingHistory::Entry* latest = history.latest_usable(now, &previous);
  if (latest == nullptr) {
    const HeadingSample& rest = history.before_first();
    return DelayedHeading{rest.phi, rest.phi_rate, 0.0, std::nullopt};
  }
  double phi_ddot = 0.0;
  if (previous != nullptr) {
    phi_ddot = (latest->payload.phi_rate - previous->payload.phi_rate) / to_seconds(latest->stamp - previous->stamp);
  }
  const double age = to_seconds(now - history.delay() - latest->stamp);
  const Extrapolated e = extrapolate(latest->payload.phi, latest->payload.phi_rate, phi_ddot, age, order);
  return DelayedHeading{e.value, e.rate, phi_ddot, latest->stamp};
}

HeldCommand held_command(const CommandHistory& history, TimeNs now, HoldOrder order) {
  const CommandHistory::Entry* latest = history.latest_usable(now);
  if (latest == nullptr) {
    const CommandSample& rest = history.before_first();
    return HeldCommand{rest.w1, rest.w2_tilde};
  }
  const CommandSample& c = latest->payload;
  const double age = to_seconds(now - history.delay() - latest->stamp);
  return HeldCommand{c.w1, extrapolate(c.w2_tilde, c.w2_tilde_rate, c.w2_tilde_acc, age, order).value};
}

}  // namespace ddmr::core
