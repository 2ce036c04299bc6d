#include "core/control/heading_channel.hpp"

#include <stdexcept>

#include "core/math/linear_model.hpp"

namespace ddmr::core {
namespace {

// The ZOH step of the 3-state model over dt: exp([[A dt, B dt], [0, 0]]) = [[Phi, Gamma], [0, 1]],
// fixed size (no allocation).
void zoh(const Eigen::Matrix3d& A, const Eigen::Vector3d& B, double dt, Eigen::Matrix3d& Phi, Eigen::Vector3d& Gamma) {
  Eigen::Matrix4d M = Eigen::Matrix4d::Zero();
  M.topLeftCorner<3, 3>() = A * dt;
  M.topRightCorner<3, 1>() = B * dt;
  const Eigen::Matrix4d E = matrix_exponential(M);
  Phi = E.topLeftCorner<3, 3>();
  Gamma = E.topRightCorner<3, 1>();
}

}  // namespace

HeadingChannel::HeadingChannel(const HeadingLayerGains& gains, TimeNs inner) : inner_(inner) {
  if (inner <= 0 || inner % 2 != 0) throw std::invalid_argument("heading channel: needs an even inner period > 0");
  A_ << 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, -gains.lambda02, -gains.lambda12;
  B_ << 0.0, 0.0, gains.lambda02;
  zoh(A_, B_, to_seconds(inner), phi_full_, gamma_full_);
  zoh(A_, B_, to_seconds(inner / 2), phi_half_, gamma_half_);
}

HeadingChannel::State HeadingChannel::step(const State& z, TimeNs dt, double w2) const {
  if (dt == inner_) return phi_full_ * z + gamma_full_ * w2;
  if (2 * dt == inner_) return phi_half_ * z + gamma_half_ * w2;
  Eigen::Matrix3d Phi;
  Eigen::Vector3d Gamma;
  zoh(A_, B_, to_seconds(dt), Phi, Gamma);
  return Phi * z + Gamma * w2;
}

}  // namespace ddmr::core
