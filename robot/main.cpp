// ddmr-robot: the simulated robot with its on-board two-layer controller.
//
//   ddmr/heading/loopback ──► [hold tau = tau_up + tau_down] ──┐
//   ddmr/command/downlink ──► [hold tau_down] ─────────────────┴─► layers 1+2 (10 kHz) ─► plant
//                                                                   plant ─► sensor (1 kHz) ─► ddmr/heading/raw
//                                                                   plant ─► ddmr/telemetry/robot
// Before it engages: tau from the netem's ddmr/link_config; the operator's ddmr/design
// must equal the design the robot derives itself, or it refuses. Both are watched during
// the run too: a change is refused (the robot stops until it is undone).
// Safety (core::SafeMode): when its inputs are overdue the robot stops under its own
// control and re-engages bumplessly when they are back; every mode change is an event.
// A robot (re)started while a real-time run is in progress joins it (stopped at first).
// Clocks: real time (absolute deadlines from the announced ddmr/run_start epoch) or
// lockstep (each sensor period is run once the netem's markers cover it).
#include <CLI/CLI.hpp>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <set>
#include <sstream>

#include "app/node_app.hpp"
#include "app/steady_clock.hpp"
#include "core/base/config_error.hpp"
#include "core/record/csv_writer.hpp"
#include "core/link/lockstep.hpp"
#include "core/link/loop_timing.hpp"
#include "core/record/run_recorder.hpp"
#include "core/safety/sample_screen.hpp"
#include "core/nodes/stations.hpp"
#include "dds/conversions.hpp"
#include "dds/node_support.hpp"
#include "dds/participant.hpp"

namespace ddmr {
namespace {

using core::TimeNs;

// Every DDS endpoint of the robot, in one place.
struct RobotEndpoints {
  // `deadline`: what DDS should report as overdue on the two streams the loop lives on.
  RobotEndpoints(dds::Participant& p, std::optional<std::chrono::nanoseconds> deadline)
      : loopback(p, dds::topic::kHeadingLoopback, inbox, deadline),
        downlink(p, dds::topic::kCommandDownlink, inbox, deadline),
        link_config(p, dds::topic::kLinkConfig, inbox),
        design(p, dds::topic::kDesign, inbox),
        markers(p, dds::topic::kStepMarkers, inbox),
        heading(p, dds::topic::kHeadingRaw),
        telemetry(p, dds::topic::kRobotTelemetry),
        step_markers(p, dds::topic::kStepMarkers),
        run_start(p, dds::topic::kRunStart),
        events(p, dds::topic::kEvents),
        timing(p, dds::topic::kTiming) {}
  dds::Inbox inbox;
  dds::Reader<::ddmr::HeadingSamplePubSubType> loopback;
  dds::Reader<::ddmr::CommandPubSubType> downlink;
  dds::Reader<::ddmr::LinkConfigPubSubType> link_config;
  dds::Reader<::ddmr::DesignParametersPubSubType> design;
  dds::Reader<::ddmr::StepMarkerPubSubType> markers;
  dds::Writer<::ddmr::HeadingSamplePubSubType> heading;
  dds::Writer<::ddmr::RobotTelemetryPubSubType> telemetry;
  dds::Writer<::ddmr::StepMarkerPubSubType> step_markers;
  dds::Writer<::ddmr::RunStartPubSubType> run_start;
  dds::Writer<::ddmr::EventPubSubType> events;
  dds::Writer<::ddmr::LoopTimingPubSubType> timing;
};

// The netem is the source of truth for the delays: adopt them, and check the rates.
void adopt_link_config(core::Scenario& s, const ::ddmr::LinkConfig& c) {
  const TimeNs sensor = core::period_from_rate(s.rates.sensor, "rates.sensor");
  if (c.sensor_period_ns() != sensor) {
    throw core::ConfigError("rates.sensor", "the netem expects a sensor period of " +
                                                std::to_string(c.sensor_period_ns()) + " ns, the robot's is " +
                                                std::to_string(sensor) + " ns");
  }
  s.links.tau_up = core::to_seconds(c.tau_up_ns());
  s.links.tau_down = core::to_seconds(c.tau_down_ns());
}

// The robot engages only if the operator's design is the one it derives itself: the
// field that differs, with both values, or nullopt.
std::optional<core::ConfigError> design_mismatch(const core::Scenario& s, const ::ddmr::DesignParameters& d) {
  const core::DesignGains mine = core::derive_gains(s.design);
  const struct {
    const char* name;
    double robot, op;
  } fields[] = {{"chi1", s.design.chi1, d.chi1()},       {"chi2", s.design.chi2, d.chi2()},
                {"chi3", s.design.chi3, d.chi3()},       {"k2", s.design.k2, d.k2()},
                {"lambda02", mine.layer2.lambda02, d.lambda02()}, {"lambda12", mine.layer2.lambda12, d.lambda12()},
                {"rho0", mine.layer2.rho0, d.rho0()},    {"rho1", mine.layer2.rho1, d.rho1()},
                {"kappa", mine.layer2.kappa, d.kappa()}, {"k1", mine.k1, d.k1()}};
  for (const auto& f : fields) {
    if (std::abs(f.robot - f.op) > 1e-12 * std::max(1.0, std::abs(f.robot))) {
      std::ostringstream msg;
      msg.precision(17);
      msg << "the operator's design differs from the robot's: " << f.name << " = " << f.op << " (operator) vs "
          << f.robot << " (robot); refusing to engage";
      return core::ConfigError(std::string("design.") + f.name, msg.str());
    }
  }
  return std::nullopt;
}

// The robot's own record, written whatever happens to the network or the operator (the
// operator's recorder only has what reached it): the signals of a fault, at rates.record.
const std::vector<std::string> kLogColumns = {"time",      "mode",      "v",         "phi",      "phi_rate",
                                               "voltage_l", "voltage_r", "current_l", "current_r", "w1",
                                               "w2",        "w2_tilde",  "psi5"};

std::string log_path(const core::Scenario& s, TimeNs join) {
  if (join == 0) return s.output + "/robot_log.csv";
  return s.output + "/robot_log.joined-" + std::to_string(join / 1'000'000) + "ms.csv";  // a restart keeps the first
}

class RobotNode {
 public:
  // `join` > 0: a run in progress is joined at that instant (real time).
  RobotNode(const core::Scenario& s, RobotEndpoints& io, TimeNs join)
      : s_(s),
        io_(io),
        robot_(s, join),
        join_(join),
        log_(log_path(s, join), kLogColumns),
        id_(s.run.robot_id),
        sensor_period_(core::period_from_rate(s.rates.sensor, "rates.sensor")),
        record_period_(core::period_from_rate(s.rates.record, "rates.record")),
        end_(core::seconds_to_ns(s.duration, "duration")),
        timing_(sensor_period_),
        loopback_screen_(core::loopback_screen(s)),
        downlink_screen_(core::downlink_screen(s)) {}

