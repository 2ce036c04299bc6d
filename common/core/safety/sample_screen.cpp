#include "core/safety/sample_screen.hpp"

#include <cmath>

#include "core/base/config_error.hpp"

namespace ddmr::core {
namespace {
bool finite(const ModelPoint& p) {
  if (!std::isfinite(p.input)) return false;
  for (int i = 0; i < p.order; ++i) {
    if (!std::isfinite(p.x[static_cast<std::size_t>(i)])) return false;
  }
  for (int i = 0; i < p.change_count; ++i) {
    if (!std::isfinite(p.changes[static_cast<std::size_t>(i)].input)) return false;
  }
  return true;
}
// The input's steps come after the point, in increasing order (the rebuild walks them so).
bool ordered(const ModelPoint& p) {
  TimeNs previous = 0;
  for (int i = 0; i < p.change_count; ++i) {
    const TimeNs after = p.changes[static_cast<std::size_t>(i)].after;
    if (after <= previous) return false;
    previous = after;
  }
  return true;
}
}  // namespace

void ScreenParams::validate() const {
  const std::pair<double, const char*> bounds[] = {{max_abs_heading, "max_abs_heading"},
                                                   {max_abs_heading_rate, "max_abs_heading_rate"},
                                                   {max_abs_speed_command, "max_abs_speed_command"},
                                                   {max_abs_heading_command, "max_abs_heading_command"},
                                                   {max_abs_command_rate, "max_abs_command_rate"}};
  for (const auto& [v, name] : bounds) require(std::isfinite(v) && v > 0.0, name, "must be a finite bound > 0", v);
  require(std::isfinite(future_tolerance) && future_tolerance >= 0.0, "future_tolerance",
          "must be a finite time >= 0 s", future_tolerance);
  require(std::isfinite(stale_after) && stale_after >= 0.0, "stale_after", "must be a finite time >= 0 s",
          stale_after);
}

const char* to_string(Rejection r) {
  switch (r) {
    case Rejection::kNone:
      return "accepted";
    case Rejection::kNonFinite:
      return "non-finite";
    case Rejection::kOutOfRange:
      return "out of physical range";
    case Rejection::kFuture:
      return "stamped in the future";
    case Rejection::kStale:
      return "stale";
    case Rejection::kDuplicate:
      return "duplicate";
  }
  return "unknown";
}

std::string describe(const ScreenCounts& c) {
  return "accepted " + std::to_string(c.accepted) + ", rejected " + std::to_string(c.rejected()) + " (non-finite " +
         std::to_string(c.non_finite) + ", out of range " + std::to_string(c.out_of_range) + ", future " +
         std::to_string(c.future) + ", stale " + std::to_string(c.stale) + ", duplicate " +
         std::to_string(c.duplicate) + ")";
}

SampleScreen::SampleScreen(const ScreenParams& params, TimeNs hold)
    : p_(params),
      hold_(hold),
      future_(seconds_to_ns(params.future_tolerance, "future_tolerance")),
      stale_(seconds_to_ns(params.stale_after, "stale_after")) {
  p_.validate();
}

Rejection SampleScreen::count(Rejection r) {
  switch (r) {
    case Rejection::kNone:
      ++counts_.accepted;
      break;
    case Rejection::kNonFinite:
      ++counts_.non_finite;
      break;
    case Rejection::kOutOfRange:
      ++counts_.out_of_range;
      break;
    case Rejection::kFuture:
      ++counts_.future;
      break;
    case Rejection::kStale:
      ++counts_.stale;
      break;
    case Rejection::kDuplicate:
      ++counts_.duplicate;
      break;
  }
  return r;
}

Rejection SampleScreen::timing(TimeNs stamp, std::optional<TimeNs> now) {
  // The run's clock starts at 0: nobody genuine stamps a sample before it, with a clock
  // or without (an intruder guessing stamps before the run has begun does).
  if (stamp < 0) return Rejection::kStale;
  if (now && stamp > *now + future_) return Rejection::kFuture;
  if (now && stamp < *now - hold_ - stale_) return Rejection::kStale;
  // Samples come in stamp order from the playout: the same stamp again is a duplicate.
  // (An older one can be a reordered one; the hold sorts it.)
  if (any_ && stamp == newest_) return Rejection::kDuplicate;
  return Rejection::kNone;
}

Rejection SampleScreen::admit(TimeNs stamp, std::optional<TimeNs> now) {
  const Rejection t = timing(stamp, now);
  if (t == Rejection::kNone && (!any_ || stamp > newest_)) {
    newest_ = stamp;
    any_ = true;
  }
  return count(t);
}

Rejection SampleScreen::check(TimeNs stamp, const HeadingSample& s, std::optional<TimeNs> now) {
  if (!std::isfinite(s.phi) || !std::isfinite(s.phi_rate) || !std::isfinite(s.phi_acc)) {
    return count(Rejection::kNonFinite);
  }
  if (std::abs(s.phi) > p_.max_abs_heading || std::abs(s.phi_rate) > p_.max_abs_heading_rate) {
    return count(Rejection::kOutOfRange);
  }
  return admit(stamp, now);
}

Rejection SampleScreen::check(TimeNs stamp, const CommandSample& c, std::optional<TimeNs> now) {
  if (!std::isfinite(c.w1) || !std::isfinite(c.w2_tilde) || !std::isfinite(c.w2_tilde_rate) ||
      !std::isfinite(c.w2_tilde_acc) || !std::isfinite(c.w2_tilde_jerk) || !std::isfinite(c.w2_tilde_snap) ||
      !finite(c.reference_now) || !finite(c.reference_delayed)) {
    return count(Rejection::kNonFinite);
  }
  if (std::abs(c.w1) > p_.max_abs_speed_command || std::abs(c.w2_tilde) > p_.max_abs_heading_command ||
      std::abs(c.w2_tilde_rate) > p_.max_abs_command_rate || std::abs(c.w2_tilde_acc) > p_.max_abs_command_rate ||
      !ordered(c.reference_now) || !ordered(c.reference_delayed)) {
    return count(Rejection::kOutOfRange);
  }
  // A command cannot have been computed from a heading taken after it.
  if (c.heading_stamp && *c.heading_stamp > stamp) return count(Rejection::kOutOfRange);
  return admit(stamp, now);
}

}  // namespace ddmr::core
