#include "core/watchdog.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/config_error.hpp"

namespace ddmr::core {

void WatchdogParams::validate() const {
  for (const auto& [v, name] : {std::pair{overdue_after, "overdue_after"}, std::pair{grace, "grace"},
                                std::pair{recover_after, "recover_after"}}) {
    require(std::isfinite(v) && v > 0.0, name, "must be a finite time > 0 s", v);
  }
}

const char* to_string(RobotMode m) {
  switch (m) {
    case RobotMode::kClosedLoop:
      return "closed_loop";
    case RobotMode::kGrace:
      return "grace";
    case RobotMode::kStopping:
      return "stopping";
    case RobotMode::kStopped:
      return "stopped";
  }
  return "unknown";
}

Watchdog::Watchdog(const WatchdogParams& params, TimeNs heading_hold, TimeNs command_hold)
    : overdue_after_(seconds_to_ns(params.overdue_after, "overdue_after")),
      grace_(seconds_to_ns(params.grace, "grace")),
      recover_after_(seconds_to_ns(params.recover_after, "recover_after")),
      heading_hold_(heading_hold),
      command_hold_(command_hold) {
  params.validate();
}

TimeNs Watchdog::overdue(TimeNs now, std::optional<TimeNs> newest, TimeNs hold) {
  // Before any sample the consumer answers with the operating point: that is not a fault
  // until the first sample (stamped at or after 0) is due, at `hold`.
  const TimeNs due = newest ? *newest + hold : hold;
  return now - due;
}

std::optional<Watchdog::Transition> Watchdog::update(TimeNs now, std::optional<TimeNs> newest_heading,
                                                     std::optional<TimeNs> newest_command, bool stopped) {
  const TimeNs heading_late = overdue(now, newest_heading, heading_hold_);
  const TimeNs command_late = overdue(now, newest_command, command_hold_);
  const TimeNs worst = std::max(heading_late, command_late);
  const bool fresh = worst <= overdue_after_;
  if (fresh) {
    if (!fresh_since_) fresh_since_ = now;
  } else {
    fresh_since_.reset();
  }

  const auto go = [&](RobotMode to, std::string cause) {
    Transition t{mode_, to, std::move(cause)};
    mode_ = to;
    since_ = now;
    return std::optional<Transition>(std::move(t));
  };
  const auto why = [&] {
    char text[96];
    std::snprintf(text, sizeof text, "%s overdue by %.3f s", heading_late >= command_late ? "delayed heading" : "commands",
                  to_seconds(worst));
    return std::string(text);
  };

  switch (mode_) {
    case RobotMode::kClosedLoop:
      if (!fresh) return go(RobotMode::kGrace, why());
      break;
    case RobotMode::kGrace:
      if (fresh) return go(RobotMode::kClosedLoop, "fresh data again within the grace period");
      if (now - since_ >= grace_) return go(RobotMode::kStopping, why() + "; grace period over");
      break;
    case RobotMode::kStopping:
    case RobotMode::kStopped:
      if (fresh_since_ && now - *fresh_since_ >= recover_after_) {
        return go(RobotMode::kClosedLoop, "fresh data for " + std::to_string(to_seconds(recover_after_)) + " s");
      }
      if (mode_ == RobotMode::kStopping && stopped) return go(RobotMode::kStopped, "speed ramped to zero");
      break;
  }
  return std::nullopt;
}

}  // namespace ddmr::core
