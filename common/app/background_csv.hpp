#pragma once
// A CSV file (core::CsvWriter) written by a thread of its own, for the records a
// real-time loop makes at every cycle (the robot's log, the netem's per-sample log):
// the loop copies each row into a preallocated ring and goes on; formatting and I/O
// happen on the writer thread (app::BackgroundQueue), on the normal scheduler. The file
// is the same, row for row, as if the loop had written it itself.
#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "app/background_queue.hpp"
#include "core/record/csv_writer.hpp"

namespace ddmr::app {

template <std::size_t Columns>
class BackgroundCsv {
 public:
  using Row = std::array<double, Columns>;

  // `capacity` rows in flight at most (the loop waits, counted, beyond that). Throws if
  // the file cannot be opened.
  BackgroundCsv(const std::string& path, const std::vector<std::string>& columns, std::size_t capacity = 1u << 15)
      : csv_(path, columns),
        rows_(capacity, [this](const Row& r) { csv_.row(r); }, BackgroundQueue<Row>::Priority::kNormal,
              std::chrono::milliseconds(2)) {}

  void row(const Row& values) { rows_.push(values); }

  // Writes what is queued, ends the thread and closes the file (throws if writing failed).
  void close() {
    rows_.close();
    csv_.close();
  }
  // How often the loop found the ring full and waited for the writer.
  std::uint64_t full_waits() const { return rows_.full_waits(); }
  const std::string& path() const { return csv_.path(); }

 private:
  core::CsvWriter csv_;
  BackgroundQueue<Row> rows_;  // after csv_: its thread writes to it, and ends first
};

}  // namespace ddmr::app
