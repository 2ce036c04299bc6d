// ddmr-operator: the outer model-matching layer and its precompensator (control-spec §6).
//
//   ddmr/heading/uplink ──► [hold tau_up] ──► outer layer + precompensator (1 kHz) ──► ddmr/command/raw
//   command schedule (w1, r) of the scenario ─┘                                   └──► ddmr/telemetry/operator
//   ddmr/link_config (netem) ──► tau adopted; tau >= tau_max refused unless --force ──► ddmr/design
//   recorder: ddmr/telemetry/*, ddmr/netem/stats, ddmr/events, ddmr/timing ──► CSV files, run.csv, summary
// Restarted during a real-time run, it joins it: its model is brought to the run's time
// from the schedule, and its records go to <output>/joined-<ms>/. A link configuration
// that changes during the run is refused: the operator withholds its commands (the robot
// then stops) until the one it engaged with is back.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <limits>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <set>
#include <string>

#include "app/node_app.hpp"
#include "app/steady_clock.hpp"
#include "core/config/scenario_yaml.hpp"
#include "core/base/config_error.hpp"
#include "core/record/csv_writer.hpp"
#include "core/link/lockstep.hpp"
#include "core/link/loop_timing.hpp"
#include "core/nodes/stations.hpp"
#include "dds/conversions.hpp"
#include "dds/node_support.hpp"
#include "dds/participant.hpp"
#include "recorder.hpp"
#include "sample_tap.hpp"

namespace ddmr {
namespace {

using core::TimeNs;

struct OperatorEndpoints {
  explicit OperatorEndpoints(dds::Participant& p)
      : uplink(p, dds::topic::kHeadingUplink, inbox),
        link_config(p, dds::topic::kLinkConfig, inbox),
        markers(p, dds::topic::kStepMarkers, inbox),
        run_start(p, dds::topic::kRunStart, inbox),
        robot_telemetry(p, dds::topic::kRobotTelemetry, inbox),
        stats(p, dds::topic::kNetemStats, inbox),
        events_in(p, dds::topic::kEvents, inbox),
        timing_in(p, dds::topic::kTiming, inbox),
        command(p, dds::topic::kCommandRaw),
        design(p, dds::topic::kDesign),
        telemetry(p, dds::topic::kOperatorTelemetry),
        step_markers(p, dds::topic::kStepMarkers),
        events(p, dds::topic::kEvents),
        timing(p, dds::topic::kTiming) {}
  dds::Inbox inbox;
  dds::Reader<::ddmr::HeadingSamplePubSubType> uplink;
  dds::Reader<::ddmr::LinkConfigPubSubType> link_config;
  dds::Reader<::ddmr::StepMarkerPubSubType> markers;
  dds::Reader<::ddmr::RunStartPubSubType> run_start;
  dds::Reader<::ddmr::RobotTelemetryPubSubType> robot_telemetry;
  dds::Reader<::ddmr::LinkStatsPubSubType> stats;
  dds::Reader<::ddmr::EventPubSubType> events_in;
  dds::Reader<::ddmr::LoopTimingPubSubType> timing_in;
  dds::Writer<::ddmr::CommandPubSubType> command;
  dds::Writer<::ddmr::DesignParametersPubSubType> design;
  dds::Writer<::ddmr::OperatorTelemetryPubSubType> telemetry;
  dds::Writer<::ddmr::StepMarkerPubSubType> step_markers;
  dds::Writer<::ddmr::EventPubSubType> events;
  dds::Writer<::ddmr::LoopTimingPubSubType> timing;
};

// tau from the netem; the operator refuses a loop it cannot stabilise (spec §7).
void adopt_link_config(core::Scenario& s, const ::ddmr::LinkConfig& c, bool force) {
  const TimeNs period = core::period_from_rate(s.rates.outer, "rates.operator");
  if (c.operator_period_ns() != period) {
    throw core::ConfigError("rates.operator", "the netem expects an operator period of " +
                                                  std::to_string(c.operator_period_ns()) + " ns, the operator's is " +
                                                  std::to_string(period) + " ns");
  }
  s.links.tau_up = core::to_seconds(c.tau_up_ns());
  s.links.tau_down = core::to_seconds(c.tau_down_ns());
  if (!force) core::refuse_tau_beyond_tau_max(s, "the netem's", "use --force to engage anyway");
}

::ddmr::DesignParameters design_parameters(const core::Scenario& s) {
  const core::DesignGains g = core::derive_gains(s.design);
  ::ddmr::DesignParameters d;
  d.robot_id(s.run.robot_id);
  d.chi1(s.design.chi1);
  d.chi2(s.design.chi2);
  d.chi3(s.design.chi3);
  d.k2(s.design.k2);
  d.lambda02(g.layer2.lambda02);
  d.lambda12(g.layer2.lambda12);
  d.rho0(g.layer2.rho0);
  d.rho1(g.layer2.rho1);
  d.kappa(g.layer2.kappa);
  d.k1(g.k1);
  d.tau_max(core::tau_max(s.design));
  const core::ReferenceModel model(s.reference_model);
  std::vector<double> num, den;
  for (auto it = model.numerator().coefficients().rbegin(); it != model.numerator().coefficients().rend(); ++it)
    num.push_back(*it);
  for (auto it = model.denominator().coefficients().rbegin(); it != model.denominator().coefficients().rend(); ++it)
    den.push_back(*it);
  d.model_numerator(num);
  d.model_denominator(den);
  return d;
}

class OperatorNode {
 public:
  OperatorNode(const core::Scenario& s, OperatorEndpoints& io, op::Recorder& recorder, op::SampleTap* tap)
      : s_(s),
        io_(io),
        recorder_(recorder),
        tap_(tap),
        station_(s),
        id_(s.run.robot_id),
        end_(core::seconds_to_ns(s.duration, "duration")),
        timing_(station_.period()),
        uplink_screen_(core::uplink_screen(s)) {}

