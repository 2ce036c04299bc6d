#include "core/safety/watchdog.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <utility>

#include "core/base/config_error.hpp"

namespace ddmr::core {

void WatchdogParams::validate() const {
  for (const auto& [v, name] : {std::pair{overdue_after, "overdue_after"}, std::pair{grace, "grace"},
                                std::pair{recover_after, "recover_after"}}) {
    require(std::isfinite(v) && v > 0.0 && v <= 60.0, name, "must be a time in (0, 60] s", v);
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

TimeNs lateness(TimeNs now, std::optional<TimeNs> newest, TimeNs hold) {
  return now - ((newest ? *newest : 0) + hold);
}

namespace {
const WatchdogParams& validated(const WatchdogParams& p) {
  p.validate();
  return p;
}
}  // namespace

Watchdog::Watchdog(const WatchdogParams& params, RobotMode initial, TimeNs start)
    : params_(validated(params)),
      overdue_after_(seconds_to_ns(params.overdue_after, "overdue_after")),
      grace_(seconds_to_ns(params.grace, "grace")),
      recover_after_(seconds_to_ns(params.recover_after, "recover_after")),
      mode_(initial),
      since_(start) {}

std::optional<Watchdog::Transition> Watchdog::update(TimeNs now, const Lateness& late, bool stopped,
                                                     const std::string* refusal) {
  const TimeNs worst = std::max({late.heading, late.command, late.uplink});
  const bool fresh = worst <= overdue_after_ && refusal == nullptr;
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
    const char* what = late.heading == worst   ? "delayed heading"
                       : late.command == worst ? "commands"
                                               : "the operator's heading (uplink)";
    char text[96];
    std::snprintf(text, sizeof text, "%s %.3f s overdue", what, to_seconds(worst));
    return std::string(text);
  };

  switch (mode_) {
    case RobotMode::kClosedLoop:
      if (refusal != nullptr) return go(RobotMode::kStopping, "refused: " + *refusal);
      if (!fresh) return go(RobotMode::kGrace, why());
      break;
    case RobotMode::kGrace:
      if (refusal != nullptr) return go(RobotMode::kStopping, "refused: " + *refusal);
      if (fresh) return go(RobotMode::kClosedLoop, "on time again within the grace period");
      if (now - since_ >= grace_) return go(RobotMode::kStopping, why() + "; grace period over, stopping");
      break;
    case RobotMode::kStopping:
    case RobotMode::kStopped:
      if (fresh_since_ && now - *fresh_since_ >= recover_after_) {
        char text[64];
        std::snprintf(text, sizeof text, "every input on time for %.3f s", to_seconds(recover_after_));
        return go(RobotMode::kClosedLoop, text);
      }
      if (mode_ == RobotMode::kStopping && stopped) return go(RobotMode::kStopped, "speed ramped to zero");
      break;
  }
  return std::nullopt;
}

}  // namespace ddmr::core
