#pragma once
// A CSV file (core::CsvWriter) written by a thread of its own, for the records a
// real-time loop makes at every cycle (the robot's log, the netem's per-sample log):
// the loop copies each row into a preallocated ring and goes on; formatting and I/O
// happen on the writer thread, on the normal scheduler. The file is the same, row for
// row, as if the loop had written it itself.
#include <pthread.h>
#include <sched.h>

#include <array>
#include <atomic>
#include <chrono>
#include <cstddef>
#include <string>
#include <thread>
#include <vector>

#include "app/spsc_ring.hpp"
#include "core/record/csv_writer.hpp"

namespace ddmr::app {

// The writer threads leave the process's real-time priority (app/realtime.hpp): their
// I/O may block and must not take a CPU from a loop.
inline void leave_realtime_priority() {
  sched_param normal{};
  pthread_setschedparam(pthread_self(), SCHED_OTHER, &normal);
}

template <std::size_t Columns>
class BackgroundCsv {
 public:
  using Row = std::array<double, Columns>;

  // `capacity` rows in flight at most (the loop waits, counted, beyond that). Throws if
  // the file cannot be opened.
  BackgroundCsv(const std::string& path, const std::vector<std::string>& columns, std::size_t capacity = 1u << 15)
      : csv_(path, columns), ring_(capacity), thread_([this] { write_rows(); }) {}
  ~BackgroundCsv() { stop(); }
  BackgroundCsv(const BackgroundCsv&) = delete;
  BackgroundCsv& operator=(const BackgroundCsv&) = delete;

  void row(const Row& values) { ring_.push(values); }

  // Writes what is queued, ends the thread and closes the file (throws if writing failed).
  void close() {
    stop();
    csv_.close();
  }
  // How often the loop found the ring full and waited for the writer.
  std::uint64_t full_waits() const { return ring_.full_waits(); }
  const std::string& path() const { return csv_.path(); }

 private:
  void write_rows() {
    leave_realtime_priority();
    const auto write = [this](const Row& r) { csv_.row(r); };
    while (!done_.load(std::memory_order_acquire)) {
      if (ring_.pop_all(write) == 0) std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    ring_.pop_all(write);  // what came before the stop
  }
  void stop() {
    if (!thread_.joinable()) return;
    done_.store(true, std::memory_order_release);
    thread_.join();
  }

  core::CsvWriter csv_;
  SpscRing<Row> ring_;
  std::atomic<bool> done_{false};
  std::thread thread_;  // last: started once the rest is made
};

}  // namespace ddmr::app
