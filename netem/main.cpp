// ddmr-netem: the emulated network and its constant-delay playout (control-spec §5).
//
//   ddmr/heading/raw ──► [impairment, hold tau_up]            ──► ddmr/heading/uplink   (operator)
//                    └─► [impairment, hold tau_up + tau_down] ──► ddmr/heading/loopback (robot)
//   ddmr/command/raw ──► [impairment, hold tau_down]          ──► ddmr/command/downlink (robot)
//
// The source of truth for tau (ddmr/link_config); per-link statistics on ddmr/netem/stats.
// Real time: each sample is released release_lead before stamp + tau (the consumer
// gates at stamp + tau). Lockstep: on each source's end-of-step marker, everything it
// promised is offered, every decided sample released, and a marker promises it onward.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <array>
#include <filesystem>
#include <chrono>
#include <cstdio>
#include <limits>
#include <map>
#include <set>
#include <string>

#include "app/node_app.hpp"
#include "app/steady_clock.hpp"
#include "core/csv_writer.hpp"
#include "core/lockstep.hpp"
#include "core/netem_links.hpp"
#include "dds/conversions.hpp"
#include "dds/node_support.hpp"
#include "dds/participant.hpp"

namespace ddmr {
namespace {

using core::TimeNs;

struct NetemEndpoints {
  explicit NetemEndpoints(dds::Participant& p)
      : raw_heading(p, dds::topic::kHeadingRaw, inbox),
        raw_command(p, dds::topic::kCommandRaw, inbox),
        markers(p, dds::topic::kStepMarkers, inbox),
        run_start(p, dds::topic::kRunStart, inbox),
        uplink(p, dds::topic::kHeadingUplink),
        loopback(p, dds::topic::kHeadingLoopback),
        downlink(p, dds::topic::kCommandDownlink),
        link_config(p, dds::topic::kLinkConfig),
        stats(p, dds::topic::kNetemStats),
        step_markers(p, dds::topic::kStepMarkers),
        events(p, dds::topic::kEvents) {}
  dds::Inbox inbox;
  dds::Reader<::ddmr::HeadingSamplePubSubType> raw_heading;
  dds::Reader<::ddmr::CommandPubSubType> raw_command;
  dds::Reader<::ddmr::StepMarkerPubSubType> markers;
  dds::Reader<::ddmr::RunStartPubSubType> run_start;
  dds::Writer<::ddmr::HeadingSamplePubSubType> uplink;
  dds::Writer<::ddmr::HeadingSamplePubSubType> loopback;
  dds::Writer<::ddmr::CommandPubSubType> downlink;
  dds::Writer<::ddmr::LinkConfigPubSubType> link_config;
  dds::Writer<::ddmr::LinkStatsPubSubType> stats;
  dds::Writer<::ddmr::StepMarkerPubSubType> step_markers;
  dds::Writer<::ddmr::EventPubSubType> events;
};

::ddmr::LinkConfig link_config(const core::Scenario& s, const core::NetemLinks& links) {
  ::ddmr::LinkConfig c;
  c.robot_id(s.run.robot_id);
  c.tau_up_ns(links.uplink_hold());
  c.tau_down_ns(links.downlink_hold());
  c.release_lead_ns(core::seconds_to_ns(s.run.release_lead, "run.release_lead"));
  c.sensor_period_ns(core::period_from_rate(s.rates.sensor, "rates.sensor"));
  c.operator_period_ns(core::period_from_rate(s.rates.outer, "rates.operator"));
  c.impairment_up(core::NetemLinks::describe(s.links.uplink, links.uplink_hold()));
  c.impairment_loopback(core::NetemLinks::describe(s.links.loopback, links.loopback_hold()));
  c.impairment_down(core::NetemLinks::describe(s.links.downlink, links.downlink_hold()));
  c.config_version(1);
  c.run_epoch_ns(-1);  // until the robot announces the run
  c.run_duration_ns(0);
  return c;
}

class NetemNode {
 public:
  // `samples_csv`: where each offer's fate goes (a netem restarted mid-run keeps the first's).
  NetemNode(const core::Scenario& s, NetemEndpoints& io, const std::string& samples_csv)
      : s_(s), io_(io), links_(s), id_(s.run.robot_id), samples_(samples_csv, {"time", "link", "fate", "network_delay"}) {}

