#pragma once
// The operator's recorder: every topic of the run to CSV in the output folder, and
// run.csv (the simulator's columns, from RunRecorder) with its summary.
#include <memory>
#include <string>
#include <vector>

#include <ddmr.h>

#include "core/record/csv_writer.hpp"
#include "core/control/outer_layer.hpp"
#include "core/record/run_recorder.hpp"

namespace ddmr::op {

class Recorder {
 public:
  Recorder(const core::Scenario& scenario, const std::string& folder);

  void on_operator(const ::ddmr::OperatorTelemetry& t);
  // A tick before a restarted operator joined the run: only its model references (r, w1)
  // matter, to evaluate y_m and y1_model from the run's start; nothing is written.
  void on_operator_model(const core::OuterLayerOutput& out, core::TimeNs t);
  void on_robot(const ::ddmr::RobotTelemetry& batch);  // its rows, in order
  void on_link_stats(const ::ddmr::LinkStats& s);
  void on_event(const ::ddmr::Event& e);
  void on_timing(const ::ddmr::LoopTiming& t);

  std::uint64_t robot_rows() const { return robot_rows_; }
  const ::ddmr::LinkStats* latest_stats(std::uint8_t link) const;
  // The netem's final statistics of all three links are in (stamped at or after `end`).
  bool has_final_stats(core::TimeNs end) const;
  const std::vector<::ddmr::LoopTiming>& timings() const { return timings_; }
  const core::SimulationSummary& summary() const { return recorder_.summary(); }

  // Flushes run.csv and closes every file (throws if writing failed).
  void close();

 private:
  void take_rows();

  std::string folder_;
  core::RunRecorder recorder_;
  core::CsvWriter run_, robot_, operator_, stats_;
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> events_;
  std::vector<core::RecordRow> rows_;
  std::uint64_t robot_rows_ = 0;
  std::vector<::ddmr::LinkStats> latest_stats_;
  std::vector<::ddmr::LoopTiming> timings_;
};

}  // namespace ddmr::op