  void run_lockstep() {
    const TimeNs h = robot_.inner_period();
    const TimeNs half = s_.schemes.inner_loop == core::InnerLoopScheme::kMidpointPrediction ? h / 2 : 0;
    const auto stall = app::discovery_timeout(s_);
    for (TimeNs t0 = 0; t0 < end_ && !app::stop_requested(); t0 += sensor_period_) {
      const TimeNs t1 = std::min(t0 + sensor_period_, end_);
      publish_heading(t0);
      // Markers cost a write each: send one every few steps, and always before waiting,
      // so that nobody ever waits on a promise that was made but not sent.
      const core::StepPromise promise{t0 + sensor_period_ - 1, heading_seq_, t1 >= end_};
      if (promise.final || promise.time >= last_marker_ + kMarkerInterval) send_marker(promise);
      // The inputs of every inner step of [t0, t1) are evaluated up to the last step + h/2.
      const TimeNs need = t0 + ((t1 - t0 - 1) / h) * h + half;
      drain();
      while (!(loopback_.covers(need) && downlink_.covers(need)) && !app::stop_requested()) {
        if (promise.time > last_marker_) send_marker(promise);
        ++waits_;
        if (!io_.inbox.wait_for(stall, [&] { return anything_received() || app::stop_requested(); })) {
          throw std::runtime_error("lockstep stalled at t = " + std::to_string(core::to_seconds(t0)) +
                                   " s: the netem's markers did not come within run.discovery_timeout (loop-back: " +
                                   core::describe(loopback_) + "; commands: " + core::describe(downlink_) + ")");
        }
        drain();
      }
      for (TimeNs t = t0; t < t1; t += h) inner_step(t);
    }
  }

