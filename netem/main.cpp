// ddmr-netem: the emulated network and its constant-delay playout (control-spec §5), for
// one robot or several (--serve: one scenario file per further robot).
//
//   ddmr/heading/raw ──► [impairment, hold tau_up]            ──► ddmr/heading/uplink   (operator)
//                    └─► [impairment, hold tau_up + tau_down] ──► ddmr/heading/loopback (robot)
//   ddmr/command/raw ──► [impairment, hold tau_down]          ──► ddmr/command/downlink (robot)
//
// Per robot: its own endpoints in its DDS partition (robot_partition), three links,
// delays, impairments, statistics, run epoch and files. Samples whose robot_id is not
// their partition's robot are counted and dropped. The source of truth for tau
// (ddmr/link_config); per-link statistics on ddmr/netem/stats.
// Real time: each sample is released release_lead before stamp + tau (the consumer
// gates at stamp + tau). Lockstep: on each source's end-of-step marker, everything it
// promised is offered, every decided sample released, and a marker promises it onward.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <limits>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "app/node_app.hpp"
#include "app/steady_clock.hpp"
#include "core/base/config_error.hpp"
#include "core/record/csv_writer.hpp"
#include "core/link/lockstep.hpp"
#include "core/nodes/netem_links.hpp"
#include "dds/conversions.hpp"
#include "dds/node_support.hpp"
#include "dds/participant.hpp"

namespace ddmr {
namespace {

using core::TimeNs;

// One served robot's endpoints, in its partition; every reader notifies the netem's inbox.
struct RobotEndpoints {
  RobotEndpoints(dds::Participant& p, const std::string& partition, dds::Inbox& inbox)
      : raw_heading(p, partition, dds::topic::kHeadingRaw, inbox),
        raw_command(p, partition, dds::topic::kCommandRaw, inbox),
        markers(p, partition, dds::topic::kStepMarkers, inbox),
        run_start(p, partition, dds::topic::kRunStart, inbox),
        uplink(p, partition, dds::topic::kHeadingUplink),
        loopback(p, partition, dds::topic::kHeadingLoopback),
        downlink(p, partition, dds::topic::kCommandDownlink),
        link_config(p, partition, dds::topic::kLinkConfig),
        stats(p, partition, dds::topic::kNetemStats),
        step_markers(p, partition, dds::topic::kStepMarkers),
        events(p, partition, dds::topic::kEvents) {}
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

// Arrival minus stamp of a robot's raw heading samples, on the run's clock: the transport
// latency plus the offset between the robot's clock and the netem's. On one host the
// offset is 0; across hosts it is what PTP/NTP left, and a negative minimum means the
// robot's clock is ahead.
struct ClockOffset {
  std::uint64_t n = 0;
  TimeNs min = 0, max = 0;
  double mean = 0.0;
  void add(TimeNs d) {
    min = n == 0 ? d : std::min(min, d);
    max = n == 0 ? d : std::max(max, d);
    ++n;
    mean += (static_cast<double>(d) - mean) / static_cast<double>(n);
  }
};

// One served robot: its scenario, endpoints, links and bookkeeping.
struct Served {
  Served(const core::Scenario& s, dds::Participant& p, dds::Inbox& inbox)
      : scenario(s),
        io(p, dds::robot_partition(s.run.robot_id), inbox),
        links(s),
        id(s.run.robot_id),
        config(link_config(s, links)) {}

  void open_samples(const std::string& path) {
    samples = std::make_unique<core::CsvWriter>(path, std::vector<std::string>{"time", "link", "fate", "network_delay"});
  }

