#include "recorder.hpp"

#include <fmt/format.h>

#include <stdexcept>

#include "dds/conversions.hpp"

namespace ddmr::op {

namespace {
std::vector<std::string> run_columns() {
  return std::vector<std::string>(core::record_columns().begin(), core::record_columns().end());
}

// CSV text field: quoted, inner quotes doubled.
std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}
}  // namespace

Recorder::Recorder(const core::Scenario& scenario, const std::string& folder)
    : folder_(folder),
      recorder_(scenario),
      run_(folder + "/run.csv", run_columns()),
      robot_(folder + "/robot.csv",
             {"time", "omega_l", "omega_r", "phi", "current_l", "current_r", "pos_x", "pos_y", "v", "phi_rate",
              "voltage_l", "voltage_r", "w1", "w2", "w2_tilde", "psi5", "psi6", "mode"}),
      operator_(folder + "/operator.csv",
                {"time", "r", "w1", "y_m", "g", "g_rate", "g_acc", "w2_tilde", "psi5", "psi6"}),
      stats_(folder + "/netem_stats.csv",
             {"time", "link", "received", "lost", "late", "duplicated", "reordered", "delivered", "truncated",
              "release_error_min_ns", "release_error_mean_ns", "release_error_p99_ns", "release_error_max_ns"}),
      events_(std::fopen((folder + "/events.csv").c_str(), "w"), &std::fclose) {
  if (!events_) throw std::runtime_error("cannot write " + folder + "/events.csv");
  std::fputs("time,source,severity,kind,message\n", events_.get());
}

void Recorder::on_operator(const ::ddmr::OperatorTelemetry& t) {
  operator_.row(std::vector<double>{core::to_seconds(t.stamp_ns()), t.r(), t.w1(), t.y_m(), t.g(), t.g_rate(),
                                    t.g_acc(), t.w2_tilde(), t.psi5(), t.psi6()});
  recorder_.on_operator(dds::operator_report(t));
  take_rows();
}

void Recorder::on_operator_model(const core::OuterLayerOutput& out, core::TimeNs t) {
  recorder_.on_operator(core::OperatorReport{t, out.r, out.command.w1, out.g});
}

void Recorder::on_robot(const ::ddmr::RobotTelemetry& batch) {
  for (const ::ddmr::RobotStateRow& t : batch.rows()) {
    robot_.row(std::vector<double>{core::to_seconds(t.stamp_ns()), t.omega_l(), t.omega_r(), t.phi(), t.current_l(),
                                   t.current_r(), t.pos_x(), t.pos_y(), t.v(), t.phi_rate(), t.voltage_l(),
                                   t.voltage_r(), t.w1(), t.w2(), t.w2_tilde(), t.psi5(), t.psi6(),
                                   static_cast<double>(t.mode())});
    recorder_.on_robot(dds::from_wire(t));
    ++robot_rows_;
  }
  take_rows();
}

void Recorder::on_link_stats(const ::ddmr::LinkStats& s) {
  stats_.row(std::vector<double>{
      core::to_seconds(s.stamp_ns()), static_cast<double>(s.link()), static_cast<double>(s.received()),
      static_cast<double>(s.lost()), static_cast<double>(s.late()), static_cast<double>(s.duplicated()),
      static_cast<double>(s.reordered()), static_cast<double>(s.delivered()), static_cast<double>(s.truncated()),
      static_cast<double>(s.release_error_min_ns()), s.release_error_mean_ns(),
      static_cast<double>(s.release_error_p99_ns()), static_cast<double>(s.release_error_max_ns())});
  for (auto& latest : latest_stats_) {
    if (latest.link() == s.link()) {
      latest = s;
      return;
    }
  }
  latest_stats_.push_back(s);
}

const ::ddmr::LinkStats* Recorder::latest_stats(std::uint8_t link) const {
  for (const auto& s : latest_stats_) {
    if (s.link() == link) return &s;
  }
  return nullptr;
}

bool Recorder::has_final_stats(core::TimeNs end) const {
  for (std::uint8_t link = 0; link < 3; ++link) {
    const ::ddmr::LinkStats* st = latest_stats(link);
    if (st == nullptr || st->stamp_ns() < end) return false;
  }
  return true;
}

void Recorder::on_event(const ::ddmr::Event& e) {
  fmt::print(events_.get(), "{:.9f},{},{},{},{}\n", core::to_seconds(e.stamp_ns()), quoted(e.source()),
             unsigned{e.severity()}, quoted(e.kind()), quoted(e.message()));
}

void Recorder::on_timing(const ::ddmr::LoopTiming& t) { timings_.push_back(t); }

void Recorder::take_rows() {
  rows_.clear();
  recorder_.take_rows(rows_);
  for (const core::RecordRow& row : rows_) run_.row(core::record_values(row));
}

void Recorder::close() {
  take_rows();
  run_.close();
  robot_.close();
  operator_.close();
  stats_.close();
  if (std::fflush(events_.get()) != 0) throw std::runtime_error("writing " + folder_ + "/events.csv failed");
}

}  // namespace ddmr::op