  void run_lockstep() {
    const TimeNs period = station_.period();
    const auto stall = app::discovery_timeout(s_);
    core::StepPromise promise;  // what the ticks so far promise
    for (TimeNs t = 0; t < end_ && !app::stop_requested(); t += period) {
      drain();
      while (!uplink_.covers(t) && !app::stop_requested()) {
        // Before waiting, send what was promised (see the robot: no wait on an unsent promise).
        if (promise.time > last_marker_) send_marker(promise);
        if (!io_.inbox.wait_for(stall, [&] { return anything_received() || app::stop_requested(); })) {
          throw std::runtime_error("lockstep stalled at t = " + std::to_string(core::to_seconds(t)) +
                                   " s: the netem's uplink markers did not come within run.discovery_timeout (" +
                                   core::describe(uplink_) + ")");
        }
        drain();
      }
      tick(t);
      promise = core::StepPromise{t + period - 1, command_seq_, t + period >= end_};
      if (promise.final || promise.time >= last_marker_ + kMarkerInterval) send_marker(promise);
    }
  }

  // `join` > 0: the run is in progress; the ticks before it only bring the model (and the
  // recorder's references) to the run's time, nothing is sent.
  void run_realtime(TimeNs epoch, TimeNs join) {
    epoch_ = epoch;
    const TimeNs period = station_.period();
    for (TimeNs t = 0; t < join; t += period) recorder_.on_operator_model(station_.tick(t), t);
    join_ = join;
    for (TimeNs t = join; t < end_ && !app::stop_requested(); t += period) {
      app::sleep_until(epoch + t);
      timing_.record(app::steady_now() - (epoch + t));
      drain();
      tick(t);
    }
  }

  // Keeps recording until the robot's telemetry is complete (or the timeout).
  void wait_for_robot(std::chrono::nanoseconds timeout) {
    const TimeNs record = core::period_from_rate(s_.rates.record, "rates.record");
    const std::uint64_t expected = static_cast<std::uint64_t>((end_ + record - 1) / record - (join_ + record - 1) / record);
    const auto deadline = dds::Inbox::Clock::now() + timeout;
    while (recorder_.robot_rows() < expected && !app::stop_requested()) {
      if (!io_.inbox.wait_until(deadline, [&] { return anything_received() || app::stop_requested(); })) break;
      drain();
    }
    drain();
    if (recorder_.robot_rows() < expected) {
      std::fprintf(stderr, "operator: recorded %llu of %llu robot telemetry rows\n",
                   static_cast<unsigned long long>(recorder_.robot_rows()),
                   static_cast<unsigned long long>(expected));
    }
  }