  core::Scenario scenario;
  RobotEndpoints io;
  core::NetemLinks links;
  std::uint32_t id;
  ::ddmr::LinkConfig config;
  std::unique_ptr<core::CsvWriter> samples;  // link: 0 uplink, 1 loopback, 2 downlink; fate: 0 delivered, 1 lost, 2 late, 3 duplicate
  // Lockstep.
  core::Upstream robot, op;
  TimeNs robot_done = std::numeric_limits<TimeNs>::min(), operator_done = std::numeric_limits<TimeNs>::min();
  // Real time.
  std::optional<TimeNs> epoch;  // steady-clock instant of its t = 0, once announced
  std::optional<core::ServeSchedule> schedule;  // from its announcement on
  ClockOffset offset;
  std::uint64_t uplink_sent = 0, loopback_sent = 0, downlink_sent = 0;
  std::map<TimeNs, ::ddmr::Command> commands_by_stamp;  // the full command travels on
};

class NetemNode {
 public:
  NetemNode(const std::vector<core::Scenario>& robots, dds::Participant& participant, dds::Inbox& inbox)
      : inbox_(inbox) {
    for (const core::Scenario& s : robots) {
      served_.emplace(s.run.robot_id, std::make_unique<Served>(s, participant, inbox));
    }
    stall_ = app::discovery_timeout(robots.front());
  }

  // Every robot's link configuration (transient-local: late joiners get it).
  void announce() {
    for (auto& [id, r] : served_) r->io.link_config.write(r->config);
  }

  // Each robot's robot and operator matched its endpoints (each waits for its own peers
  // before it sends); in lockstep both read its markers. Throws, naming the robots whose
  // peers are missing.
  void wait_for_peers(std::chrono::nanoseconds timeout, bool lockstep) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    const auto left = [&] {
      return std::max<std::chrono::nanoseconds>(deadline - std::chrono::steady_clock::now(), {});
    };
    std::string missing;
    for (auto& [id, r] : served_) {
      RobotEndpoints& io = r->io;
      if (!dds::wait_for_peers(left(), app::stop_flag(), 1, io.raw_heading, io.loopback, io.downlink, io.raw_command,
                               io.uplink) ||
          (lockstep && !dds::wait_for_peers(left(), app::stop_flag(), 2, io.step_markers))) {
        if (app::stop_requested()) return;
        missing += (missing.empty() ? "" : ", ") + std::to_string(id);
      }
    }
    if (!missing.empty()) {
      throw std::runtime_error("the robot or operator of robot_id " + missing +
                               " did not match the netem's topics within run.discovery_timeout");
    }
  }

  // Waits for every reader to acknowledge every writer (node_support.hpp), with one
  // deadline for all robots.
  void flush(std::chrono::nanoseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    for (auto& [id, r] : served_) {
      RobotEndpoints& io = r->io;
      dds::flush_writers("netem", deadline, io.uplink, io.loopback, io.downlink, io.step_markers, io.link_config,
                         io.stats, io.events);
    }
  }

  void run_lockstep() {
    for (auto& [id, r] : served_) r->open_samples(r->scenario.output + "/netem_samples.csv");
    const auto all_finished = [&] {
      for (auto& [id, r] : served_) {
        if (!(r->robot.finished() && r->op.finished())) return false;
      }
      return true;
    };
    while (!all_finished() && !app::stop_requested()) {
      if (!inbox_.wait_for(stall_, [&] { return anything_received() || app::stop_requested(); })) {
        throw std::runtime_error("lockstep stalled: no sample or marker from a robot or an operator within "
                                 "run.discovery_timeout; still waiting for " + unfinished_upstreams());
      }
      drain(/*lockstep=*/true);
      // A source's promise covers its samples: offer them, then release everything that
      // is decided (release <= promise + hold) and promise it onward.
      for (auto& [id, r] : served_) {
        core::NetemLinks& l = r->links;
        if (r->robot.promise().time > r->robot_done && r->robot.covers(r->robot.promise().time)) {
          const core::StepPromise p = r->robot.promise();
          release(*r, l.uplink(), r->io.uplink, p.time + l.uplink_hold(), false, r->uplink_sent);
          release(*r, l.loopback(), r->io.loopback, p.time + l.loopback_hold(), false, r->loopback_sent);
          mark(*r, dds::MarkerSource::kUplink, p.time + l.uplink_hold(), r->uplink_sent, p.final);
          mark(*r, dds::MarkerSource::kLoopback, p.time + l.loopback_hold(), r->loopback_sent, p.final);
          r->robot_done = p.final ? std::numeric_limits<TimeNs>::max() : p.time;
        }
        if (r->op.promise().time > r->operator_done && r->op.covers(r->op.promise().time)) {
          const core::StepPromise p = r->op.promise();
          release(*r, l.downlink(), r->io.downlink, p.time + l.downlink_hold(), false, r->downlink_sent);
          mark(*r, dds::MarkerSource::kDownlink, p.time + l.downlink_hold(), r->downlink_sent, p.final);
          r->operator_done = p.final ? std::numeric_limits<TimeNs>::max() : p.time;
        }
      }
    }
  }

