#include "core/record/csv_writer.hpp"

#include <cerrno>
#include <charconv>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <system_error>

#include <unistd.h>

#include "core/base/config_error.hpp"

namespace ddmr::core {

void require_writable_folder(const std::string& dir, const std::string& field) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw ConfigError(field, "cannot create the folder '" + dir + "': " + ec.message());
  if (!std::filesystem::is_directory(dir, ec)) throw ConfigError(field, "'" + dir + "' is not a folder");
  // A probe file: permissions, a read-only mount and a full disk all show here.
  const std::string probe = dir + "/.ddmr-write-probe-" + std::to_string(::getpid());
  std::FILE* f = std::fopen(probe.c_str(), "w");
  if (f == nullptr) throw ConfigError(field, "cannot write into the folder '" + dir + "': " + std::strerror(errno));
  const bool put = std::fputc('\n', f) != EOF;
  const bool closed = std::fclose(f) == 0;  // the flush: a full disk fails here
  const std::string reason = std::strerror(errno);
  if (!put || !closed) {
    std::filesystem::remove(probe, ec);
    throw ConfigError(field, "cannot write into the folder '" + dir + "': " + reason);
  }
  std::filesystem::remove(probe, ec);
}

CsvWriter::CsvWriter(const std::string& path, const std::vector<std::string>& columns)
    : path_(path), columns_(columns.size()) {
  file_ = std::fopen(path.c_str(), "w");
  if (file_ == nullptr) throw std::runtime_error("cannot write " + path + ": " + std::strerror(errno));
  for (std::size_t i = 0; i < columns.size(); ++i) {
    std::fputs(columns[i].c_str(), file_);
    std::fputc(i + 1 < columns.size() ? ',' : '\n', file_);
  }
}

CsvWriter::~CsvWriter() {
  if (file_ != nullptr) std::fclose(file_);
}

void CsvWriter::row(const double* values, std::size_t n) {
  if (n != columns_) throw std::invalid_argument("CsvWriter::row: wrong number of values for " + path_);
  // std::to_chars writes the shortest text that reads back to the same double: exact
  // like %.17g, shorter, and several times faster (the recorder writes every row).
  char line[64 * 32];
  std::size_t used = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (used + 32 > sizeof line) {
      std::fwrite(line, 1, used, file_);
      used = 0;
    }
    const auto result = std::to_chars(line + used, line + sizeof line - 1, values[i]);
    used = static_cast<std::size_t>(result.ptr - line);
    line[used++] = i + 1 < n ? ',' : '\n';
  }
  std::fwrite(line, 1, used, file_);
}

void CsvWriter::close() {
  if (file_ == nullptr) return;
  const bool failed = std::ferror(file_) != 0;
  const bool close_failed = std::fclose(file_) != 0;
  file_ = nullptr;
  if (failed || close_failed) throw std::runtime_error("writing " + path_ + " failed");
}

}  // namespace ddmr::core
