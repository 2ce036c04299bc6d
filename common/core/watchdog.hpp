#pragma once
// The robot's watchdog over its two network inputs (issue: faults). It watches the age
// of the newest usable sample of each link: the delayed heading (loop-back, hold tau)
// and the commands (downlink, hold tau_down). A sample stamped s is due at s + hold;
// while the next one is not, the robot extrapolates (spec §5). The watchdog decides how
// long that may go on:
//
//   closed_loop --(overdue > overdue_after)--> grace --(still overdue after grace)--> stopping
//   grace --(fresh again)--> closed_loop          stopping --(speed ramped to 0)--> stopped
//   stopping / stopped --(fresh for recover_after)--> closed_loop
//
// Pure: the caller passes its clock reading and the newest stamps it holds.
#include <optional>
#include <string>

#include "core/time.hpp"

namespace ddmr::core {

struct WatchdogParams {
  double overdue_after = 0.05;  // [s] data this much past due leaves closed loop (50 sample periods)
  double grace = 0.2;           // [s] extrapolating on before the controlled stop
  double recover_after = 0.1;   // [s] both links fresh this long before re-engaging
  void validate() const;        // finite, > 0
};

enum class RobotMode { kClosedLoop, kGrace, kStopping, kStopped };
const char* to_string(RobotMode m);

class Watchdog {
 public:
  Watchdog(const WatchdogParams& params, TimeNs heading_hold, TimeNs command_hold);

  struct Transition {
    RobotMode from, to;
    std::string cause;  // e.g. "delayed heading overdue by 0.051 s"
  };
  // At `now`, holding heading samples up to `newest_heading` and commands up to
  // `newest_command` (nullopt: none yet, which counts as fresh before the first is
  // due). `stopped` tells that the stop ramp has reached zero speed. Returns the
  // transition, if any; the mode is mode() afterwards.
  std::optional<Transition> update(TimeNs now, std::optional<TimeNs> newest_heading,
                                   std::optional<TimeNs> newest_command, bool stopped);

  RobotMode mode() const { return mode_; }

 private:
  // How far past due the newest sample of a link is (<= 0: fresh).
  static TimeNs overdue(TimeNs now, std::optional<TimeNs> newest, TimeNs hold);

  TimeNs overdue_after_, grace_, recover_after_;
  TimeNs heading_hold_, command_hold_;
  RobotMode mode_ = RobotMode::kClosedLoop;
  TimeNs since_ = 0;                  // when the current mode was entered
  std::optional<TimeNs> fresh_since_;  // when both links were last seen fresh again
};

}  // namespace ddmr::core