  void run_lockstep() {
    const auto stall = app::discovery_timeout(s_);
    while (!(robot_.finished() && operator_.finished()) && !app::stop_requested()) {
      if (!io_.inbox.wait_for(stall, [&] { return anything_received() || app::stop_requested(); })) {
        throw std::runtime_error("lockstep stalled: no sample or marker from robot or operator within "
                                 "run.discovery_timeout");
      }
      drain(/*now=*/0, /*lockstep=*/true);
      // A source's promise covers its samples: offer them, then release everything that
      // is decided (release <= promise + hold) and promise it onward.
      if (robot_.promise().time > robot_done_ && robot_.covers(robot_.promise().time)) {
        const core::StepPromise p = robot_.promise();
        release(links_.uplink(), io_.uplink, p.time + links_.uplink_hold(), /*record_error=*/false, uplink_sent_);
        release(links_.loopback(), io_.loopback, p.time + links_.loopback_hold(), false, loopback_sent_);
        mark(dds::MarkerSource::kUplink, p.time + links_.uplink_hold(), uplink_sent_, p.final);
        mark(dds::MarkerSource::kLoopback, p.time + links_.loopback_hold(), loopback_sent_, p.final);
        robot_done_ = p.final ? std::numeric_limits<TimeNs>::max() : p.time;
      }
      if (operator_.promise().time > operator_done_ && operator_.covers(operator_.promise().time)) {
        const core::StepPromise p = operator_.promise();
        release(links_.downlink(), io_.downlink, p.time + links_.downlink_hold(), false, downlink_sent_);
        mark(dds::MarkerSource::kDownlink, p.time + links_.downlink_hold(), downlink_sent_, p.final);
        operator_done_ = p.final ? std::numeric_limits<TimeNs>::max() : p.time;
      }
    }
  }

  void run_realtime(TimeNs epoch) {
    epoch_ = epoch;
    const TimeNs run_end = core::seconds_to_ns(s_.duration, "duration");
    // Samples taken just before the end are still held: serve them, with a margin.
    const TimeNs end = run_end + std::max(links_.loopback_hold(), links_.downlink_hold()) + 200'000'000;
    TimeNs next_stats = core::kNsPerSecond;
    while (!app::stop_requested()) {
      const TimeNs now = app::steady_now() - epoch;
      if (now >= end) break;
      TimeNs wake = std::min(next_stats, end);
      for (const auto& r : {links_.uplink().next_release(), links_.loopback().next_release()}) {
        if (r) wake = std::min(wake, *r);
      }
      if (const auto r = links_.downlink().next_release()) wake = std::min(wake, *r);
      const auto deadline = dds::Inbox::Clock::now() + std::chrono::nanoseconds(std::max<TimeNs>(0, wake - now));
      io_.inbox.wait_until(deadline, [&] { return anything_received() || app::stop_requested(); });
      const TimeNs t = app::steady_now() - epoch;
      drain(t, /*lockstep=*/false);
      release(links_.uplink(), io_.uplink, t, /*record_error=*/true, uplink_sent_);
      release(links_.loopback(), io_.loopback, t, true, loopback_sent_);
      release(links_.downlink(), io_.downlink, t, true, downlink_sent_);
      // Periodic statistics during the run; the final ones (stamped after the end) only
      // from finish(), so that a reader can tell them apart.
      if (t >= next_stats && next_stats < run_end) {
        publish_stats(t);
        next_stats += core::kNsPerSecond;
      }
    }
  }

  void finish(TimeNs t) {
    samples_.close();
    publish_stats(t);
    print("uplink", links_.uplink().stats());
    print("loopback", links_.loopback().stats());
    print("downlink", links_.downlink().stats());
  }

 private:
  bool anything_received() const {
    return io_.raw_heading.available() + io_.raw_command.available() + io_.markers.available() > 0;
  }

