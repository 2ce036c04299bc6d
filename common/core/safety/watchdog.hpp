#pragma once
// The robot's watchdog over the data its closed loop lives on (issue: faults). Three
// inputs can go stale: the delayed heading (loop-back, hold tau), the commands
// (downlink, hold tau_down), and the heading the operator computed those commands from
// (uplink, hold tau_up; each command carries the stamp of the heading it used). A sample
// stamped s is due at s + hold; while the next one is not there, the consumer
// extrapolates (docs/theory.md §5, §9.3). The watchdog decides how long that may go on:
//
//   closed_loop --(late > overdue_after)--> grace --(still late after grace)--> stopping
//   grace --(on time again)--> closed_loop        stopping --(speed ramped to 0)--> stopped
//   stopping / stopped --(on time for recover_after)--> closed_loop
//   closed_loop / grace --(refused)--> stopping     (no way back while refused)
//
// Pure: the caller passes its clock reading and how late each input is.
#include <optional>
#include <string>

#include "core/base/time.hpp"

namespace ddmr::core {

struct WatchdogParams {
  double overdue_after = 0.05;  // [s] an input this much past due leaves closed loop (50 sample periods)
  double grace = 0.2;           // [s] extrapolating on before the controlled stop
  double recover_after = 0.2;   // [s] every input on time this long before re-engaging
  void validate() const;        // finite, in (0, 60]
};

enum class RobotMode { kClosedLoop = 1, kGrace = 2, kStopping = 3, kStopped = 4 };  // wire codes
const char* to_string(RobotMode m);

// How far past due the newest sample of each input is [ns] (<= 0: on time).
struct Lateness {
  TimeNs heading = 0;  // loop-back heading, at the robot
  TimeNs command = 0;  // commands, at the robot
  TimeNs uplink = 0;   // the heading the operator used, at the operator (from the newest command)
};

// Lateness of an input whose newest sample is stamped `newest` (nullopt: none yet) at
// `now`. Stamps start at 0, so before the first sample nothing is late until hold.
TimeNs lateness(TimeNs now, std::optional<TimeNs> newest, TimeNs hold);
// The lateness of an input that a robot joining a run in progress has not seen yet.
inline constexpr TimeNs kNoSampleSinceJoining = 3600 * kNsPerSecond;

class Watchdog {
 public:
  // `initial` is kClosedLoop for a run from t = 0 and kStopping for a robot that joins
  // a run in progress: it engages only once its inputs have been on time recover_after.
  explicit Watchdog(const WatchdogParams& params, RobotMode initial = RobotMode::kClosedLoop, TimeNs start = 0);

  struct Transition {
    RobotMode from, to;
    std::string cause;  // e.g. "delayed heading 0.051 s overdue"
  };
  // At `now` with the inputs' lateness. `stopped` tells that the stop ramp has reached
  // zero speed. `refusal`, when given, is why the robot must not run the closed loop
  // whatever the data (e.g. a configuration that changed at run time): it stops at once
  // and stays stopped until the refusal is lifted. Returns the transition, if any; the
  // mode is mode() afterwards.
  std::optional<Transition> update(TimeNs now, const Lateness& late, bool stopped,
                                   const std::string* refusal = nullptr);

  RobotMode mode() const { return mode_; }
  const WatchdogParams& params() const { return params_; }

 private:
  WatchdogParams params_;
  TimeNs overdue_after_, grace_, recover_after_;
  RobotMode mode_;
  TimeNs since_;                       // when the current mode was entered
  std::optional<TimeNs> fresh_since_;  // since when every input has been on time
};

}  // namespace ddmr::core