  // One deadline per sensor period: sample, publish, then the period's inner steps as one
  // burst. Their inputs are gated by stamp + tau, and the netem releases every sample
  // run.release_lead (>= one sensor period) before that, so they are all in hand.
  void run_realtime(TimeNs epoch) {
    epoch_ = epoch;
    const TimeNs h = robot_.inner_period();
    for (TimeNs t0 = join_; t0 < end_ && !app::stop_requested(); t0 += sensor_period_) {
      app::sleep_until(epoch + t0);
      timing_.record(app::steady_now() - (epoch + t0));
      drain();
      publish_heading(t0);
      for (TimeNs t = t0; t < std::min(t0 + sensor_period_, end_); t += h) inner_step(t);
    }
  }

  void finish() {
    io_.step_markers.write(dds::to_wire(id_, dds::MarkerSource::kRobot,
                                        core::StepPromise{end_, heading_seq_, true}));
    const core::LoopTiming::Report r = timing_.report();
    if (r.samples > 0) {
      ::ddmr::LoopTiming w;
      w.robot_id(id_);
      w.node(0);
      w.period_ns(r.period);
      w.samples(r.samples);
      w.missed(r.missed);
      w.err_min_ns(static_cast<long long>(r.min_ns));
      w.err_mean_ns(r.mean_ns);
      w.err_stddev_ns(r.stddev_ns);
      w.err_p99_ns(static_cast<long long>(r.p99_ns));
      w.err_max_ns(static_cast<long long>(r.max_ns));
      io_.timing.write(w);
      std::printf(
          "robot: loop timing (period %lld ns): min %.1f us, mean %.1f us, sd %.1f us, p99 %.1f us, max %.1f us, "
          "missed %llu of %llu\n",
          static_cast<long long>(r.period), r.min_ns / 1e3, r.mean_ns / 1e3, r.stddev_ns / 1e3, r.p99_ns / 1e3,
          r.max_ns / 1e3, static_cast<unsigned long long>(r.missed), static_cast<unsigned long long>(r.samples));
    }
    std::printf("robot: %llu heading samples sent, %llu telemetry rows, %llu non-finite steps, %llu lockstep waits\n",
                static_cast<unsigned long long>(heading_seq_), static_cast<unsigned long long>(telemetry_rows_),
                static_cast<unsigned long long>(non_finite_), static_cast<unsigned long long>(waits_));
    std::printf("robot: %llu inner steps with saturated voltages (limit %.3g V)\n",
                static_cast<unsigned long long>(robot_.station().saturated_steps()), s_.safety.voltage_limit);
    std::printf("robot: loop-back headings %s\n", core::describe(loopback_screen_.counts()).c_str());
    std::printf("robot: commands %s\n", core::describe(downlink_screen_.counts()).c_str());
    std::printf("robot: ignored %llu loop-back headings and %llu commands for other robot ids\n",
                static_cast<unsigned long long>(foreign_headings_), static_cast<unsigned long long>(foreign_commands_));
    if (join_ > 0) {
      std::printf("robot: joined at t = %.3f s; ignored %llu loop-back headings of the previous robot\n",
                  core::to_seconds(join_), static_cast<unsigned long long>(robot_.station().ignored_before_join()));
    }
    std::printf("robot: %llu mode changes (%llu stops, %llu re-engagements), final mode %s\n",
                static_cast<unsigned long long>(mode_changes_), static_cast<unsigned long long>(stops_),
                static_cast<unsigned long long>(reengagements_), core::to_string(robot_.station().mode()));
    std::printf("robot: DDS reported %llu missed deadlines, %llu lost writers and %llu lost samples on the "
                "loop-back and command streams\n",
                static_cast<unsigned long long>(io_.loopback.deadlines_missed() + io_.downlink.deadlines_missed()),
                static_cast<unsigned long long>(io_.loopback.liveliness_lost() + io_.downlink.liveliness_lost()),
                static_cast<unsigned long long>(io_.loopback.samples_lost() + io_.downlink.samples_lost()));
    std::printf("robot: %llu loop-back headings and %llu commands from unexpected writers (%s)\n",
                static_cast<unsigned long long>(io_.loopback.unexpected_samples()),
                static_cast<unsigned long long>(io_.downlink.unexpected_samples()),
                io_.downlink.refuses_unexpected() ? "refused" : "used: plain DDS");
    log_.close();
  }

