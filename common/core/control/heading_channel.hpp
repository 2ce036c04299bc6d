#pragma once
// The heading channel that layer 1 makes of the robot, y2''' + lambda12 y2'' + lambda02 y2'
// = lambda02 w2, with w2 held over each inner step: exact zero-order-hold steps of its
// state (phi, phi', phi''). The rebuilds of the loop-back (on the robot) and of the uplink
// (on the operator) move a heading sample forward through it.
#include <Eigen/Core>

#include "core/base/time.hpp"
#include "core/control/signals.hpp"
#include "core/design/design.hpp"

namespace ddmr::core {

class HeadingChannel {
 public:
  using State = Eigen::Vector3d;  // phi [rad], phi' [rad/s], phi'' [rad/s^2]

  // inner [ns]: the robot's inner period, even and > 0 (the midpoint scheme evaluates at
  // half of it). Throws std::invalid_argument otherwise.
  HeadingChannel(const HeadingLayerGains& gains, TimeNs inner);

  // The state dt later under w2 held. A whole or a half inner period allocates nothing;
  // other spans compute their step.
  State step(const State& z, TimeNs dt, double w2) const;

  TimeNs inner() const { return inner_; }

 private:
  Eigen::Matrix3d A_;
  Eigen::Vector3d B_;
  TimeNs inner_;
  Eigen::Matrix3d phi_full_, phi_half_;
  Eigen::Vector3d gamma_full_, gamma_half_;
};

// A channel state as the delayed heading layer 2 uses (psi5, psi6, phi''), from the
// sample stamped `anchor`.
inline DelayedHeading as_delayed_heading(const HeadingChannel::State& z, TimeNs anchor) {
  DelayedHeading d;
  d.psi5 = z[0];
  d.psi6 = z[1];
  d.phi_ddot = z[2];
  d.stamp = anchor;
  return d;
}

}  // namespace ddmr::core