  // The netem's final statistics (stamped at or after the end) complete the summary.
  void wait_for_final_stats(std::chrono::nanoseconds timeout) {
    const auto final_for_all = [&] {
      for (std::uint8_t link = 0; link < 3; ++link) {
        const ::ddmr::LinkStats* st = recorder_.latest_stats(link);
        if (st == nullptr || st->stamp_ns() < end_) return false;
      }
      return true;
    };
    const auto deadline = dds::Inbox::Clock::now() + timeout;
    while (!final_for_all() && !app::stop_requested()) {
      if (!io_.inbox.wait_until(deadline, [&] { return anything_received() || app::stop_requested(); })) break;
      drain();
    }
  }

  core::LoopTiming::Report timing() const { return timing_.report(); }
  const core::ScreenCounts& screened() const { return uplink_screen_.counts(); }
  std::uint64_t foreign_headings() const { return foreign_headings_; }
  std::uint64_t withheld() const { return withheld_; }

 private:
  void send_marker(const core::StepPromise& p) {
    io_.step_markers.write(dds::to_wire(id_, dds::MarkerSource::kOperator, p));
    last_marker_ = p.time;
  }

  void tick(TimeNs t) {
    const core::OuterLayerOutput out = station_.tick(t);
    if (refusal_) {
      ++withheld_;
    } else {
      io_.command.write(dds::to_wire(id_, ++command_seq_, t, out));
    }
    const ::ddmr::OperatorTelemetry telemetry = dds::to_wire(id_, t, out, station_.last_heading());
    io_.telemetry.write(telemetry);
    recorder_.on_operator(telemetry);
  }

  // A netem restarted with other delays would break the loop the design was checked for.
  void check_link_config(TimeNs t) {
    dds::report_unexpected_writers(io_.uplink, io_.events, id_, t, "operator");
    io_.link_config.take(configs_);
    for (const auto& c : configs_) {
      if (c.robot_id() != id_) continue;
      if (auto change = dds::link_change(s_, c)) {
        refusal_ = std::move(change);
        dds::publish_event(io_.events, id_, t, "operator", dds::Severity::kError, "config_mismatch",
                           *refusal_ + "; withholding commands");
      } else if (refusal_) {
        refusal_.reset();
        dds::publish_event(io_.events, id_, t, "operator", dds::Severity::kInfo, "config_mismatch",
                           "the netem's delays are the engaged ones again; sending commands");
      }
    }
  }

  bool anything_received() const {
    return io_.uplink.available() + io_.markers.available() + io_.robot_telemetry.available() +
               io_.stats.available() + io_.events_in.available() + io_.timing_in.available() >
           0;
  }

  void drain() {
    // Lockstep has no clock to judge "from the future" or "stale" by (see SampleScreen).
    const std::optional<TimeNs> now = epoch_ ? std::optional<TimeNs>(app::steady_now() - *epoch_) : std::nullopt;
    check_link_config(now ? *now : 0);
    io_.uplink.take(headings_);
    std::uint64_t mine = 0;
    for (const auto& w : headings_) {
      if (w.robot_id() != id_) {
        ++foreign_headings_;
        continue;
      }
      ++mine;
      const core::HeadingSample sample = dds::from_wire(w);
      if (dds::admitted(uplink_screen_, uplink_screen_.check(w.stamp_ns(), sample, now), io_.events, id_,
                        w.stamp_ns(), "operator", "uplink heading")) {
        station_.receive_heading(w.stamp_ns(), sample);
      }
    }
    uplink_.on_samples(mine);
    if (tap_ != nullptr) tap_->record_uplink(headings_);
    io_.markers.take(markers_);
    if (tap_ != nullptr) tap_->record_markers(markers_);
    for (const auto& m : markers_) {
      if (m.robot_id() == id_ && m.source() == static_cast<std::uint8_t>(dds::MarkerSource::kUplink)) {
        uplink_.on_promise(dds::from_wire(m));
      }
    }
    io_.robot_telemetry.take(robot_);
    for (const auto& r : robot_) {
      if (r.robot_id() == id_) recorder_.on_robot(r);
    }
    io_.stats.take(stats_);
    for (const auto& s : stats_) {
      if (s.robot_id() == id_) recorder_.on_link_stats(s);
    }
    io_.events_in.take(events_);
    for (const auto& e : events_) {
      if (e.robot_id() == id_) recorder_.on_event(e);
    }
    io_.timing_in.take(timings_);
    for (const auto& t : timings_) {
      if (t.robot_id() == id_) recorder_.on_timing(t);
    }
    if (tap_ != nullptr) tap_->drain();
  }

