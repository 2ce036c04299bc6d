#pragma once
// The netem's transport, per served robot: its endpoints in the robot's DDS partition,
// the core's ports as DDS writers (and netem_samples.csv), and the drain that hands every
// received sample to the core.
#include <fmt/format.h>

#include <array>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "app/background_csv.hpp"
#include "app/steady_clock.hpp"
#include "core/nodes/netem_node.hpp"
#include "dds/conversions.hpp"
#include "dds/node_support.hpp"
#include "dds/participant.hpp"
#include "stats_publisher.hpp"

namespace ddmr::netem {

struct Endpoints {
  Endpoints(dds::Participant& p, const std::string& partition, dds::Inbox& inbox)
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

  bool anything_received() const {
    return raw_heading.available() + raw_command.available() + markers.available() + run_start.available() > 0;
  }
  // Each robot's robot and operator matched (each waits for its own peers before it
  // sends); in lockstep both read its markers.
  bool wait_for_peers(std::chrono::nanoseconds timeout, bool lockstep) const {
    return dds::wait_for_peers(timeout, app::stop_flag(), 1, raw_heading, loopback, downlink, raw_command, uplink) &&
           (!lockstep || dds::wait_for_peers(timeout, app::stop_flag(), 2, step_markers));
  }
  void flush(std::chrono::steady_clock::time_point deadline) {
    dds::flush_writers("netem", deadline, uplink, loopback, downlink, step_markers, link_config, stats, events);
  }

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

class Ports final : public core::NetemPorts {
 public:
  Ports(Endpoints& io, std::uint32_t robot_id, StatsPublisher& stats) : io_(io), id_(robot_id), stats_(stats) {}

  void uplink(const core::HeadingMessage& m) override { io_.uplink.write(dds::to_wire(m)); }
  void loopback(const core::HeadingMessage& m) override { io_.loopback.write(dds::to_wire(m)); }
  void downlink(const core::CommandMessage& m) override {
    dds::to_wire(m, downlink_wire_);  // reused: no allocation on the release path
    io_.downlink.write(downlink_wire_);
  }
  void marker(core::MarkerSource link, const core::StepPromise& p) override {
    io_.step_markers.write(dds::to_wire(core::MarkerMessage{id_, link, p}));
  }
  void link_config(const core::LinkConfig& c) override { io_.link_config.write(dds::to_wire(c)); }
  void stats(core::LinkId link, core::TimeNs t, const core::LinkStats& s) override {
    stats_.publish(io_.stats, dds::to_wire(id_, link, t, s));  // off the release path
  }
  void event(const core::Event& e) override { dds::publish_event(io_.events, id_, "netem", e); }
  // link: 0 uplink, 1 loopback, 2 downlink; fate: 0 delivered, 1 lost, 2 late, 3 duplicate
  void offered(core::TimeNs stamp, core::LinkId link, int fate, core::TimeNs delay) override {
    if (!samples_) return;
    samples_->row(std::array<double, 4>{core::to_seconds(stamp), static_cast<double>(link), static_cast<double>(fate),
                                        core::to_seconds(delay)});
  }
  // netem_samples.csv, written by a thread of its own (app::BackgroundCsv): the drain
  // that offers the samples, on the release path's thread, only queues the rows.
  void open_samples(const std::string& path) {
    samples_ = std::make_unique<app::BackgroundCsv<4>>(
        path, std::vector<std::string>{"time", "link", "fate", "network_delay"});
  }
  void close() {
    if (!samples_) return;
    samples_->close();
    if (samples_->full_waits() > 0) {
      spdlog::warn("netem: the loop waited {} times for the writer of {} (its queue was full)",
                   samples_->full_waits(), samples_->path());
    }
  }

 private:
  Endpoints& io_;
  std::uint32_t id_;
  StatsPublisher& stats_;
  ::ddmr::Command downlink_wire_;
  std::unique_ptr<app::BackgroundCsv<4>> samples_;
};

// One served robot: its endpoints, ports and core.
class Served {
 public:
  Served(const core::Scenario& s, dds::Participant& p, dds::Inbox& inbox, StatsPublisher& stats)
      : io(p, dds::robot_partition(s.run.robot_id), inbox), ports(io, s.run.robot_id, stats), node(s, ports) {}

