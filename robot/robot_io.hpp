#pragma once
// The robot's transport: its DDS endpoints, the core's ports as DDS writers (and the
// robot's own log), and the drain that hands every received sample to the core.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <cstdio>

#include <algorithm>
#include <array>
#include <chrono>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "app/background_csv.hpp"
#include "core/nodes/robot_node.hpp"
#include "dds/conversions.hpp"
#include "dds/node_support.hpp"
#include "dds/participant.hpp"

namespace ddmr::robot {

struct Endpoints {
  // `deadline`: what DDS should report as overdue on the two streams the loop lives on.
  Endpoints(dds::Participant& p, std::optional<std::chrono::nanoseconds> deadline)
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

  bool anything_received() const { return loopback.available() + downlink.available() + markers.available() > 0; }

  bool flush(const char* node, std::chrono::nanoseconds timeout) {
    return dds::flush_writers(node, timeout, heading, step_markers, telemetry, run_start, events, timing);
  }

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

// The robot's own record, written whatever happens to the network or the operator (the
// operator's recorder only has what reached it): the signals of a fault. A thread of its
// own writes it (app::BackgroundCsv): no formatting or I/O in the loop.
inline std::string log_path(const std::string& output, core::TimeNs join) {
  if (join == 0) return output + "/robot_log.csv";
  return output + "/robot_log.joined-" + std::to_string(join / 1'000'000) + "ms.csv";  // a restart keeps the first
}

// Telemetry rows per DDS sample: 10 ms of them at the record period, 1 to 16 (the IDL's
// bound). DDS's cost is per sample, so a sample per row was a sixth of the samples a
// lockstep period moves; 10 ms is no delay worth the name to a recorder.
inline std::size_t telemetry_rows_per_sample(core::TimeNs record_period) {
  constexpr core::TimeNs kSpan = 10'000'000;  // [ns]
  constexpr std::size_t kMaxRows = 16;         // sequence<RobotStateRow, 16>
  if (record_period <= 0) throw std::invalid_argument("telemetry_rows_per_sample: record period must be > 0");
  return std::clamp<std::size_t>(static_cast<std::size_t>(kSpan / record_period), 1, kMaxRows);
}

class Ports final : public core::RobotPorts {
 public:
  Ports(Endpoints& io, std::uint32_t robot_id, const std::string& log, core::TimeNs record_period)
      : io_(io),
        id_(robot_id),
        rows_per_sample_(telemetry_rows_per_sample(record_period)),
        log_(log, {"time", "mode", "v", "phi", "phi_rate", "voltage_l", "voltage_r", "current_l", "current_r", "w1",
                   "w2", "w2_tilde", "psi5"}) {
    batch_.robot_id(robot_id);
    batch_.rows().reserve(rows_per_sample_);  // reused: no allocation per row
  }

  void heading(const core::HeadingMessage& m) override { io_.heading.write(dds::to_wire(m)); }
  void telemetry(const core::RobotReport& r, const core::DelayedHeading& psi) override {
    log_.row(std::array<double, 13>{core::to_seconds(r.t), static_cast<double>(r.mode), r.v, r.phi, r.phi_rate,
                                    r.voltage_l, r.voltage_r, r.current_l, r.current_r, r.w1, r.w2, r.w2_tilde,
                                    psi.psi5});
    batch_.rows().push_back(dds::to_wire(r, psi));
    if (batch_.rows().size() >= rows_per_sample_) send_telemetry();
  }
  void marker(const core::StepPromise& p) override {
    io_.step_markers.write(dds::to_wire(core::MarkerMessage{id_, core::MarkerSource::kRobot, p}));
  }
  void event(const core::Event& e) override { dds::publish_event(io_.events, id_, "robot", e); }
  std::uint64_t telemetry_samples() const { return telemetry_samples_; }
  // After the run: the rows of a batch not yet full go out too.
  void close() {
    if (!batch_.rows().empty()) send_telemetry();
    log_.close();
    if (log_.full_waits() > 0) {
      spdlog::warn("robot: the loop waited {} times for the writer of {} (its queue was full)", log_.full_waits(),
                   log_.path());
    }
  }

 private:
  void send_telemetry() {
    io_.telemetry.write(batch_);
    batch_.rows().clear();
    ++telemetry_samples_;
  }

  Endpoints& io_;
  std::uint32_t id_;
  std::size_t rows_per_sample_;
  ::ddmr::RobotTelemetry batch_;
  std::uint64_t telemetry_samples_ = 0;
  app::BackgroundCsv<13> log_;
};

// Everything received so far into the core: the peers' state first (a refusal acts on
// the samples that follow), then the samples and the netem's promises.
class Drain {
 public:
  Drain(Endpoints& io, core::RobotNode& node, std::uint32_t robot_id) : io_(io), node_(node), id_(robot_id) {}