  // New samples into the links (in lockstep the transport takes no emulated time).
  void drain(TimeNs now, bool lockstep) {
    io_.raw_heading.take(headings_);
    std::uint64_t mine = 0;
    for (const auto& w : headings_) {
      if (w.robot_id() != id_) continue;
      ++mine;
      const TimeNs received = lockstep ? w.stamp_ns() : now;
      log(dds::LinkId::kUplink, w.stamp_ns(), links_.uplink().offer(w.stamp_ns(), dds::from_wire(w), received));
      log(dds::LinkId::kLoopback, w.stamp_ns(), links_.loopback().offer(w.stamp_ns(), dds::from_wire(w), received));
    }
    robot_.on_samples(mine);
    io_.raw_command.take(commands_);
    mine = 0;
    for (const auto& w : commands_) {
      if (w.robot_id() != id_) continue;
      ++mine;
      commands_by_stamp_[w.stamp_ns()] = w;  // the full command travels on
      log(dds::LinkId::kDownlink, w.stamp_ns(),
          links_.downlink().offer(w.stamp_ns(), dds::from_wire(w), lockstep ? w.stamp_ns() : now));
    }
    operator_.on_samples(mine);
    io_.markers.take(markers_);
    for (const auto& m : markers_) {
      if (m.robot_id() != id_) continue;
      if (m.source() == static_cast<std::uint8_t>(dds::MarkerSource::kRobot)) robot_.on_promise(dds::from_wire(m));
      if (m.source() == static_cast<std::uint8_t>(dds::MarkerSource::kOperator)) {
        operator_.on_promise(dds::from_wire(m));
      }
    }
  }

  // One row per offer: what the emulated network did to it (the delay histograms).
  template <typename Offered>
  void log(dds::LinkId link, TimeNs stamp, const Offered& o) {
    samples_.row(std::array<double, 4>{core::to_seconds(stamp), static_cast<double>(link),
                                       static_cast<double>(o.fate), core::to_seconds(o.network_delay)});
  }

  void release(core::PlayoutBuffer<core::HeadingSample>& link, dds::Writer<::ddmr::HeadingSamplePubSubType>& out,
               TimeNs now, bool record_error, std::uint64_t& sent) {
    released_headings_.clear();
    link.release_due(now, released_headings_);
    for (const auto& r : released_headings_) {
      out.write(dds::to_wire(id_, ++sent, r.stamp, r.payload));
      if (record_error) link.record_release_error(app_now() - r.release_at);
    }
  }

  void release(core::PlayoutBuffer<core::CommandSample>& link, dds::Writer<::ddmr::CommandPubSubType>& out,
               TimeNs now, bool record_error, std::uint64_t& sent) {
    released_commands_.clear();
    link.release_due(now, released_commands_);
    for (const auto& r : released_commands_) {
      auto it = commands_by_stamp_.find(r.stamp);
      ::ddmr::Command w = it->second;  // every released stamp was offered, hence stored
      w.seq(++sent);
      out.write(w);
      commands_by_stamp_.erase(commands_by_stamp_.begin(), std::next(it));
      if (record_error) link.record_release_error(app_now() - r.release_at);
    }
  }

  TimeNs app_now() const { return app::steady_now() - epoch_; }

  void mark(dds::MarkerSource source, TimeNs time, std::uint64_t sent, bool final) {
    io_.step_markers.write(dds::to_wire(id_, source, core::StepPromise{time, sent, final}));
  }

  void publish_stats(TimeNs t) {
    io_.stats.write(dds::to_wire(id_, dds::LinkId::kUplink, t, links_.uplink().stats()));
    io_.stats.write(dds::to_wire(id_, dds::LinkId::kLoopback, t, links_.loopback().stats()));
    io_.stats.write(dds::to_wire(id_, dds::LinkId::kDownlink, t, links_.downlink().stats()));
  }

  static void print(const char* name, const core::LinkStats& s) {
    std::printf(
        "netem: %-8s received %llu, delivered %llu, lost %llu, late %llu, duplicated %llu, reordered %llu, "
        "truncated %llu",
        name, static_cast<unsigned long long>(s.received), static_cast<unsigned long long>(s.delivered),
        static_cast<unsigned long long>(s.lost), static_cast<unsigned long long>(s.late),
        static_cast<unsigned long long>(s.duplicated), static_cast<unsigned long long>(s.reordered),
        static_cast<unsigned long long>(s.truncated));
    if (s.release_errors > 0) {
      std::printf("; release error min %.1f us, mean %.1f us, p99 %.1f us, max %.1f us",
                  static_cast<double>(s.release_error_min) / 1e3, s.release_error_mean / 1e3,
                  static_cast<double>(s.release_error_p99) / 1e3, static_cast<double>(s.release_error_max) / 1e3);
    }
    std::printf("\n");
  }