  const core::Scenario& s_;
  OperatorEndpoints& io_;
  op::Recorder& recorder_;
  op::SampleTap* tap_;  // --record-all, else null
  core::OperatorStation station_;
  std::uint32_t id_;
  TimeNs end_;
  core::LoopTiming timing_;
  core::SampleScreen uplink_screen_;
  std::optional<TimeNs> epoch_;  // real time only
  core::Upstream uplink_;
  std::uint64_t command_seq_ = 0, foreign_headings_ = 0, withheld_ = 0;
  TimeNs join_ = 0;
  std::optional<std::string> refusal_;
  std::vector<::ddmr::LinkConfig> configs_;
  static constexpr TimeNs kMarkerInterval = 50'000'000;  // [ns] of simulated time between markers
  TimeNs last_marker_ = std::numeric_limits<TimeNs>::min() / 2;
  std::vector<::ddmr::HeadingSample> headings_;
  std::vector<::ddmr::StepMarker> markers_;
  std::vector<::ddmr::RobotTelemetry> robot_;
  std::vector<::ddmr::LinkStats> stats_;
  std::vector<::ddmr::Event> events_;
  std::vector<::ddmr::LoopTiming> timings_;
};

void print_timing(const char* who, double period_ns, std::uint64_t samples, std::uint64_t missed, double min,
                  double mean, double sd, double p99, double max) {
  std::printf("  %-8s loop timing (period %.0f us): min %.1f us, mean %.1f us, sd %.1f us, p99 %.1f us, "
              "max %.1f us, missed %llu of %llu deadlines\n",
              who, period_ns / 1e3, min / 1e3, mean / 1e3, sd / 1e3, p99 / 1e3, max / 1e3,
              static_cast<unsigned long long>(missed), static_cast<unsigned long long>(samples));
}

void write_summary(const core::Scenario& s, const op::Recorder& rec, const core::LoopTiming::Report& own,
                   double wall_seconds) {
  const core::SimulationSummary& r = rec.summary();
  const char* clock = s.run.clock == core::ClockMode::kLockstep ? "lockstep" : "real time";
  std::printf("operator: %s, %s, %.3f s in %.3f s wall (%.1fx real time)\n", s.name.c_str(), clock, s.duration,
              wall_seconds, s.duration / std::max(wall_seconds, 1e-9));
  std::printf("  tau = %.4f s (up %.4f, down %.4f), tau_max = %.6f s\n", s.links.total(), s.links.tau_up,
              s.links.tau_down, core::tau_max(s.design));
  std::printf("  max |y2 - y_m|      = %.3e rad\n", r.max_abs_err_y2);
  std::printf("  max |y1 - y1_model| = %.3e m/s\n", r.max_abs_err_y1);
  std::printf("  peak |V| = %.3f V   peak |i| = %.3f A   (%llu robot rows recorded)\n", r.peak_voltage,
              r.peak_current, static_cast<unsigned long long>(rec.robot_rows()));
  const char* names[] = {"uplink", "loopback", "downlink"};
  for (std::uint8_t link = 0; link < 3; ++link) {
    if (const ::ddmr::LinkStats* st = rec.latest_stats(link)) {
      std::printf("  %-8s received %llu delivered %llu lost %llu late %llu duplicated %llu reordered %llu",
                  names[link], static_cast<unsigned long long>(st->received()),
                  static_cast<unsigned long long>(st->delivered()), static_cast<unsigned long long>(st->lost()),
                  static_cast<unsigned long long>(st->late()), static_cast<unsigned long long>(st->duplicated()),
                  static_cast<unsigned long long>(st->reordered()));
      if (st->delivered() > 0 && s.run.clock == core::ClockMode::kRealTime) {
        std::printf("; release error p99 %.1f us max %.1f us", static_cast<double>(st->release_error_p99_ns()) / 1e3,
                    static_cast<double>(st->release_error_max_ns()) / 1e3);
      }
      std::printf("\n");
    }
  }
  if (own.samples > 0) {
    print_timing("operator", static_cast<double>(own.period), own.samples, own.missed, own.min_ns, own.mean_ns,
                 own.stddev_ns, own.p99_ns, own.max_ns);
  }
  for (const auto& t : rec.timings()) {
    print_timing(t.node() == 0 ? "robot" : "operator", static_cast<double>(t.period_ns()), t.samples(), t.missed(),
                 static_cast<double>(t.err_min_ns()), t.err_mean_ns(), t.err_stddev_ns(),
                 static_cast<double>(t.err_p99_ns()), static_cast<double>(t.err_max_ns()));
  }
  std::ofstream out(s.output + "/summary.json");
  out.precision(17);
  out << "{\n  \"scenario\": \"" << s.name << "\",\n  \"clock\": \"" << clock << "\",\n  \"duration\": " << s.duration
      << ",\n  \"tau\": " << s.links.total() << ",\n  \"tau_up\": " << s.links.tau_up << ",\n  \"tau_down\": "
      << s.links.tau_down << ",\n  \"tau_max\": " << core::tau_max(s.design) << ",\n  \"max_abs_err_y1\": "
      << r.max_abs_err_y1 << ",\n  \"max_abs_err_y2\": " << r.max_abs_err_y2 << ",\n  \"peak_voltage\": "
      << r.peak_voltage << ",\n  \"peak_current\": " << r.peak_current << ",\n  \"robot_rows\": " << rec.robot_rows()
      << ",\n  \"wall_seconds\": " << wall_seconds << ",\n  \"missed_deadlines_operator\": " << own.missed << "\n}\n";
}

int operator_main(int argc, char** argv) {
  app::NodeOptions options;
  bool force = false;
  bool record_all = false;
  return app::run_node(
      "operator", argc, argv, "ddmr-operator: the outer model-matching layer, its precompensator and the recorder",
      [&](CLI::App& cli) {
        app::add_node_options(cli, options);
        cli.add_flag("--force", force, "engage even when tau >= tau_max (the loop is then unstable)");
        cli.add_flag("--record-all", record_all,
                     "also record every heading and command sample, link configuration, design and marker");
      },
      [&] {
        core::Scenario scenario = app::resolve_scenario(options);
        const bool realtime = scenario.run.clock == core::ClockMode::kRealTime;
        if (realtime) core::validate_for_realtime(scenario);  // our own delays now, the adopted ones below
        // Our own tau and output at once, not only after a netem answered or the run engaged.
        if (!force) core::refuse_tau_beyond_tau_max(scenario, "the scenario's", "use --force to engage anyway");
        core::require_writable_folder(scenario.output, "output");
        if (options.quiet) spdlog::set_level(spdlog::level::warn);
        const std::uint32_t id = scenario.run.robot_id;
        const auto timeout = app::discovery_timeout(scenario);

        dds::Participant participant(dds::node_participant(options, scenario, "operator"));
        OperatorEndpoints io(participant);
        const app::StopWatch wake_on_stop([&io] { io.inbox.notify(); });

        const auto link = dds::await_state(participant, dds::topic::kLinkConfig, io.link_config, io.inbox, id, timeout,
                                           "link configuration", "netem");
        if (!link) return 130;
        adopt_link_config(scenario, *link, force);
        if (scenario.links.total() >= core::tau_max(scenario.design)) {
          dds::publish_event(io.events, id, 0, "operator", dds::Severity::kWarning, "forced_beyond_tau_max",
                             "engaging with tau = " + std::to_string(scenario.links.total()) + " s >= tau_max = " +
                                 std::to_string(core::tau_max(scenario.design)) + " s (--force): the loop is unstable");
        }
        if (scenario.run.clock == core::ClockMode::kRealTime) core::validate_for_realtime(scenario);
        io.design.write(design_parameters(scenario));
        // In lockstep the netem must read our markers from the first one on (the robot reads
        // them too): a marker sent before its reader matched is lost, and the run stalls.
        if (!dds::wait_for_peers(timeout, app::stop_flag(), 1, io.command, io.step_markers, io.uplink) ||
            (!realtime && !dds::wait_for_peers(timeout, app::stop_flag(), 2, io.step_markers))) {
          throw std::runtime_error("the netem (in lockstep, and the robot) did not match the operator's topics within "
                                   "run.discovery_timeout");
        }
        // Real time: the robot's announcement of the run, checked against what we adopted;
        // a run already under way is joined at the next tick.
        std::optional<::ddmr::RunStart> start;
        TimeNs join = 0;
        if (realtime) {
          start = dds::await_state(participant, dds::topic::kRunStart, io.run_start, io.inbox, id, timeout, "run start",
                                   "robot");
          if (!start) return 130;
          if (start->tau_up_ns() != link->tau_up_ns() || start->tau_down_ns() != link->tau_down_ns()) {
            throw core::ConfigError(
                "links", "the robot runs with tau_up " + std::to_string(core::to_seconds(start->tau_up_ns())) +
                             " s, tau_down " + std::to_string(core::to_seconds(start->tau_down_ns())) +
                             " s, the operator adopted tau_up " + std::to_string(scenario.links.tau_up) +
                             " s, tau_down " + std::to_string(scenario.links.tau_down) + " s: refusing to engage");
          }
          const TimeNs period = core::period_from_rate(scenario.rates.outer, "rates.operator");
          const TimeNs now = app::steady_now() - start->epoch_ns();
          if (now > 0) {
            join = (now + 10'000'000 + period - 1) / period * period;
            scenario.output += "/joined-" + std::to_string(join / 1'000'000) + "ms";
            dds::publish_event(io.events, id, join, "operator", dds::Severity::kWarning, "joined",
                               "operator joined the run in progress at t = " + std::to_string(core::to_seconds(join)) +
                                   " s; its records are in " + scenario.output);
          }
        }
        std::filesystem::create_directories(scenario.output);
        { std::ofstream(scenario.output + "/scenario.yaml") << core::to_yaml(scenario); }
        op::Recorder recorder(scenario, scenario.output);
        std::unique_ptr<op::SampleTap> tap;
        if (record_all) {
          tap = std::make_unique<op::SampleTap>(participant, scenario.output, id);
          tap->record(*link);
        }
        OperatorNode node(scenario, io, recorder, tap.get());

        const auto wall_start = std::chrono::steady_clock::now();
        if (!realtime) {
          node.run_lockstep();
        } else {
          if (tap) tap->record(*start);
          node.run_realtime(start->epoch_ns(), join);
        }
        node.wait_for_robot(timeout);
        const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
        node.wait_for_final_stats(timeout);
        recorder.close();
        if (tap) tap->close();
        write_summary(scenario, recorder, node.timing(), wall);
        std::printf("  uplink headings %s\n", core::describe(node.screened()).c_str());
        std::printf("  ignored %llu uplink headings for other robot ids\n",
                    static_cast<unsigned long long>(node.foreign_headings()));
        std::printf("  %llu uplink headings from unexpected writers (%s)\n",
                    static_cast<unsigned long long>(io.uplink.unexpected_samples()),
                    io.uplink.refuses_unexpected() ? "refused" : "used: plain DDS");
        if (node.withheld() > 0) {
          std::printf("  withheld %llu commands (link configuration refused)\n",
                      static_cast<unsigned long long>(node.withheld()));
        }
        dds::flush_writers("operator", timeout, io.command, io.step_markers, io.design, io.telemetry, io.events,
                           io.timing);
        return app::stop_requested() ? 130 : 0;
      });
}

}  // namespace
}  // namespace ddmr

int main(int argc, char** argv) { return ddmr::dds::end_process(ddmr::operator_main(argc, argv)); }
