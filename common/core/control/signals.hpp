#pragma once
// What crosses the network, as plain structs (the DDS layer converts to and from
// its IDL types). Each carries what its consumer's hold needs.
#include <array>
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

// A point of the reference model's trajectory, as a command carries it: fixed capacity,
// so that a command is copied without allocating.
inline constexpr int kMaxCarriedModelOrder = 8;
inline constexpr int kCarriedInputChanges = 4;
struct InputChange {
  TimeNs after = 0;    // [ns] > 0 past the point's instant
  double input = 0.0;  // [rad] the reference r in force from then on
};
struct ModelPoint {
  std::array<double, kMaxCarriedModelOrder> x{};  // the state; the first `order` entries count
  int order = 0;
  double input = 0.0;  // [rad] the reference r in force there
  // The input's next steps (at most kCarriedInputChanges, in increasing `after`) over as
  // long as the robot may rebuild from this command, as far as the operator knows them: a
  // lost or late command then costs nothing at a step of r.
  std::array<InputChange, kCarriedInputChanges> changes{};
  int change_count = 0;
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
  // The reference model at the stamp and tau before it, for the model-based downlink
  // (schemes.downlink_hold: model): g is a linear function of the two, so the robot
  // moves g on exactly between commands. Empty (order 0) for the other holds.
  ModelPoint reference_now{}, reference_delayed{};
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
