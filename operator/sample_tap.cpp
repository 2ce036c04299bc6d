#include "sample_tap.hpp"

#include "core/base/time.hpp"
#include "dds/topics.hpp"

namespace ddmr::op {

namespace {
const std::vector<std::string> kHeadingColumns = {"time", "seq", "phi", "phi_rate", "phi_acc"};
const std::vector<std::string> kCommandColumns = {
    "time", "seq", "w1", "w2_tilde", "w2_tilde_rate", "w2_tilde_acc", "w2_tilde_jerk", "w2_tilde_snap", "r", "y_m", "g"};

std::vector<double> heading_row(const ::ddmr::HeadingSample& w) {
  return {core::to_seconds(w.stamp_ns()), static_cast<double>(w.seq()), w.phi(), w.phi_rate(), w.phi_acc()};
}
std::vector<double> command_row(const ::ddmr::Command& w) {
  return {core::to_seconds(w.stamp_ns()), static_cast<double>(w.seq()), w.w1(), w.w2_tilde(), w.w2_tilde_rate(),
          w.w2_tilde_acc(), w.w2_tilde_jerk(), w.w2_tilde_snap(), w.r(), w.y_m(), w.g()};
}
}  // namespace

SampleTap::SampleTap(dds::Participant& p, const std::string& folder, std::uint32_t robot_id)
    : robot_id_(robot_id),
      heading_raw_(p, dds::topic::kHeadingRaw, inbox_),
      heading_loopback_(p, dds::topic::kHeadingLoopback, inbox_),
      command_raw_(p, dds::topic::kCommandRaw, inbox_),
      command_downlink_(p, dds::topic::kCommandDownlink, inbox_),
      design_(p, dds::topic::kDesign, inbox_),
      heading_raw_csv_(folder + "/heading_raw.csv", kHeadingColumns),
      heading_uplink_csv_(folder + "/heading_uplink.csv", kHeadingColumns),
      heading_loopback_csv_(folder + "/heading_loopback.csv", kHeadingColumns),
      command_raw_csv_(folder + "/command_raw.csv", kCommandColumns),
      command_downlink_csv_(folder + "/command_downlink.csv", kCommandColumns),
      link_config_csv_(folder + "/link_config.csv", {"tau_up", "tau_down", "release_lead", "sensor_period",
                                                     "operator_period", "config_version"}),
      design_csv_(folder + "/design.csv", {"chi1", "chi2", "chi3", "k2", "lambda02", "lambda12", "rho0", "rho1",
                                           "kappa", "k1", "tau_max"}),
      run_start_csv_(folder + "/run_start.csv", {"epoch", "duration"}),
      markers_csv_(folder + "/markers.csv", {"time", "source", "sent", "final"}) {}

template <class Batch, class ToRow>
void SampleTap::write_mine(const Batch& batch, core::CsvWriter& csv, ToRow to_row) {
  for (const auto& w : batch) {
    if (w.robot_id() == robot_id_) csv.row(to_row(w));
  }
}

template <class Reader, class Batch, class ToRow>
void SampleTap::drain_one(Reader& reader, Batch& batch, core::CsvWriter& csv, ToRow to_row) {
  reader.take(batch);
  write_mine(batch, csv, to_row);
}

void SampleTap::drain() {
  drain_one(heading_raw_, headings_, heading_raw_csv_, heading_row);
  drain_one(heading_loopback_, headings_, heading_loopback_csv_, heading_row);
  drain_one(command_raw_, commands_, command_raw_csv_, command_row);
  drain_one(command_downlink_, commands_, command_downlink_csv_, command_row);
  drain_one(design_, designs_, design_csv_, [](const ::ddmr::DesignParameters& d) {
    return std::vector<double>{d.chi1(), d.chi2(), d.chi3(), d.k2(), d.lambda02(), d.lambda12(),
                               d.rho0(), d.rho1(), d.kappa(), d.k1(), d.tau_max()};
  });
}

void SampleTap::record_uplink(const std::vector<::ddmr::HeadingSample>& batch) {
  for (const auto& h : batch) record_uplink(h);
}

void SampleTap::record_uplink(const ::ddmr::HeadingSample& h) {
  if (h.robot_id() == robot_id_) heading_uplink_csv_.row(heading_row(h));
}

void SampleTap::record_markers(const std::vector<::ddmr::StepMarker>& batch) {
  for (const auto& m : batch) record_marker(m);
}

void SampleTap::record_marker(const ::ddmr::StepMarker& m) {
  if (m.robot_id() != robot_id_) return;
  markers_csv_.row(std::vector<double>{core::to_seconds(m.time_ns()), static_cast<double>(m.source()),
                                       static_cast<double>(m.sent()), m.final() ? 1.0 : 0.0});
}

void SampleTap::record(const ::ddmr::LinkConfig& c) {
  link_config_csv_.row(std::vector<double>{core::to_seconds(c.tau_up_ns()), core::to_seconds(c.tau_down_ns()),
                                           core::to_seconds(c.release_lead_ns()),
                                           core::to_seconds(c.sensor_period_ns()),
                                           core::to_seconds(c.operator_period_ns()),
                                           static_cast<double>(c.config_version())});
}

void SampleTap::record(const ::ddmr::RunStart& r) {
  run_start_csv_.row(std::vector<double>{core::to_seconds(r.epoch_ns()), core::to_seconds(r.duration_ns())});
}

void SampleTap::close() {
  drain();
  for (core::CsvWriter* csv : {&heading_raw_csv_, &heading_uplink_csv_, &heading_loopback_csv_, &command_raw_csv_,
                               &command_downlink_csv_, &link_config_csv_, &design_csv_, &run_start_csv_,
                               &markers_csv_}) {
    csv->close();
  }
}

}  // namespace ddmr::op
