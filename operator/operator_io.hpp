#pragma once
// The operator's transport: its DDS endpoints, the core's ports as DDS writers and the
// recorder, and the drain that hands every received sample to the core or the recorder.
#include <fmt/format.h>

#include <chrono>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "app/node_app.hpp"
#include "core/nodes/operator_node.hpp"
#include "dds/conversions.hpp"
#include "dds/node_support.hpp"
#include "dds/participant.hpp"
#include "record_thread.hpp"
#include "recorder.hpp"
#include "sample_tap.hpp"

namespace ddmr::op {

struct Endpoints {
  explicit Endpoints(dds::Participant& p)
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

  bool anything_received() const {
    return uplink.available() + markers.available() + robot_telemetry.available() + stats.available() +
               events_in.available() + timing_in.available() >
           0;
  }
  bool flush(std::chrono::nanoseconds timeout) {
    return dds::flush_writers("operator", timeout, command, step_markers, design, telemetry, events, timing);
  }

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

class Ports final : public core::OperatorPorts {
 public:
  Ports(Endpoints& io, Recorder& recorder, std::uint32_t robot_id) : io_(io), recorder_(recorder), id_(robot_id) {}

  // Real time: the records go through `thread` (null: recorded here, as lockstep does).
  void record_through(RecordThread* thread) { thread_ = thread; }

  void command(const core::CommandMessage& m) override {
    dds::to_wire(m, command_wire_);  // reused: no allocation on the loop
    io_.command.write(command_wire_);
  }
  void telemetry(core::TimeNs t, const core::OuterLayerOutput& out, const core::DelayedHeading& psi) override {
    const ::ddmr::OperatorTelemetry w = dds::to_wire(id_, t, out, psi);
    io_.telemetry.write(w);
    if (thread_ != nullptr) {
      thread_->operator_row(w);
    } else {
      recorder_.on_operator(w);
    }
  }
  void model_tick(core::TimeNs t, const core::OuterLayerOutput& out) override { recorder_.on_operator_model(out, t); }
  void marker(const core::StepPromise& p) override {
    io_.step_markers.write(dds::to_wire(core::MarkerMessage{id_, core::MarkerSource::kOperator, p}));
  }
  void event(const core::Event& e) override { dds::publish_event(io_.events, id_, "operator", e); }

 private:
  Endpoints& io_;
  Recorder& recorder_;
  std::uint32_t id_;
  RecordThread* thread_ = nullptr;
  ::ddmr::Command command_wire_;
};

// Everything received so far: the netem's state and samples into the core, what the
// others report into the recorder (and, with --record-all, into the tap).
class Drain {
 public:
  Drain(Endpoints& io, core::OperatorNode& node, Recorder& recorder, SampleTap* tap, std::uint32_t robot_id)
      : io_(io), node_(node), recorder_(recorder), tap_(tap), id_(robot_id) {}

  // Real time: the records go through `thread`, which also calls records() (null: all
  // here, as lockstep does).
  void record_through(RecordThread* thread) { thread_ = thread; }

  void operator()(std::optional<core::TimeNs> now) {
    const core::TimeNs t = now ? *now : 0;
    dds::report_unexpected_writers(io_.uplink, io_.events, id_, t, "operator");
    dds::feed(io_.link_config, configs_, [&](const core::LinkConfig& c) { node_.on_link_config(c, t); });
    dds::feed(io_.uplink, headings_, [&](const core::HeadingMessage& m) { node_.on_uplink_heading(m, now); });
    dds::feed(io_.markers, markers_, [&](const core::MarkerMessage& m) { node_.on_marker(m); });
    if (thread_ != nullptr) {
      thread_->uplink(headings_);
      thread_->markers(markers_);
      return;
    }
    if (tap_ != nullptr) {
      tap_->record_uplink(headings_);
      tap_->record_markers(markers_);
    }
    records();
  }

  // What the others report.
  void records() {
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

 private:
  Endpoints& io_;
  core::OperatorNode& node_;
  Recorder& recorder_;
  SampleTap* tap_;  // --record-all, else null
  std::uint32_t id_;
  RecordThread* thread_ = nullptr;
  std::vector<::ddmr::LinkConfig> configs_;
  std::vector<::ddmr::HeadingSample> headings_;
  std::vector<::ddmr::StepMarker> markers_;
  std::vector<::ddmr::RobotTelemetry> robot_;
  std::vector<::ddmr::LinkStats> stats_;
  std::vector<::ddmr::Event> events_;
  std::vector<::ddmr::LoopTiming> timings_;
};

// After the run: keeps draining until `done` (the robot's telemetry is complete, the
// netem's final statistics are in) or the timeout.
template <class DrainAll, class Done>
bool record_until(Endpoints& io, DrainAll drain_all, std::chrono::nanoseconds timeout, Done done) {
  const auto deadline = dds::Inbox::Clock::now() + timeout;
  while (!done() && !app::stop_requested()) {
    if (!io.inbox.wait_until(deadline, [&] { return io.anything_received() || app::stop_requested(); })) break;
    drain_all();
  }
  drain_all();
  return done();
}

// The core's summary with what only DDS knows.
inline core::OperatorSummary summary(const core::OperatorNode& node, const Endpoints& io,
                                     const std::optional<core::LoopTiming::Report>& timing) {
  core::OperatorSummary s = node.summary();
  s.loop_timing = timing;
  s.unexpected_uplink_headings = dds::unexpected_writers(io.uplink);
  return s;
}

}  // namespace ddmr::op