 private:
  void send_marker(const core::StepPromise& p) {
    io_.step_markers.write(dds::to_wire(id_, dds::MarkerSource::kRobot, p));
    last_marker_ = p.time;
  }

  void publish_heading(TimeNs t) {
    io_.heading.write(dds::to_wire(id_, ++heading_seq_, t, robot_.sense()));
  }

  void inner_step(TimeNs t) {
    const core::SimulatedRobot::Step step = robot_.step(t);
    if (!step.state.allFinite()) ++non_finite_;
    if (step.control.transition) report(t, *step.control.transition);
    if (t % record_period_ == 0) {
      const core::RobotReport r = core::robot_report(t, robot_.plant(), step.state, step.control);
      log_.row(std::array<double, 13>{core::to_seconds(t), static_cast<double>(r.mode), r.v, r.phi, r.phi_rate,
                                      r.voltage_l, r.voltage_r, r.current_l, r.current_r, r.w1, r.w2, r.w2_tilde,
                                      step.control.psi.psi5});
      io_.telemetry.write(
          dds::to_wire(id_, core::robot_report(t, robot_.plant(), step.state, step.control), step.control.psi));
      ++telemetry_rows_;
    }
  }

  // Every mode change is logged and published, with its cause.
  void report(TimeNs t, const core::Watchdog::Transition& change) {
    ++mode_changes_;
    const bool to_stop = change.to == core::RobotMode::kStopping;
    const bool back = change.to == core::RobotMode::kClosedLoop && change.from != core::RobotMode::kGrace;
    stops_ += to_stop ? 1 : 0;
    reengagements_ += back ? 1 : 0;
    const dds::Severity severity = change.to == core::RobotMode::kClosedLoop ? dds::Severity::kInfo
                                   : to_stop                                 ? dds::Severity::kError
                                                                             : dds::Severity::kWarning;
    dds::publish_event(io_.events, id_, t, "robot", severity, "mode_change",
                       std::string(core::to_string(change.from)) + " -> " + core::to_string(change.to) + " at t = " +
                           std::to_string(core::to_seconds(t)) + " s: " + change.cause);
  }

  // During the run the netem and the operator may be restarted: their state topics are
  // checked again, and a change is refused (the robot stops) until it is undone.
  void check_peers(TimeNs t) {
    io_.link_config.take(configs_);
    for (const auto& c : configs_) {
      if (c.robot_id() != id_) continue;
      link_refusal_ = dds::link_change(s_, c);
      if (link_refusal_) {
        dds::publish_event(io_.events, id_, t, "robot", dds::Severity::kError, "config_mismatch",
                           *link_refusal_ + "; refusing it: stopping");
      }
    }
    io_.design.take(designs_);
    for (const auto& d : designs_) {
      if (d.robot_id() != id_) continue;
      const auto mismatch = design_mismatch(s_, d);
      design_refusal_ = mismatch ? std::optional<std::string>(mismatch->what()) : std::nullopt;
      if (design_refusal_) {
        dds::publish_event(io_.events, id_, t, "robot", dds::Severity::kError, "config_mismatch",
                           *design_refusal_ + "; stopping");
      }
    }
    if (link_refusal_ || design_refusal_) {
      robot_.station().refuse(link_refusal_ ? *link_refusal_ : *design_refusal_);
    } else if (robot_.station().refused()) {
      robot_.station().lift_refusal();
      dds::publish_event(io_.events, id_, t, "robot", dds::Severity::kInfo, "config_mismatch",
                         "the configuration in force matches again");
    }
    dds::report_unexpected_writers(io_.loopback, io_.events, id_, t, "robot");
    dds::report_unexpected_writers(io_.downlink, io_.events, id_, t, "robot");
    // DDS's own view of the streams, next to the watchdog's (which acts on the stamps).
    const std::uint64_t lost = io_.loopback.liveliness_lost() + io_.downlink.liveliness_lost();
    if (lost > reported_lost_) {
      dds::publish_event(io_.events, id_, t, "robot", dds::Severity::kWarning, "writer_lost",
                         "DDS: " + std::to_string(lost - reported_lost_) +
                             " writer(s) of the loop-back or command stream lost their liveliness (process gone?)");
      reported_lost_ = lost;
    }
  }

