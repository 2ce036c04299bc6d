#pragma once
// What crosses the network, as plain structs (the DDS layer converts to and from
// its IDL types). Each carries what its consumer's hold needs.
#include <optional>

#include "core/control/delay_history.hpp"
#include "core/base/time.hpp"

namespace ddmr::core {

// The remote orientation sensor's sample, stamped when it was taken.
struct HeadingSample {
  double phi = 0.0;       // [rad]
  double phi_rate = 0.0;  // [rad/s]
  double phi_acc = 0.0;   // [rad/s^2] the sensor's angular acceleration (for the fourth-order hold)
};

// The operator's command, stamped at the operator tick that computed it. w2_tilde is
// carried with its first two time derivatives so the robot can hold it to second
// order between commands (docs/theory.md §9.2, schemes.command_hold).
struct CommandSample {
  double w1 = 0.0;             // [m/s] linear-velocity command
  double w2_tilde = 0.0;       // [rad] heading command of the outer layer
  double w2_tilde_rate = 0.0;  // [rad/s]
  double w2_tilde_acc = 0.0;   // [rad/s^2]
  // The stamp of the uplink heading sample the operator computed it from (none before
  // the first): lets the robot see that the operator is flying blind.
  std::optional<TimeNs> heading_stamp;
  double w2_tilde_jerk = 0.0;  // [rad/s^3] (for the fourth-order hold)
  double w2_tilde_snap = 0.0;  // [rad/s^4] (for the fourth-order hold)
};

// A consumer's view of the delayed heading: psi5 = phi(t - tau), psi6 = phi'(t - tau),
// and the estimate of phi''(t - tau) it used.
struct DelayedHeading {
  double psi5 = 0.0;       // [rad]
  double psi6 = 0.0;       // [rad/s]
  double phi_ddot = 0.0;   // [rad/s^2], from the two latest samples (0 if fewer)
  double phi_jerk = 0.0;   // [rad/s^3], fourth order only: from the latest samples' phi_acc
  double phi_snap = 0.0;   // [rad/s^4], fourth order only
  std::optional<TimeNs> stamp;  // of the sample extrapolated from (none: the value before the first)
};

using HeadingHistory = DelayHistory<HeadingSample>;
using CommandHistory = DelayHistory<CommandSample>;

// phi(now - delay) from the latest usable sample, extrapolated to `order`; phi'' is
// estimated from the rates of the two latest usable samples.
DelayedHeading delayed_heading(const HeadingHistory& history, TimeNs now, HoldOrder order);

struct HeldCommand {
  double w1;        // [m/s]
  double w2_tilde;  // [rad]
};
HeldCommand held_command(const CommandHistory& history, TimeNs now, HoldOrder order);

}  // namespace ddmr::core