  // Each robot is served on its own clock (steady_now - its epoch) from its announcement
  // on; the loop sleeps until the earliest release of any robot.
  void run_realtime() {
    const auto started_by = std::chrono::steady_clock::now() + stall_;
    while (!app::stop_requested()) {
      take_run_starts();
      bool all_started = true, all_done = true;
      TimeNs wake = std::numeric_limits<TimeNs>::max();  // steady clock
      const TimeNs now_abs = app::steady_now();
      for (auto& [id, r] : served_) {
        if (!r->epoch) {
          all_started = false;
          all_done = false;
          continue;
        }
        const std::optional<TimeNs> w = r->schedule->next_wake(now_abs - *r->epoch, r->links.next_release());
        if (!w) continue;  // served
        all_done = false;
        wake = std::min(wake, *r->epoch + *w);
      }
      if (all_started && all_done) break;
      if (!all_started && std::chrono::steady_clock::now() >= started_by) throw_unstarted();
      if (!all_started) wake = std::min(wake, now_abs + 10'000'000);  // look for announcements
      const auto deadline =
          dds::Inbox::Clock::now() + std::chrono::nanoseconds(std::max<TimeNs>(0, wake - app::steady_now()));
      inbox_.wait_until(deadline, [&] { return anything_received() || app::stop_requested(); });
      drain(/*lockstep=*/false);
      const TimeNs abs = app::steady_now();
      for (auto& [id, r] : served_) {
        if (!r->epoch) continue;
        const TimeNs t = abs - *r->epoch;
        release(*r, r->links.uplink(), r->io.uplink, t, true, r->uplink_sent);
        release(*r, r->links.loopback(), r->io.loopback, t, true, r->loopback_sent);
        release(*r, r->links.downlink(), r->io.downlink, t, true, r->downlink_sent);
        // Periodic statistics during the run; the final ones (stamped after the end) only
        // from finish(), so that a reader can tell them apart.
        if (r->schedule->stats_due(t)) publish_stats(*r, t);
      }
    }
  }

  void finish(bool lockstep) {
    for (auto& [id, r] : served_) {
      if (r->samples) r->samples->close();
      const TimeNs t = lockstep || !r->epoch ? core::seconds_to_ns(r->scenario.duration, "duration")
                                             : app::steady_now() - *r->epoch;
      publish_stats(*r, t);
      const std::string who = served_.size() > 1 ? "netem: robot " + std::to_string(id) + " " : "netem: ";
      print(who, "uplink", r->links.uplink().stats());
      print(who, "loopback", r->links.loopback().stats());
      print(who, "downlink", r->links.downlink().stats());
      if (r->offset.n > 0) {
        std::printf("%sclock offset + transport (heading arrival - stamp): min %.1f us, mean %.1f us, max %.1f us "
                    "over %llu samples\n",
                    who.c_str(), static_cast<double>(r->offset.min) / 1e3, r->offset.mean / 1e3,
                    static_cast<double>(r->offset.max) / 1e3, static_cast<unsigned long long>(r->offset.n));
      }
    }
    if (foreign_ > 0) {
      std::printf("netem: ignored %llu samples whose robot_id is not their partition's robot\n",
                  static_cast<unsigned long long>(foreign_));
    }
    for (auto& [id, r] : served_) {
      const std::string who = served_.size() > 1 ? "netem: robot " + std::to_string(id) + ": " : "netem: ";
      std::printf("%s%llu raw headings and %llu raw commands from unexpected writers (%s)\n", who.c_str(),
                  static_cast<unsigned long long>(r->io.raw_heading.unexpected_samples()),
                  static_cast<unsigned long long>(r->io.raw_command.unexpected_samples()),
                  r->io.raw_command.refuses_unexpected() ? "refused" : "used: plain DDS");
    }
  }