  bool anything_received() const {
    return io_.loopback.available() + io_.downlink.available() + io_.markers.available() > 0;
  }

  // Everything received so far into the station's holds and the lockstep promises.
  void drain() {
    // Lockstep has no clock to judge "from the future" or "stale" by (see SampleScreen).
    const std::optional<TimeNs> now = epoch_ ? std::optional<TimeNs>(app::steady_now() - *epoch_) : std::nullopt;
    check_peers(now ? *now : 0);
    io_.loopback.take(headings_);
    for (const auto& w : headings_) {
      if (w.robot_id() != id_) {
        ++foreign_headings_;
        continue;
      }
      const core::HeadingSample sample = dds::from_wire(w);
      if (dds::admitted(loopback_screen_, loopback_screen_.check(w.stamp_ns(), sample, now), io_.events, id_,
                        w.stamp_ns(), "robot", "loop-back heading")) {
        robot_.station().receive_heading(w.stamp_ns(), sample);
      }
    }
    loopback_.on_samples(count_mine(headings_));
    io_.downlink.take(commands_);
    for (const auto& w : commands_) {
      if (w.robot_id() != id_) {
        ++foreign_commands_;
        continue;
      }
      const core::CommandSample command = dds::from_wire(w);
      if (dds::admitted(downlink_screen_, downlink_screen_.check(w.stamp_ns(), command, now), io_.events, id_,
                        w.stamp_ns(), "robot", "command")) {
        robot_.station().receive_command(w.stamp_ns(), command);
      }
    }
    downlink_.on_samples(count_mine(commands_));
    io_.markers.take(markers_);
    for (const auto& m : markers_) {
      if (m.robot_id() != id_) continue;
      if (m.source() == static_cast<std::uint8_t>(dds::MarkerSource::kLoopback)) loopback_.on_promise(dds::from_wire(m));
      if (m.source() == static_cast<std::uint8_t>(dds::MarkerSource::kDownlink)) downlink_.on_promise(dds::from_wire(m));
    }
  }

  template <typename V>
  std::uint64_t count_mine(const V& batch) const {
    std::uint64_t n = 0;
    for (const auto& w : batch) n += w.robot_id() == id_ ? 1 : 0;
    return n;
  }

