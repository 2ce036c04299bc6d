#pragma once
// One legitimate writer per stream. Each command and heading stream of the system has
// exactly one writer at a time (the operator's raw commands, the robot's raw headings,
// the netem's delayed streams); a second writer is someone else on the domain, or a
// process restarted while its old self is not yet gone. The first writer whose sample
// arrives holds the stream until it is gone (unmatched: its process left or its lease
// ran out); a sample of any other writer meanwhile is unexpected. Whether such a sample
// is still used is the caller's choice (plain DDS: reported; secure: refused, since a
// legitimate second writer then only delays recovery by the peer's lease).
//
// WriterId: any copyable, ordered identity (the middleware's writer GUID).
#include <cstdint>
#include <optional>
#include <set>

namespace ddmr::core {

template <typename WriterId>
class SingleWriterGate {
 public:
  enum class Verdict { kExpected, kUnexpected };

  // A sample of `writer` arrived.
  Verdict on_sample(const WriterId& writer) {
    if (!holder_) holder_ = writer;
    if (*holder_ == writer) return Verdict::kExpected;
    ++unexpected_samples_;
    intruders_.insert(writer);
    return Verdict::kUnexpected;
  }

  // `writer` is gone: if it held the stream, the next writer to deliver takes it.
  void on_writer_gone(const WriterId& writer) {
    if (holder_ && *holder_ == writer) holder_.reset();
    intruders_.erase(writer);
  }

  const std::optional<WriterId>& holder() const { return holder_; }
  std::uint64_t unexpected_samples() const { return unexpected_samples_; }
  // Writers other than the holder that delivered since they matched, and are still matched.
  std::size_t unexpected_writers() const { return intruders_.size(); }

 private:
  std::optional<WriterId> holder_;
  std::set<WriterId> intruders_;
  std::uint64_t unexpected_samples_ = 0;
};

}  // namespace ddmr::core