 private:
  // Real time: a robot's announcement starts its service (and its epoch goes into its
  // link configuration, so that a robot restarted during the run joins it).
  void take_run_starts() {
    for (auto& [id, r] : served_) take_run_starts(*r);
  }

  void take_run_starts(Served& r) {
    r.io.run_start.take(starts_);
    for (const auto& s : starts_) {
      if (!ours(r, s) || r.epoch) continue;
      r.epoch = s.epoch_ns();
      r.config.run_epoch_ns(s.epoch_ns());
      r.config.run_duration_ns(s.duration_ns());
      r.config.config_version(2);
      r.io.link_config.write(r.config);
      // Samples taken just before the end are still held: serve them, with a margin.
      r.schedule.emplace(s.duration_ns(),
                         s.duration_ns() + std::max(r.links.loopback_hold(), r.links.downlink_hold()) + 200'000'000,
                         core::kNsPerSecond);
      const TimeNs now = app::steady_now() - s.epoch_ns();
      const std::string& out = r.scenario.output;
      if (now > 0) {  // t = 0 is start_delay after the robot's announcement: we are late
        dds::publish_event(r.io.events, r.id, now, "netem", dds::Severity::kWarning, "joined",
                           "netem joined the run in progress at t = " + std::to_string(core::to_seconds(now)) + " s");
        r.open_samples(out + "/netem_samples.joined-" + std::to_string(now / 1'000'000) + "ms.csv");
      } else {
        r.open_samples(out + "/netem_samples.csv");
      }
    }
  }

  // Lockstep: which sources have not finished, and what the netem has of them.
  std::string unfinished_upstreams() const {
    std::string out;
    for (const auto& [id, r] : served_) {
      for (const auto& [who, upstream] : {std::pair<const char*, const core::Upstream*>{"robot ", &r->robot},
                                          std::pair<const char*, const core::Upstream*>{"operator ", &r->op}}) {
        if (upstream->finished()) continue;
        out += (out.empty() ? "" : ", ") + (who + std::to_string(id)) + " (" + core::describe(*upstream) + ")";
      }
    }
    return out;
  }

  [[noreturn]] void throw_unstarted() const {
    std::string ids;
    for (const auto& [id, r] : served_) {
      if (!r->epoch) ids += (ids.empty() ? "" : ", ") + std::to_string(id);
    }
    throw std::runtime_error("no run start from robot_id " + ids + " within run.discovery_timeout");
  }

  bool anything_received() const {
    for (const auto& [id, r] : served_) {
      const RobotEndpoints& io = r->io;
      if (io.raw_heading.available() + io.raw_command.available() + io.markers.available() +
              io.run_start.available() > 0) {
        return true;
      }
    }
    return false;
  }

  // Whether a sample taken in r's partition is r's; if not, it is counted.
  template <typename Sample>
  bool ours(const Served& r, const Sample& s) {
    if (s.robot_id() == r.id) return true;
    ++foreign_;
    return false;
  }

  void drain(bool lockstep) {
    for (auto& [id, r] : served_) drain(*r, lockstep);
  }

