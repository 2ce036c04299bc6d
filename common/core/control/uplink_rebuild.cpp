#include "core/control/uplink_rebuild.hpp"

#include <stdexcept>

namespace ddmr::core {

void UplinkRebuildParams::validate() const {
  if (inner <= 0 || inner % 2 != 0) throw std::invalid_argument("uplink rebuild: needs an even inner period > 0");
  if (tau_up < 0 || tau_down < 0 || tau_up + tau_down < inner) {
    throw std::invalid_argument("uplink rebuild: needs holds >= 0 whose sum is at least one inner period");
  }
  if (operator_period <= 0) throw std::invalid_argument("uplink rebuild: needs an operator period > 0");
  if (evaluation_offset != 0 && 2 * evaluation_offset != inner) {
    throw std::invalid_argument("uplink rebuild: the evaluation offset is 0 or half the inner period");
  }
}

namespace {
const UplinkRebuildParams& validated(const UplinkRebuildParams& p) {
  p.validate();
  return p;
}
}  // namespace

UplinkRebuild::UplinkRebuild(const UplinkRebuildParams& params, const Precompensator& g)
    : p_(validated(params)),
      channel_(p_.layer2, p_.inner),
      // The mirror looks a command's base up as soon as the command is due, and the
      // operator sent it at least tau earlier: a period of memory is plenty.
      mirror_(p_.k1, p_.k2, g, p_.tau_down, p_.inner, p_.operator_period + p_.inner),
      sent_(p_.tau_down, CommandSample{}),
      ring_(static_cast<std::size_t>((p_.tau_up + p_.tau_down) / p_.inner + 4), State::Zero()) {}

void UplinkRebuild::sent(TimeNs stamp, const CommandSample& command) { sent_.insert(stamp, command); }

std::size_t UplinkRebuild::ring_index(TimeNs grid_time) const {
  // Floor modulo: a time before the run (a stamp < 0, which the screens reject, but the
  // rebuild must not trust them) still maps into the ring.
  const auto size = static_cast<std::int64_t>(ring_.size());
  const std::int64_t k = (grid_time / p_.inner) % size;
  return static_cast<std::size_t>(k < 0 ? k + size : k);
}

UplinkRebuild::State& UplinkRebuild::slot(TimeNs grid_time) { return ring_[ring_index(grid_time)]; }

UplinkRebuild::State UplinkRebuild::trajectory_at(TimeNs theta) const {
  if (!started_ || theta < start_) return State(p_.resting.phi, p_.resting.phi_rate, 0.0);
  const TimeNs grid = floor_to_grid(theta, p_.inner);
  const State& z = ring_[ring_index(grid)];
  // Within an inner step (at most half of one: the evaluation offset): Taylor, exact to O(h^3).
  const double d = to_seconds(theta - grid);
  return State(z[0] + d * (z[1] + 0.5 * d * z[2]), z[1] + d * z[2], z[2]);
}

double UplinkRebuild::w2_of_step(TimeNs step_start) {
  if (w2_step_ == step_start) return w2_cached_;
  // What the robot's layer 2 did over this step: its loop-back heading is this
  // trajectory tau earlier (already built: tau >= one inner period), its w2~ the rebuild
  // of the newest command it had.
  const TimeNs at = step_start + p_.evaluation_offset;
  const State psi = trajectory_at(at - p_.tau_up - p_.tau_down);
  DelayedHeading loopback;
  loopback.psi5 = psi[0];
  loopback.psi6 = psi[1];
  loopback.phi_ddot = psi[2];
  mirror_.record(at, loopback);
  const CommandHistory::Entry* command = sent_.latest_usable(at);
  const double w2_tilde = command ? mirror_.w2_tilde(at, command->stamp, command->payload) : p_.resting_w2_tilde;
  sent_.forget_before(at);
  w2_step_ = step_start;
  w2_cached_ = -p_.layer2.rho1 * psi[1] - p_.layer2.rho0 * psi[0] + p_.layer2.kappa * w2_tilde;
  return w2_cached_;
}

void UplinkRebuild::advance_to(TimeNs grid) {
  while (cursor_ < grid) {
    z_ = channel_.step(z_, p_.inner, w2_of_step(cursor_));
    cursor_ += p_.inner;
    slot(cursor_) = z_;
  }
}

DelayedHeading UplinkRebuild::at(TimeNs tick, const HeadingHistory::Entry* newest) {
  if (newest == nullptr) {
    return DelayedHeading{p_.resting.phi, p_.resting.phi_rate, 0.0, 0.0, 0.0, std::nullopt};
  }
  if (!started_ || newest->stamp > newest_seen_) {
    newest_seen_ = newest->stamp;
    // Stamps lie on the inner grid (the sensor period is a multiple of the inner one).
    if (!started_) {
      started_ = true;
      start_ = cursor_ = newest->stamp;
    } else {
      advance_to(newest->stamp);  // the old trajectory up to the new anchor: tau later it is psi
    }
    if (newest->stamp == cursor_) {
      anchor_stamp_ = newest->stamp;
      z_ = State(newest->payload.phi, newest->payload.phi_rate, newest->payload.phi_acc);
      slot(cursor_) = z_;
    } else {
      ++late_samples_;
    }
  }
  const TimeNs target = tick - p_.tau_up;
  const TimeNs grid = floor_to_grid(target, p_.inner);
  if (grid > cursor_) advance_to(grid);
  const State z = target > cursor_ ? channel_.step(z_, target - cursor_, w2_of_step(cursor_)) : z_;
  return as_delayed_heading(z, anchor_stamp_);
}

}  // namespace ddmr::core