  const core::Scenario& s_;
  NetemEndpoints& io_;
  core::NetemLinks links_;
  std::uint32_t id_;
  core::Upstream robot_, operator_;
  TimeNs robot_done_ = std::numeric_limits<TimeNs>::min(), operator_done_ = std::numeric_limits<TimeNs>::min();
  std::uint64_t uplink_sent_ = 0, loopback_sent_ = 0, downlink_sent_ = 0;
  TimeNs epoch_ = 0;  // real time: steady-clock instant of t = 0
  core::CsvWriter samples_;  // link: 0 uplink, 1 loopback, 2 downlink; fate: 0 delivered, 1 lost, 2 late, 3 duplicate
  std::map<TimeNs, ::ddmr::Command> commands_by_stamp_;
  std::vector<::ddmr::HeadingSample> headings_;
  std::vector<::ddmr::Command> commands_;
  std::vector<::ddmr::StepMarker> markers_;
  std::vector<core::PlayoutBuffer<core::HeadingSample>::Released> released_headings_;
  std::vector<core::PlayoutBuffer<core::CommandSample>::Released> released_commands_;
};

int netem_main(int argc, char** argv) {
  app::NodeOptions options;
  return app::run_node(
      "netem", argc, argv, "ddmr-netem: the emulated network and its constant-delay playout",
      [&](CLI::App& cli) { app::add_node_options(cli, options); },
      [&] {
        const core::Scenario scenario = app::resolve_scenario(options);
        if (scenario.run.clock == core::ClockMode::kRealTime) core::validate_for_realtime(scenario);
        std::filesystem::create_directories(scenario.output);
        if (options.quiet) spdlog::set_level(spdlog::level::warn);
        const std::uint32_t id = scenario.run.robot_id;
        const auto timeout = app::discovery_timeout(scenario);

        dds::Participant participant(dds::node_participant(options, scenario, "netem"));
        NetemEndpoints io(participant);
        const app::StopWatch wake_on_stop([&io] { io.inbox.notify(); });

        ::ddmr::LinkConfig config = link_config(scenario, core::NetemLinks(scenario));
        io.link_config.write(config);
        if (!dds::wait_for_peers(timeout, app::stop_flag(), 1, io.raw_heading, io.raw_command, io.uplink, io.loopback,
                                 io.downlink) ||
            !dds::wait_for_peers(timeout, app::stop_flag(), 2, io.step_markers)) {
          throw std::runtime_error("robot and operator did not match the netem's topics within run.discovery_timeout");
        }
        TimeNs end_time = core::seconds_to_ns(scenario.duration, "duration");
        const std::string samples_csv = scenario.output + "/netem_samples.csv";
        if (scenario.run.clock == core::ClockMode::kLockstep) {
          NetemNode node(scenario, io, samples_csv);
          node.run_lockstep();
          node.finish(end_time);
        } else {
          std::set<std::uint32_t> others;
          const auto start = dds::wait_for_state(io.run_start, io.inbox, id, timeout, app::stop_flag(), &others);
          if (!start && !app::stop_requested()) {
            throw std::runtime_error(dds::unserved("run start", "robot", id, static_cast<int>(participant.domain_id()),
                                                   timeout, others));
          }
          if (!start) return 130;
          // Announce the run, so that a robot restarted during it joins it instead of starting anew.
          config.run_epoch_ns(start->epoch_ns());
          config.run_duration_ns(start->duration_ns());
          config.config_version(2);
          io.link_config.write(config);
          const TimeNs now = app::steady_now() - start->epoch_ns();
          const bool joined = now > 0;  // t = 0 is start_delay after the robot's announcement
          if (joined) {
            dds::publish_event(io.events, id, now, "netem", dds::Severity::kWarning, "joined",
                               "netem joined the run in progress at t = " + std::to_string(core::to_seconds(now)) + " s");
          }
          NetemNode node(scenario, io,
                         joined ? scenario.output + "/netem_samples.joined-" + std::to_string(now / 1'000'000) + "ms.csv"
                                : samples_csv);
          node.run_realtime(start->epoch_ns());
          end_time = app::steady_now() - start->epoch_ns();
          node.finish(end_time);
        }
        io.stats.wait_for_acknowledgments(timeout);
        io.step_markers.wait_for_acknowledgments(timeout);
        io.uplink.wait_for_acknowledgments(timeout);
        io.loopback.wait_for_acknowledgments(timeout);
        io.downlink.wait_for_acknowledgments(timeout);
        return app::stop_requested() ? 130 : 0;
      });
}

}  // namespace
}  // namespace ddmr

int main(int argc, char** argv) { return ddmr::netem_main(argc, argv); }
