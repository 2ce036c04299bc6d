#pragma once
// --record-all: every heading and command sample as raw, delayed to the operator and
// delayed to the robot, the link configuration, the design, the run start and the
// lockstep markers, one CSV each in the output folder, so that a run can be replayed
// sample by sample. The tap reads only the topics the operator does not consume itself;
// what the operator does read (uplink, markers, link configuration, run start) it hands
// over, rather than have every such sample delivered twice.
#include <string>
#include <vector>

#include "core/record/csv_writer.hpp"
#include "dds/inbox.hpp"
#include "dds/participant.hpp"
#include "dds/reader.hpp"

namespace ddmr::op {

class SampleTap {
 public:
  SampleTap(dds::Participant& participant, const std::string& folder, std::uint32_t robot_id);

  // Writes whatever arrived on the tap's own readers since the last call.
  void drain();
  // What the operator received itself.
  void record_uplink(const std::vector<::ddmr::HeadingSample>& batch);
  void record_uplink(const ::ddmr::HeadingSample& h);
  void record_markers(const std::vector<::ddmr::StepMarker>& batch);
  void record_marker(const ::ddmr::StepMarker& m);
  void record(const ::ddmr::LinkConfig& c);
  void record(const ::ddmr::RunStart& r);
  void close();

 private:
  template <class Batch, class ToRow>
  void write_mine(const Batch& batch, core::CsvWriter& csv, ToRow to_row);
  template <class Reader, class Batch, class ToRow>
  void drain_one(Reader& reader, Batch& batch, core::CsvWriter& csv, ToRow to_row);

  std::uint32_t robot_id_;
  dds::Inbox inbox_;  // nobody waits on it: the tap is drained by the operator's loop
  dds::Reader<::ddmr::HeadingSamplePubSubType> heading_raw_, heading_loopback_;
  dds::Reader<::ddmr::CommandPubSubType> command_raw_, command_downlink_;
  dds::Reader<::ddmr::DesignParametersPubSubType> design_;
  core::CsvWriter heading_raw_csv_, heading_uplink_csv_, heading_loopback_csv_, command_raw_csv_,
      command_downlink_csv_, link_config_csv_, design_csv_, run_start_csv_, markers_csv_;
  std::vector<::ddmr::HeadingSample> headings_;
  std::vector<::ddmr::Command> commands_;
  std::vector<::ddmr::DesignParameters> designs_;
};

}  // namespace ddmr::op
