#pragma once
// --record-all: the recorder's tap on the topics the operator does not itself consume —
// every heading and command sample as raw, delayed to the operator and delayed to the
// robot, the link configuration, the design, the run start and the lockstep markers —
// one CSV each in the output folder, so that a run can be replayed sample by sample.
#include <string>
#include <vector>

#include "core/csv_writer.hpp"
#include "dds/inbox.hpp"
#include "dds/participant.hpp"
#include "dds/reader.hpp"

namespace ddmr::op {

class SampleTap {
 public:
  SampleTap(dds::Participant& participant, const std::string& folder, std::uint32_t robot_id);

  // Writes whatever arrived since the last call.
  void drain();
  void close();

 private:
  template <class Reader, class Batch, class ToRow>
  void drain_one(Reader& reader, Batch& batch, core::CsvWriter& csv, ToRow to_row);

  std::uint32_t robot_id_;
  dds::Inbox inbox_;  // nobody waits on it: the tap is drained by the operator's loop
  dds::Reader<::ddmr::HeadingSamplePubSubType> heading_raw_, heading_uplink_, heading_loopback_;
  dds::Reader<::ddmr::CommandPubSubType> command_raw_, command_downlink_;
  dds::Reader<::ddmr::LinkConfigPubSubType> link_config_;
  dds::Reader<::ddmr::DesignParametersPubSubType> design_;
  dds::Reader<::ddmr::RunStartPubSubType> run_start_;
  dds::Reader<::ddmr::StepMarkerPubSubType> markers_;
  core::CsvWriter heading_raw_csv_, heading_uplink_csv_, heading_loopback_csv_, command_raw_csv_,
      command_downlink_csv_, link_config_csv_, design_csv_, run_start_csv_, markers_csv_;
  std::vector<::ddmr::HeadingSample> headings_;
  std::vector<::ddmr::Command> commands_;
  std::vector<::ddmr::LinkConfig> link_configs_;
  std::vector<::ddmr::DesignParameters> designs_;
  std::vector<::ddmr::RunStart> run_starts_;
  std::vector<::ddmr::StepMarker> step_markers_;
};

}  // namespace ddmr::op
