#pragma once
// Real time: the operator's recorder and --record-all tap on a thread of their own, so
// that the loop neither formats nor writes files, nor allocates a row, nor takes the
// other processes' reports from DDS. The loop hands what it has itself (its telemetry,
// the uplink headings and the markers it read) over through preallocated rings; the
// thread takes the robot's telemetry, the netem's statistics, the events and the loop
// timings from their readers, as the loop did. Lockstep keeps recording in its loop
// (no deadline to protect; the records are the same either way).
#include <atomic>
#include <chrono>
#include <functional>
#include <thread>
#include <utility>
#include <vector>

#include <ddmr.h>
#include <spdlog/spdlog.h>

#include "app/background_queue.hpp"
#include "app/spsc_ring.hpp"
#include "recorder.hpp"
#include "sample_tap.hpp"

namespace ddmr::op {

class RecordThread {
 public:
  // `take_reports`: takes the others' reports from DDS into the recorder (Drain::records).
  template <class TakeReports>
  RecordThread(Recorder& recorder, SampleTap* tap, TakeReports take_reports)
      : recorder_(recorder),
        tap_(tap),
        take_reports_(std::move(take_reports)),
        operator_rows_(kCapacity),
        uplink_(tap != nullptr ? kCapacity : 1),
        markers_(tap != nullptr ? kCapacity : 1),
        thread_([this] { run(); }) {}
  ~RecordThread() { stop(); }
  RecordThread(const RecordThread&) = delete;
  RecordThread& operator=(const RecordThread&) = delete;

  // The loop's side.
  void operator_row(const ::ddmr::OperatorTelemetry& t) { operator_rows_.push(t); }
  void uplink(const std::vector<::ddmr::HeadingSample>& batch) {
    if (tap_ == nullptr) return;
    for (const auto& h : batch) uplink_.push(h);
  }
  void markers(const std::vector<::ddmr::StepMarker>& batch) {
    if (tap_ == nullptr) return;
    for (const auto& m : batch) markers_.push(m);
  }

  // Records what is queued and ends the thread; the recorder is the caller's again.
  void stop() {
    if (!thread_.joinable()) return;
    done_.store(true, std::memory_order_release);
    thread_.join();
    const std::uint64_t waits = operator_rows_.full_waits() + uplink_.full_waits() + markers_.full_waits();
    if (waits > 0) spdlog::warn("operator: the loop waited {} times for the recorder (its queue was full)", waits);
  }

 private:
  static constexpr std::size_t kCapacity = 1u << 14;  // 16 s of 1 kHz rows

  std::size_t record_queued() {
    std::size_t n = operator_rows_.pop_all([this](const ::ddmr::OperatorTelemetry& t) { recorder_.on_operator(t); });
    if (tap_ != nullptr) {
      n += uplink_.pop_all([this](const ::ddmr::HeadingSample& h) { tap_->record_uplink(h); });
      n += markers_.pop_all([this](const ::ddmr::StepMarker& m) { tap_->record_marker(m); });
    }
    return n;
  }
  void run() {
    app::leave_realtime_priority();
    while (!done_.load(std::memory_order_acquire)) {
      if (record_queued() == 0) std::this_thread::sleep_for(std::chrono::milliseconds(2));
      take_reports_();
    }
    record_queued();
  }

  Recorder& recorder_;
  SampleTap* tap_;
  std::function<void()> take_reports_;
  app::SpscRing<::ddmr::OperatorTelemetry> operator_rows_;
  app::SpscRing<::ddmr::HeadingSample> uplink_;
  app::SpscRing<::ddmr::StepMarker> markers_;
  std::atomic<bool> done_{false};
  std::thread thread_;  // last: started once the rest is made
};

}  // namespace ddmr::op