  // Everything received: in real time the run's announcement first (the first samples
  // may come with it; a robot's samples count only once its run started).
  void drain(bool lockstep) {
    if (!lockstep) take_run_starts();
    const core::TimeNs now = node.started() ? app::steady_now() - node.epoch() : 0;
    const std::uint32_t id = node.robot_id();
    dds::report_unexpected_writers(io.raw_heading, io.events, id, now, "netem");
    dds::report_unexpected_writers(io.raw_command, io.events, id, now, "netem");
    // The transport takes no emulated time in lockstep: a sample arrives at its stamp.
    const auto received = [&](core::TimeNs stamp) {
      return lockstep || !node.started() ? stamp : app::steady_now() - node.epoch();
    };
    dds::feed(io.raw_heading, headings_,
              [&](const core::HeadingMessage& m) { node.on_raw_heading(m, received(m.stamp)); });
    dds::feed(io.raw_command, commands_,
              [&](const core::CommandMessage& m) { node.on_raw_command(m, received(m.stamp)); });
    dds::feed(io.markers, markers_, [&](const core::MarkerMessage& m) { node.on_marker(m); });
  }

  void take_run_starts() {
    dds::feed(io.run_start, starts_, [&](const core::RunStart& s) {
      const core::TimeNs now = app::steady_now() - s.epoch;
      if (!node.on_run_start(s, now)) return;
      const std::string& out = node.scenario().output;
      ports.open_samples(now > 0 ? out + "/netem_samples.joined-" + std::to_string(now / 1'000'000) + "ms.csv"
                                 : out + "/netem_samples.csv");
    });
  }

  core::NetemSummary summary() const {
    core::NetemSummary s = node.summary();
    s.unexpected_raw_headings = dds::unexpected_writers(io.raw_heading);
    s.unexpected_raw_commands = dds::unexpected_writers(io.raw_command);
    return s;
  }

  Endpoints io;
  Ports ports;
  core::NetemNode node;

 private:
  std::vector<::ddmr::HeadingSample> headings_;
  std::vector<::ddmr::Command> commands_;
  std::vector<::ddmr::StepMarker> markers_;
  std::vector<::ddmr::RunStart> starts_;
};

// The summary's console lines (netem_summary.json has them all), prefixed "netem: ", or
// "netem: robot 2 " when the netem serves several robots.
inline void print(const core::NetemSummary& s, bool several) {
  const std::string who = several ? "netem: robot " + std::to_string(s.robot_id) + " " : "netem: ";
  const auto link = [&](const char* name, const core::LinkStats& l) {
    fmt::print("{}{:<8} received {}, delivered {}, lost {}, late {}, duplicated {}, reordered {}, truncated {}", who,
               name, l.received, l.delivered, l.lost, l.late, l.duplicated, l.reordered, l.truncated);
    if (l.release_errors > 0) {
      fmt::print("; release error min {:.1f} us, mean {:.1f} us, p99 {:.1f} us, max {:.1f} us",
                 static_cast<double>(l.release_error_min) / 1e3, l.release_error_mean / 1e3,
                 static_cast<double>(l.release_error_p99) / 1e3, static_cast<double>(l.release_error_max) / 1e3);
    }
    fmt::print("\n");
  };
  link("uplink", s.uplink);
  link("loopback", s.loopback);
  link("downlink", s.downlink);
  if (s.clock_offset.n > 0) {
    fmt::print("{}clock offset + transport (heading arrival - stamp): min {:.1f} us, mean {:.1f} us, max {:.1f} us "
               "over {} samples\n",
               who, static_cast<double>(s.clock_offset.min) / 1e3, s.clock_offset.mean / 1e3,
               static_cast<double>(s.clock_offset.max) / 1e3, s.clock_offset.n);
  }
  fmt::print("{}{} raw headings and {} raw commands from unexpected writers ({})\n",
             several ? "netem: robot " + std::to_string(s.robot_id) + ": " : who, s.unexpected_raw_headings.samples,
             s.unexpected_raw_commands.samples, s.unexpected_raw_commands.refused ? "refused" : "used: plain DDS");
  std::fflush(stdout);
}

}  // namespace ddmr::netem
