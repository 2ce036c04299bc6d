#pragma once
// The translators between the wire types (IDL, generated) and the core's plain structs:
// the only place both meet. Stamps are run-time nanoseconds on both sides.
#include <ddmr.h>

#include "core/link/lockstep.hpp"
#include "core/link/netem.hpp"
#include "core/record/run_recorder.hpp"
#include "core/control/outer_layer.hpp"
#include "core/control/signals.hpp"

namespace ddmr::dds {

// Heading samples -----------------------------------------------------------------
inline ::ddmr::HeadingSample to_wire(std::uint32_t robot_id, std::uint64_t seq, core::TimeNs stamp,
                                     const core::HeadingSample& s) {
  ::ddmr::HeadingSample w;
  w.robot_id(robot_id);
  w.seq(seq);
  w.stamp_ns(stamp);
  w.phi(s.phi);
  w.phi_rate(s.phi_rate);
  return w;
}
inline core::HeadingSample from_wire(const ::ddmr::HeadingSample& w) {
  return core::HeadingSample{w.phi(), w.phi_rate()};
}

// Commands --------------------------------------------------------------------------
inline ::ddmr::Command to_wire(std::uint32_t robot_id, std::uint64_t seq, core::TimeNs stamp,
                               const core::OuterLayerOutput& o) {
  ::ddmr::Command w;
  w.robot_id(robot_id);
  w.seq(seq);
  w.stamp_ns(stamp);
  w.w1(o.command.w1);
  w.w2_tilde(o.command.w2_tilde);
  w.w2_tilde_rate(o.command.w2_tilde_rate);
  w.w2_tilde_acc(o.command.w2_tilde_acc);
  w.r(o.r);
  w.y_m(o.y_m);
  w.g(o.g);
  w.heading_stamp_ns(o.command.heading_stamp ? *o.command.heading_stamp : -1);
  return w;
}
inline core::CommandSample from_wire(const ::ddmr::Command& w) {
  // Stamps of a run are >= 0; any negative one means "none yet".
  return core::CommandSample{w.w1(), w.w2_tilde(), w.w2_tilde_rate(), w.w2_tilde_acc(),
                             w.heading_stamp_ns() >= 0 ? std::optional<core::TimeNs>(w.heading_stamp_ns())
                                                       : std::nullopt};
}

// Telemetry ---------------------------------------------------------------------------
inline ::ddmr::RobotTelemetry to_wire(std::uint32_t robot_id, const core::RobotReport& r,
                                      const core::DelayedHeading& psi) {
  ::ddmr::RobotTelemetry w;
  w.robot_id(robot_id);
  w.stamp_ns(r.t);
  w.omega_l(r.omega_l);
  w.omega_r(r.omega_r);
  w.phi(r.phi);
  w.current_l(r.current_l);
  w.current_r(r.current_r);
  w.pos_x(r.pos_x);
  w.pos_y(r.pos_y);
  w.v(r.v);
  w.phi_rate(r.phi_rate);
  w.voltage_l(r.voltage_l);
  w.voltage_r(r.voltage_r);
  w.w1(r.w1);
  w.w2(r.w2);
  w.w2_tilde(r.w2_tilde);
  w.psi5(psi.psi5);
  w.psi6(psi.psi6);
  w.mode(static_cast<std::uint8_t>(r.mode));
  return w;
}
inline core::RobotReport from_wire(const ::ddmr::RobotTelemetry& w) {
  core::RobotReport r;
  r.t = w.stamp_ns();
  r.omega_l = w.omega_l();
  r.omega_r = w.omega_r();
  r.phi = w.phi();
  r.current_l = w.current_l();
  r.current_r = w.current_r();
  r.pos_x = w.pos_x();
  r.pos_y = w.pos_y();
  r.v = w.v();
  r.phi_rate = w.phi_rate();
  r.voltage_l = w.voltage_l();
  r.voltage_r = w.voltage_r();
  r.w1 = w.w1();
  r.w2 = w.w2();
  r.w2_tilde = w.w2_tilde();
  r.mode = static_cast<core::RobotMode>(w.mode());
  return r;
}

inline ::ddmr::OperatorTelemetry to_wire(std::uint32_t robot_id, core::TimeNs t, const core::OuterLayerOutput& o,
                                         const core::DelayedHeading& psi) {
  ::ddmr::OperatorTelemetry w;
  w.robot_id(robot_id);
  w.stamp_ns(t);
  w.r(o.r);
  w.w1(o.command.w1);
  w.y_m(o.y_m);
  w.g(o.g);
  w.g_rate(o.g_rate);
  w.g_acc(o.g_acc);
  w.w2_tilde(o.command.w2_tilde);
  w.psi5(psi.psi5);
  w.psi6(psi.psi6);
  return w;
}
inline core::OperatorReport operator_report(const ::ddmr::OperatorTelemetry& w) {
  return core::OperatorReport{w.stamp_ns(), w.r(), w.w1(), w.g()};
}

// Lockstep markers ----------------------------------------------------------------------
enum class MarkerSource : std::uint8_t { kRobot = 0, kOperator = 1, kUplink = 2, kLoopback = 3, kDownlink = 4 };

inline ::ddmr::StepMarker to_wire(std::uint32_t robot_id, MarkerSource source, const core::StepPromise& p) {
  ::ddmr::StepMarker w;
  w.robot_id(robot_id);
  w.source(static_cast<std::uint8_t>(source));
  w.time_ns(p.time);
  w.sent(p.sent);
  w.final(p.final);
  return w;
}
inline core::StepPromise from_wire(const ::ddmr::StepMarker& w) {
  return core::StepPromise{w.time_ns(), w.sent(), w.final()};
}

// Netem statistics ------------------------------------------------------------------------
enum class LinkId : std::uint8_t { kUplink = 0, kLoopback = 1, kDownlink = 2 };

inline ::ddmr::LinkStats to_wire(std::uint32_t robot_id, LinkId link, core::TimeNs t, const core::LinkStats& s) {
  ::ddmr::LinkStats w;
  w.robot_id(robot_id);
  w.link(static_cast<std::uint8_t>(link));
  w.stamp_ns(t);
  w.received(s.received);
  w.lost(s.lost);
  w.late(s.late);
  w.duplicated(s.duplicated);
  w.reordered(s.reordered);
  w.delivered(s.delivered);
  w.truncated(s.truncated);
  w.release_error_min_ns(s.release_error_min);
  w.release_error_mean_ns(s.release_error_mean);
  w.release_error_p99_ns(s.release_error_p99);
  w.release_error_max_ns(s.release_error_max);
  return w;
}

}  // namespace ddmr::dds