  // New samples into r's links (in lockstep the transport takes no emulated time). In real
  // time a robot's samples count only once it has announced its run.
  void drain(Served& r, bool lockstep) {
    if (!lockstep) take_run_starts(r);  // before the samples: the first ones may come with it
    const TimeNs now = r.epoch ? app::steady_now() - *r.epoch : 0;
    dds::report_unexpected_writers(r.io.raw_heading, r.io.events, r.id, now, "netem");
    dds::report_unexpected_writers(r.io.raw_command, r.io.events, r.id, now, "netem");
    r.io.raw_heading.take(headings_);
    for (const auto& w : headings_) {
      if (!ours(r, w) || (!lockstep && !r.epoch)) continue;
      const TimeNs received = lockstep ? w.stamp_ns() : app::steady_now() - *r.epoch;
      if (!lockstep) r.offset.add(received - w.stamp_ns());
      log(r, dds::LinkId::kUplink, w.stamp_ns(), r.links.uplink().offer(w.stamp_ns(), dds::from_wire(w), received));
      log(r, dds::LinkId::kLoopback, w.stamp_ns(), r.links.loopback().offer(w.stamp_ns(), dds::from_wire(w), received));
      r.robot.on_samples(1);
    }
    r.io.raw_command.take(commands_);
    for (const auto& w : commands_) {
      if (!ours(r, w) || (!lockstep && !r.epoch)) continue;
      const TimeNs received = lockstep ? w.stamp_ns() : app::steady_now() - *r.epoch;
      const auto offered = r.links.downlink().offer(w.stamp_ns(), dds::from_wire(w), received);
      log(r, dds::LinkId::kDownlink, w.stamp_ns(), offered);
      // Only a scheduled command is kept for its release. A second sample with a stamp
      // already offered is a duplicate (the link counts it) and never replaces the first.
      if (offered.fate == core::PlayoutBuffer<core::CommandSample>::Fate::kScheduled) {
        r.commands_by_stamp.emplace(w.stamp_ns(), w);
      }
      r.op.on_samples(1);
    }
    r.io.markers.take(markers_);
    for (const auto& m : markers_) {
      if (!ours(r, m)) continue;
      if (m.source() == static_cast<std::uint8_t>(dds::MarkerSource::kRobot)) r.robot.on_promise(dds::from_wire(m));
      if (m.source() == static_cast<std::uint8_t>(dds::MarkerSource::kOperator)) r.op.on_promise(dds::from_wire(m));
    }
  }

  // One row per offer: what the emulated network did to it (the delay histograms).
  template <typename Offered>
  static void log(Served& r, dds::LinkId link, TimeNs stamp, const Offered& o) {
    if (!r.samples) return;
    r.samples->row(std::array<double, 4>{core::to_seconds(stamp), static_cast<double>(link),
                                         static_cast<double>(o.fate), core::to_seconds(o.network_delay)});
  }

  void release(Served& r, core::PlayoutBuffer<core::HeadingSample>& link,
               dds::Writer<::ddmr::HeadingSamplePubSubType>& out, TimeNs now, bool record_error, std::uint64_t& sent) {
    released_headings_.clear();
    link.release_due(now, released_headings_);
    for (const auto& x : released_headings_) {
      out.write(dds::to_wire(r.id, ++sent, x.stamp, x.payload));
      if (record_error) link.record_release_error(app::steady_now() - *r.epoch - x.release_at);
    }
  }

  void release(Served& r, core::PlayoutBuffer<core::CommandSample>& link, dds::Writer<::ddmr::CommandPubSubType>& out,
               TimeNs now, bool record_error, std::uint64_t& sent) {
    released_commands_.clear();
    link.release_due(now, released_commands_);
    for (const auto& x : released_commands_) {
      auto it = r.commands_by_stamp.find(x.stamp);
      ::ddmr::Command w = it->second;  // every released stamp was offered, hence stored
      w.seq(++sent);
      out.write(w);
      r.commands_by_stamp.erase(r.commands_by_stamp.begin(), std::next(it));
      if (record_error) link.record_release_error(app::steady_now() - *r.epoch - x.release_at);
    }
  }

  static void mark(Served& r, dds::MarkerSource source, TimeNs time, std::uint64_t sent, bool final) {
    r.io.step_markers.write(dds::to_wire(r.id, source, core::StepPromise{time, sent, final}));
  }

  static void publish_stats(Served& r, TimeNs t) {
    r.io.stats.write(dds::to_wire(r.id, dds::LinkId::kUplink, t, r.links.uplink().stats()));
    r.io.stats.write(dds::to_wire(r.id, dds::LinkId::kLoopback, t, r.links.loopback().stats()));
    r.io.stats.write(dds::to_wire(r.id, dds::LinkId::kDownlink, t, r.links.downlink().stats()));
  }