  const core::Scenario& s_;
  RobotEndpoints& io_;
  core::SimulatedRobot robot_;
  TimeNs join_;
  core::CsvWriter log_;
  std::uint32_t id_;
  TimeNs sensor_period_, record_period_, end_;
  core::LoopTiming timing_;
  core::SampleScreen loopback_screen_, downlink_screen_;
  std::optional<TimeNs> epoch_;  // real time only
  core::Upstream loopback_, downlink_;
  std::uint64_t heading_seq_ = 0, telemetry_rows_ = 0, non_finite_ = 0, waits_ = 0;
  std::uint64_t foreign_headings_ = 0, foreign_commands_ = 0;
  std::uint64_t mode_changes_ = 0, stops_ = 0, reengagements_ = 0, reported_lost_ = 0;
  std::optional<std::string> link_refusal_, design_refusal_;
  std::vector<::ddmr::LinkConfig> configs_;
  std::vector<::ddmr::DesignParameters> designs_;
  static constexpr TimeNs kMarkerInterval = 50'000'000;  // [ns] of simulated time between markers
  TimeNs last_marker_ = std::numeric_limits<TimeNs>::min() / 2;
  std::vector<::ddmr::HeadingSample> headings_;
  std::vector<::ddmr::Command> commands_;
  std::vector<::ddmr::StepMarker> markers_;
};

int robot_main(int argc, char** argv) {
  app::NodeOptions options;
  return app::run_node(
      "robot", argc, argv, "ddmr-robot: the simulated robot and its on-board controller",
      [&](CLI::App& cli) { app::add_node_options(cli, options); },
      [&] {
        // Configuration (the real-time rules on our own delays now, again once adopted).
        core::Scenario scenario = app::resolve_scenario(options);
        const bool realtime = scenario.run.clock == core::ClockMode::kRealTime;
        if (realtime) core::validate_for_realtime(scenario);
        if (options.quiet) spdlog::set_level(spdlog::level::warn);
        const std::uint32_t id = scenario.run.robot_id;
        const auto timeout = app::discovery_timeout(scenario);
        core::require_writable_folder(scenario.output, "output");

        // DDS. Deadlines only mean something on the steady clock.
        dds::Participant participant(dds::node_participant(options, scenario, "robot"));
        RobotEndpoints io(participant, realtime ? std::optional<std::chrono::nanoseconds>(core::seconds_to_ns(
                                                      scenario.safety.watchdog.overdue_after, "overdue_after"))
                                                : std::nullopt);
        const app::StopWatch wake_on_stop([&io] { io.inbox.notify(); });

        // Peers: the netem's link configuration, then the operator's design.
        const auto link = dds::await_state(participant, dds::topic::kLinkConfig, io.link_config, io.inbox, id, timeout,
                                           "link configuration", "netem");
        if (!link) return 130;
        adopt_link_config(scenario, *link);
        if (realtime) core::validate_for_realtime(scenario);
        const auto design = dds::await_state(participant, dds::topic::kDesign, io.design, io.inbox, id, timeout,
                                             "design parameters", "operator");
        if (!design) return 130;
        if (const auto mismatch = design_mismatch(scenario, *design)) throw *mismatch;
        // In lockstep the netem must read our markers from the first one on (the operator
        // reads them too): a marker sent before its reader matched is lost, and the run stalls.
        if (!dds::wait_for_peers(timeout, app::stop_flag(), 1, io.heading, io.step_markers, io.telemetry, io.loopback,
                                 io.downlink) ||
            (!realtime && !dds::wait_for_peers(timeout, app::stop_flag(), 2, io.step_markers))) {
          throw std::runtime_error("netem and operator did not match the robot's topics within run.discovery_timeout");
        }

        // A real-time run in progress (the netem announces it) is joined, not restarted.
        const TimeNs duration = core::seconds_to_ns(scenario.duration, "duration");
        const TimeNs sensor = core::period_from_rate(scenario.rates.sensor, "rates.sensor");
        TimeNs epoch = 0, join = 0;
        if (realtime && link->run_epoch_ns() >= 0) {
          epoch = link->run_epoch_ns();
          if (link->run_duration_ns() != duration) {
            throw core::ConfigError("duration", "the run in progress lasts " +
                                                    std::to_string(core::to_seconds(link->run_duration_ns())) +
                                                    " s, this robot's scenario " + std::to_string(scenario.duration) +
                                                    " s");
          }
          // The next sensor period at least 10 ms ahead: time to build the node.
          const TimeNs now = app::steady_now() - epoch + 10'000'000;
          join = std::max<TimeNs>(sensor, (now + sensor - 1) / sensor * sensor);
          if (join >= duration) {
            throw std::runtime_error("the run in progress ends at t = " + std::to_string(scenario.duration) +
                                     " s: nothing left to join");
          }
        } else if (realtime) {
          epoch = app::steady_now() + core::seconds_to_ns(scenario.run.start_delay, "run.start_delay");
        }

        RobotNode node(scenario, io, join);
        const std::string delays = "tau_up " + std::to_string(scenario.links.tau_up) + " s, tau_down " +
                                   std::to_string(scenario.links.tau_down) + " s, design matches the operator's";
        if (join > 0) {
          dds::publish_event(io.events, id, join, "robot", dds::Severity::kWarning, "joined",
                             "joined the run in progress at t = " + std::to_string(core::to_seconds(join)) +
                                 " s, stopped until its inputs are on time; " + delays);
        } else {
          dds::publish_event(io.events, id, 0, "robot", dds::Severity::kInfo, "engaged", delays);
        }
        if (!realtime) {
          node.run_lockstep();
        } else {
          ::ddmr::RunStart start;
          start.robot_id(id);
          start.epoch_ns(epoch);
          start.duration_ns(duration);
          start.tau_up_ns(link->tau_up_ns());
          start.tau_down_ns(link->tau_down_ns());
          io.run_start.write(start);
          node.run_realtime(epoch);
        }
        node.finish();
        dds::flush_writers("robot", timeout, io.heading, io.step_markers, io.telemetry, io.run_start, io.events,
                           io.timing);
        return app::stop_requested() ? 130 : 0;
      });
}

}  // namespace
}  // namespace ddmr

int main(int argc, char** argv) { return ddmr::dds::end_process(ddmr::robot_main(argc, argv)); }
