#pragma once
// The translators between the wire types (IDL, generated) and the core's plain structs:
// the only place both meet. Stamps are run-time nanoseconds on both sides.
#include <ddmr.h>

#include <algorithm>

#include "core/link/lockstep.hpp"
#include "core/link/loop_timing.hpp"
#include "core/nodes/messages.hpp"
#include "core/link/netem.hpp"
#include "core/record/run_recorder.hpp"
#include "core/control/outer_layer.hpp"
#include "core/control/signals.hpp"

namespace ddmr::dds {

// Heading samples -----------------------------------------------------------------
inline ::ddmr::HeadingSample to_wire(const core::HeadingMessage& m) {
  ::ddmr::HeadingSample w;
  w.robot_id(m.robot_id);
  w.seq(m.seq);
  w.stamp_ns(m.stamp);
  w.phi(m.sample.phi);
  w.phi_rate(m.sample.phi_rate);
  w.phi_acc(m.sample.phi_acc);
  return w;
}
inline core::HeadingMessage from_wire(const ::ddmr::HeadingSample& w) {
  return core::HeadingMessage{w.robot_id(), w.seq(), w.stamp_ns(),
                              core::HeadingSample{w.phi(), w.phi_rate(), w.phi_acc()}};
}

// Commands --------------------------------------------------------------------------
// Into `w` in place: a wire object reused for every write keeps its sequences' capacity,
// so that a writer of commands with model points allocates nothing of its own.
inline void to_wire(const core::ModelPoint& p, ::ddmr::ModelPoint& w) {
  w.x().assign(p.x.begin(), p.x.begin() + p.order);
  w.input(p.input);
  w.changes().resize(static_cast<std::size_t>(p.change_count));
  for (int i = 0; i < p.change_count; ++i) {
    ::ddmr::InputChange& c = w.changes()[static_cast<std::size_t>(i)];
    c.after_ns(p.changes[static_cast<std::size_t>(i)].after);
    c.input(p.changes[static_cast<std::size_t>(i)].input);
  }
}
// The IDL bounds the sequences at kMaxCarriedModelOrder and kCarriedInputChanges, so they always fit.
inline core::ModelPoint from_wire(const ::ddmr::ModelPoint& w) {
  core::ModelPoint p;
  p.order = static_cast<int>(std::min<std::size_t>(w.x().size(), p.x.size()));
  std::copy_n(w.x().begin(), p.order, p.x.begin());
  p.input = w.input();
  p.change_count = static_cast<int>(std::min<std::size_t>(w.changes().size(), p.changes.size()));
  for (int i = 0; i < p.change_count; ++i) {
    p.changes[static_cast<std::size_t>(i)] = core::InputChange{w.changes()[static_cast<std::size_t>(i)].after_ns(),
                                                               w.changes()[static_cast<std::size_t>(i)].input()};
  }
  return p;
}
inline void to_wire(const core::CommandMessage& m, ::ddmr::Command& w) {  // in place, as for ModelPoint
  w.robot_id(m.robot_id);
  w.seq(m.seq);
  w.stamp_ns(m.stamp);
  w.w1(m.command.w1);
  w.w2_tilde(m.command.w2_tilde);
  w.w2_tilde_rate(m.command.w2_tilde_rate);
  w.w2_tilde_acc(m.command.w2_tilde_acc);
  w.w2_tilde_jerk(m.command.w2_tilde_jerk);
  w.w2_tilde_snap(m.command.w2_tilde_snap);
  w.r(m.r);
  w.y_m(m.y_m);
  w.g(m.g);
  w.heading_stamp_ns(m.command.heading_stamp ? *m.command.heading_stamp : -1);
  to_wire(m.command.reference_now, w.reference_now());
  to_wire(m.command.reference_delayed, w.reference_delayed());
}
inline ::ddmr::Command to_wire(const core::CommandMessage& m) {
  ::ddmr::Command w;
  to_wire(m, w);
  return w;
}
inline core::CommandMessage from_wire(const ::ddmr::Command& w) {
  core::CommandSample c;
  c.w1 = w.w1();
  c.w2_tilde = w.w2_tilde();
  c.w2_tilde_rate = w.w2_tilde_rate();
  c.w2_tilde_acc = w.w2_tilde_acc();
  c.w2_tilde_jerk = w.w2_tilde_jerk();
  c.w2_tilde_snap = w.w2_tilde_snap();
  c.reference_now = from_wire(w.reference_now());
  c.reference_delayed = from_wire(w.reference_delayed());
  // Stamps of a run are >= 0; any negative one means "none yet".
  if (w.heading_stamp_ns() >= 0) c.heading_stamp = w.heading_stamp_ns();
  return core::CommandMessage{w.robot_id(), w.seq(), w.stamp_ns(), c, w.r(), w.y_m(), w.g()};
}

// Telemetry ---------------------------------------------------------------------------
// One row of the robot's telemetry (RobotTelemetry carries a batch of them).
inline ::ddmr::RobotStateRow to_wire(const core::RobotReport& r, const core::DelayedHeading& psi) {
  ::ddmr::RobotStateRow w;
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
inline core::RobotReport from_wire(const ::ddmr::RobotStateRow& w) {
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
inline ::ddmr::StepMarker to_wire(const core::MarkerMessage& m) {
  ::ddmr::StepMarker w;
  w.robot_id(m.robot_id);
  w.source(static_cast<std::uint8_t>(m.source));
  w.time_ns(m.promise.time);
  w.sent(m.promise.sent);
  w.final(m.promise.final);
  return w;
}
inline core::MarkerMessage from_wire(const ::ddmr::StepMarker& w) {
  return core::MarkerMessage{w.robot_id(), static_cast<core::MarkerSource>(w.source()),
                             core::StepPromise{w.time_ns(), w.sent(), w.final()}};
}

// State topics: link configuration, design, run start ------------------------------------
inline ::ddmr::LinkConfig to_wire(const core::LinkConfig& c) {
  ::ddmr::LinkConfig w;
  w.robot_id(c.robot_id);
  w.tau_up_ns(c.tau_up);
  w.tau_down_ns(c.tau_down);
  w.release_lead_ns(c.release_lead);
  w.sensor_period_ns(c.sensor_period);
  w.operator_period_ns(c.operator_period);
  w.impairment_up(c.impairment_up);
  w.impairment_loopback(c.impairment_loopback);
  w.impairment_down(c.impairment_down);
  w.config_version(c.version);
  w.run_epoch_ns(c.run_epoch);
  w.run_duration_ns(c.run_duration);
  return w;
}
inline core::LinkConfig from_wire(const ::ddmr::LinkConfig& w) {
  core::LinkConfig c;
  c.robot_id = w.robot_id();
  c.tau_up = w.tau_up_ns();
  c.tau_down = w.tau_down_ns();
  c.release_lead = w.release_lead_ns();
  c.sensor_period = w.sensor_period_ns();
  c.operator_period = w.operator_period_ns();
  c.impairment_up = w.impairment_up();
  c.impairment_loopback = w.impairment_loopback();
  c.impairment_down = w.impairment_down();
  c.version = w.config_version();
  c.run_epoch = w.run_epoch_ns();
  c.run_duration = w.run_duration_ns();
  return c;
}

inline ::ddmr::DesignParameters to_wire(const core::DesignAnnouncement& d) {
  ::ddmr::DesignParameters w;
  w.robot_id(d.robot_id);
  w.chi1(d.chi1);
  w.chi2(d.chi2);
  w.chi3(d.chi3);
  w.k2(d.k2);
  w.lambda02(d.lambda02);
  w.lambda12(d.lambda12);
  w.rho0(d.rho0);
  w.rho1(d.rho1);
  w.kappa(d.kappa);
  w.k1(d.k1);
  w.tau_max(d.tau_max);
  w.model_numerator(d.model_numerator);
  w.model_denominator(d.model_denominator);
  return w;
}
inline core::DesignAnnouncement from_wire(const ::ddmr::DesignParameters& w) {
  core::DesignAnnouncement d;
  d.robot_id = w.robot_id();
  d.chi1 = w.chi1();
  d.chi2 = w.chi2();
  d.chi3 = w.chi3();
  d.k2 = w.k2();
  d.lambda02 = w.lambda02();
  d.lambda12 = w.lambda12();
  d.rho0 = w.rho0();
  d.rho1 = w.rho1();
  d.kappa = w.kappa();
  d.k1 = w.k1();
  d.tau_max = w.tau_max();
  d.model_numerator = w.model_numerator();
  d.model_denominator = w.model_denominator();
  return d;
}

inline ::ddmr::RunStart to_wire(const core::RunStart& s) {
  ::ddmr::RunStart w;
  w.robot_id(s.robot_id);
  w.epoch_ns(s.epoch);
  w.duration_ns(s.duration);
  w.tau_up_ns(s.tau_up);
  w.tau_down_ns(s.tau_down);
  return w;
}
inline core::RunStart from_wire(const ::ddmr::RunStart& w) {
  return core::RunStart{w.robot_id(), w.epoch_ns(), w.duration_ns(), w.tau_up_ns(), w.tau_down_ns()};
}

// Events and loop timing ---------------------------------------------------------------
inline ::ddmr::Event to_wire(std::uint32_t robot_id, const char* source, const core::Event& e) {
  ::ddmr::Event w;
  w.robot_id(robot_id);
  w.stamp_ns(e.t);
  w.source(source);
  w.severity(static_cast<std::uint8_t>(e.severity));
  w.kind(e.kind);
  w.message(e.message);
  return w;
}

enum class TimingNode : std::uint8_t { kRobot = 0, kOperator = 1 };
inline ::ddmr::LoopTiming to_wire(std::uint32_t robot_id, TimingNode node, const core::LoopTiming::Report& r) {
  ::ddmr::LoopTiming w;
  w.robot_id(robot_id);
  w.node(static_cast<std::uint8_t>(node));
  w.period_ns(r.period);
  w.samples(r.samples);
  w.missed(r.missed);
  w.err_min_ns(static_cast<long long>(r.min_ns));
  w.err_mean_ns(r.mean_ns);
  w.err_stddev_ns(r.stddev_ns);
  w.err_p99_ns(static_cast<long long>(r.p99_ns));
  w.err_max_ns(static_cast<long long>(r.max_ns));
  return w;
}
inline core::LoopTiming::Report from_wire(const ::ddmr::LoopTiming& w) {
  core::LoopTiming::Report r;
  r.period = w.period_ns();
  r.samples = w.samples();
  r.missed = w.missed();
  r.min_ns = static_cast<double>(w.err_min_ns());
  r.mean_ns = w.err_mean_ns();
  r.stddev_ns = w.err_stddev_ns();
  r.p99_ns = static_cast<double>(w.err_p99_ns());
  r.max_ns = static_cast<double>(w.err_max_ns());
  return r;
}

// Netem statistics ------------------------------------------------------------------------
inline ::ddmr::LinkStats to_wire(std::uint32_t robot_id, core::LinkId link, core::TimeNs t, const core::LinkStats& s) {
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