  void operator()(std::optional<core::TimeNs> now) {
    const core::TimeNs t = now ? *now : 0;
    dds::feed(io_.link_config, configs_, [&](const core::LinkConfig& c) { node_.on_link_config(c, t); });
    dds::feed(io_.design, designs_, [&](const core::DesignAnnouncement& d) { node_.on_design(d, t); });
    dds::report_unexpected_writers(io_.loopback, io_.events, id_, t, "robot");
    dds::report_unexpected_writers(io_.downlink, io_.events, id_, t, "robot");
    report_lost_writers(t);
    dds::feed(io_.loopback, headings_, [&](const core::HeadingMessage& m) { node_.on_loopback_heading(m, now); });
    dds::feed(io_.downlink, commands_, [&](const core::CommandMessage& m) { node_.on_command(m, now); });
    dds::feed(io_.markers, markers_, [&](const core::MarkerMessage& m) { node_.on_marker(m); });
  }

 private:
  // DDS's own view of the streams, next to the watchdog's (which acts on the stamps).
  void report_lost_writers(core::TimeNs t) {
    const std::uint64_t lost = io_.loopback.liveliness_lost() + io_.downlink.liveliness_lost();
    if (lost <= reported_lost_) return;
    dds::publish_event(io_.events, id_, "robot",
                       core::Event{t, core::Severity::kWarning, "writer_lost",
                                   "DDS: " + std::to_string(lost - reported_lost_) +
                                       " writer(s) of the loop-back or command stream lost their liveliness "
                                       "(process gone?)"});
    reported_lost_ = lost;
  }

  Endpoints& io_;
  core::RobotNode& node_;
  std::uint32_t id_;
  std::uint64_t reported_lost_ = 0;
  std::vector<::ddmr::LinkConfig> configs_;
  std::vector<::ddmr::DesignParameters> designs_;
  std::vector<::ddmr::HeadingSample> headings_;
  std::vector<::ddmr::Command> commands_;
  std::vector<::ddmr::StepMarker> markers_;
};

// The core's summary with what only DDS knows.
inline core::RobotSummary summary(const core::RobotNode& node, const Endpoints& io, const Ports& ports,
                                  std::uint64_t waits, const std::optional<core::LoopTiming::Report>& timing) {
  core::RobotSummary s = node.summary();
  s.telemetry_samples = ports.telemetry_samples();
  s.lockstep_waits = waits;
  s.loop_timing = timing;
  s.dds.deadlines_missed = io.loopback.deadlines_missed() + io.downlink.deadlines_missed();
  s.dds.writers_lost = io.loopback.liveliness_lost() + io.downlink.liveliness_lost();
  s.dds.samples_lost = io.loopback.samples_lost() + io.downlink.samples_lost();
  s.unexpected_loopback_headings = dds::unexpected_writers(io.loopback);
  s.unexpected_commands = dds::unexpected_writers(io.downlink);
  return s;
}

// The summary's console lines (robot_summary.json has them all).
inline void print(const core::RobotSummary& s) {
  if (const auto& r = s.loop_timing; r && r->samples > 0) {
    fmt::print("robot: loop timing (period {} ns): min {:.1f} us, mean {:.1f} us, sd {:.1f} us, p99 {:.1f} us, "
               "max {:.1f} us, missed {} of {}\n",
               r->period, r->min_ns / 1e3, r->mean_ns / 1e3, r->stddev_ns / 1e3, r->p99_ns / 1e3, r->max_ns / 1e3,
               r->missed, r->samples);
  }
  fmt::print("robot: {} heading samples sent, {} telemetry rows, {} non-finite steps, {} lockstep waits\n",
             s.heading_samples_sent, s.telemetry_rows, s.non_finite_steps, s.lockstep_waits);
  fmt::print("robot: {} inner steps with saturated voltages (limit {:.3g} V)\n", s.saturated_steps, s.voltage_limit);
  fmt::print("robot: loop-back headings {}\n", core::describe(s.loopback_screen));
  fmt::print("robot: commands {}\n", core::describe(s.downlink_screen));
  fmt::print("robot: ignored {} loop-back headings and {} commands for other robot ids\n",
             s.foreign_loopback_headings, s.foreign_commands);
  if (s.joined_at) {
    fmt::print("robot: joined at t = {:.3f} s; ignored {} loop-back headings of the previous robot\n", *s.joined_at,
               s.ignored_before_join);
  }
  fmt::print("robot: {} mode changes ({} stops, {} re-engagements), final mode {}\n", s.mode_changes, s.stops,
             s.reengagements, core::to_string(s.final_mode));
  if (const core::RebuildCounts& n = s.rebuilds; n.late_samples + n.late_commands + n.foreign_models > 0) {
    fmt::print("robot: model holds: {} loop-back samples too late to rebuild, {} commands past their base, {} with "
               "another reference model\n", n.late_samples, n.late_commands, n.foreign_models);
  }
  fmt::print("robot: DDS reported {} missed deadlines, {} lost writers and {} lost samples on the loop-back and "
             "command streams\n",
             s.dds.deadlines_missed, s.dds.writers_lost, s.dds.samples_lost);
  fmt::print("robot: {} loop-back headings and {} commands from unexpected writers ({})\n",
             s.unexpected_loopback_headings.samples, s.unexpected_commands.samples,
             s.unexpected_commands.refused ? "refused" : "used: plain DDS");
  std::fflush(stdout);
}

}  // namespace ddmr::robot