  static void print(const std::string& who, const char* name, const core::LinkStats& s) {
    std::printf(
        "%s%-8s received %llu, delivered %llu, lost %llu, late %llu, duplicated %llu, reordered %llu, truncated %llu",
        who.c_str(), name, static_cast<unsigned long long>(s.received), static_cast<unsigned long long>(s.delivered),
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

  dds::Inbox& inbox_;
  std::map<std::uint32_t, std::unique_ptr<Served>> served_;
  std::chrono::nanoseconds stall_{};
  std::uint64_t foreign_ = 0;
  std::vector<::ddmr::HeadingSample> headings_;
  std::vector<::ddmr::Command> commands_;
  std::vector<::ddmr::StepMarker> markers_;
  std::vector<::ddmr::RunStart> starts_;
  std::vector<core::PlayoutBuffer<core::HeadingSample>::Released> released_headings_;
  std::vector<core::PlayoutBuffer<core::CommandSample>::Released> released_commands_;
};

// The robots to serve: the --scenario one, then one per --serve file, each with the same
// command-line overrides. They share the netem's domain and clock; their robot ids and
// output folders must differ.
std::vector<core::Scenario> served_scenarios(const app::NodeOptions& options, const std::vector<std::string>& more) {
  std::vector<core::Scenario> out{app::resolve_scenario(options)};
  if (!more.empty() && options.robot_id) {
    throw core::ConfigError("--robot-id", "cannot be combined with --serve: each scenario names its robot_id");
  }
  if (!more.empty() && options.output) {
    throw core::ConfigError("--output", "cannot be combined with --serve: each scenario names its output folder");
  }
  std::set<std::uint32_t> ids{out.front().run.robot_id};
  std::set<std::string> outputs{out.front().output};
  for (const std::string& path : more) {
    app::NodeOptions o = options;
    o.scenario_path = path;
    core::Scenario s = app::resolve_scenario(o);
    if (s.run.clock != out.front().run.clock) {
      throw core::ConfigError("run.clock", path + " runs on another clock than " + options.scenario_path);
    }
    if (!ids.insert(s.run.robot_id).second) {
      throw core::ConfigError("run.robot_id", path + " serves robot_id " + std::to_string(s.run.robot_id) +
                                                  ", which another scenario of this netem serves already");
    }
    if (!outputs.insert(s.output).second) {
      throw core::ConfigError("output", path + " writes to " + s.output + ", as another scenario of this netem");
    }
    out.push_back(std::move(s));
  }
  return out;
}

int netem_main(int argc, char** argv) {
  app::NodeOptions options;
  std::vector<std::string> more;
  return app::run_node(
      "netem", argc, argv, "ddmr-netem: the emulated network and its constant-delay playout",
      [&](CLI::App& cli) {
        app::add_node_options(cli, options);
        cli.add_option("--serve", more, "also serve the robot of this scenario file (repeatable; one per robot)");
      },
      [&] {
        const std::vector<core::Scenario> robots = served_scenarios(options, more);
        const core::Scenario& first = robots.front();
        const bool lockstep = first.run.clock == core::ClockMode::kLockstep;
        for (const core::Scenario& s : robots) {
          if (!lockstep) core::validate_for_realtime(s);
          core::require_writable_folder(s.output, "output");
        }
        if (options.quiet) spdlog::set_level(spdlog::level::warn);
        const auto timeout = app::discovery_timeout(first);

        dds::Participant participant(dds::node_participant(options, first, "netem"));
        dds::Inbox inbox;
        const app::StopWatch wake_on_stop([&inbox] { inbox.notify(); });
        NetemNode node(robots, participant, inbox);

        node.announce();
        node.wait_for_peers(timeout, lockstep);
        if (lockstep) {
          node.run_lockstep();
        } else {
          node.run_realtime();
        }
        node.finish(lockstep);
        node.flush(timeout);
        return app::stop_requested() ? 130 : 0;
      });
}

}  // namespace
}  // namespace ddmr

int main(int argc, char** argv) { return ddmr::dds::end_process(ddmr::netem_main(argc, argv)); }
