#pragma once
// A CSV file with a header row, time first, numbers printed to round-trip exactly
// (lockstep runs are compared with the simulator to 1e-9).
#include <cstdio>
#include <string>
#include <vector>

namespace ddmr::core {

// Creates the folder `dir` and proves that files can be written into it, so that an
// unusable output is a configuration error at start (ConfigError(field), exit 2), not
// a failure after the other processes have engaged.
void require_writable_folder(const std::string& dir, const std::string& field);

class CsvWriter {
 public:
  CsvWriter(const std::string& path, const std::vector<std::string>& columns);  // throws on open failure
  ~CsvWriter();
  CsvWriter(const CsvWriter&) = delete;
  CsvWriter& operator=(const CsvWriter&) = delete;

  void row(const double* values, std::size_t n);  // n must equal the column count
  template <typename Container>
  void row(const Container& values) {
    row(values.data(), values.size());
  }
  void close();  // throws if the data could not be written
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::size_t columns_;
  std::FILE* file_ = nullptr;
};

}  // namespace ddmr::core
