#pragma once
// The gate between the network and the control law (issue: "received samples that are
// non-finite, out of physical range, from the future, duplicated or stale are rejected,
// counted and reported; they never reach the control law"). Pure: the consumer passes
// its own clock reading.
#include <cstdint>
#include <optional>
#include <string>

#include "core/control/signals.hpp"
#include "core/base/time.hpp"

namespace ddmr::core {

struct ScreenParams {
  double max_abs_heading = 1.0e4;       // [rad] |phi|: a continuous angle, but no robot turns 1600 times
  double max_abs_heading_rate = 50.0;   // [rad/s] |phi'|
  double max_abs_speed_command = 10.0;  // [m/s] |w1|
  double max_abs_heading_command = 1.0e4;  // [rad] |w2_tilde|
  double max_abs_command_rate = 1.0e6;  // [rad/s], [rad/s^2] |w2_tilde'|, |w2_tilde''|
  double future_tolerance = 0.01;       // [s] a stamp beyond now + this is from the future
  double stale_after = 1.0;             // [s] a stamp before now - hold - this is stale (and one before 0)
  void validate() const;                // every bound finite and > 0 (tolerances >= 0)
};

enum class Rejection { kNone, kNonFinite, kOutOfRange, kFuture, kStale, kDuplicate };
const char* to_string(Rejection r);

struct ScreenCounts {
  std::uint64_t accepted = 0, non_finite = 0, out_of_range = 0, future = 0, stale = 0, duplicate = 0;
  std::uint64_t rejected() const { return non_finite + out_of_range + future + stale + duplicate; }
};
// "accepted N, rejected N (non-finite N, out of range N, future N, stale N, duplicate N)"
std::string describe(const ScreenCounts& c);

class SampleScreen {
 public:
  // `hold` [ns]: the delay of the link whose samples this screen gates.
  SampleScreen(const ScreenParams& params, TimeNs hold);

  // The verdict for a sample stamped `stamp` received at `now` (both on the run's clock).
  // Without `now` (lockstep: a sample may legitimately arrive long before it is due, and
  // never after) the future and stale rules are skipped, but for a stamp before the run's
  // start (< 0), which is stale either way.
  Rejection check(TimeNs stamp, const HeadingSample& s, std::optional<TimeNs> now);
  Rejection check(TimeNs stamp, const CommandSample& c, std::optional<TimeNs> now);

  const ScreenCounts& counts() const { return counts_; }

 private:
  Rejection timing(TimeNs stamp, std::optional<TimeNs> now);
  Rejection admit(TimeNs stamp, std::optional<TimeNs> now);  // the timing rules, for a sample whose values passed
  Rejection count(Rejection r);

  ScreenParams p_;
  TimeNs hold_, future_, stale_;
  TimeNs newest_ = 0;
  bool any_ = false;
  ScreenCounts counts_;
};

}  // namespace ddmr::core
