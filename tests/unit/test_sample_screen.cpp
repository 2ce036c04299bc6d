// The gate between the network and the control law: broken or malicious samples are
// rejected and counted by reason; good ones pass.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "core/base/config_error.hpp"
#include "core/safety/sample_screen.hpp"

namespace ddmr::core {
namespace {

constexpr TimeNs kMs = 1'000'000;
constexpr TimeNs kHold = 300 * kMs;

TEST(SampleScreen, rejects_non_finite_and_out_of_range_headings) {
  SampleScreen screen(ScreenParams{}, kHold);
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(screen.check(1 * kMs, HeadingSample{NAN, 0.0}, 400 * kMs), Rejection::kNonFinite);
  EXPECT_EQ(screen.check(2 * kMs, HeadingSample{1.0, inf}, 400 * kMs), Rejection::kNonFinite);
  EXPECT_EQ(screen.check(3 * kMs, HeadingSample{-inf, 0.0}, 400 * kMs), Rejection::kNonFinite);
  EXPECT_EQ(screen.check(7 * kMs, HeadingSample{1.0, 0.0, NAN}, 400 * kMs), Rejection::kNonFinite);  // its phi_acc
  EXPECT_EQ(screen.check(4 * kMs, HeadingSample{1e308, 0.0}, 400 * kMs), Rejection::kOutOfRange);
  EXPECT_EQ(screen.check(5 * kMs, HeadingSample{1.0, 1e3}, 400 * kMs), Rejection::kOutOfRange);
  EXPECT_EQ(screen.check(6 * kMs, HeadingSample{1.0, 0.5}, 400 * kMs), Rejection::kNone);
  const ScreenCounts& c = screen.counts();
  EXPECT_EQ(c.non_finite, 4u);
  EXPECT_EQ(c.out_of_range, 2u);
  EXPECT_EQ(c.accepted, 1u);
  EXPECT_EQ(c.rejected(), 6u);
}

TEST(SampleScreen, rejects_commands_from_the_future_stale_ones_and_duplicates) {
  SampleScreen screen(ScreenParams{}, 5 * kMs);  // future tolerance 10 ms, stale after hold + 1 s
  const CommandSample good{0.5, 1.0, 0.0, 0.0, std::nullopt};
  const TimeNs now = 2'000 * kMs;
  EXPECT_EQ(screen.check(now + 11 * kMs, good, now), Rejection::kFuture);
  EXPECT_EQ(screen.check(now + 10 * kMs, good, now), Rejection::kNone);  // at the tolerance: accepted
  EXPECT_EQ(screen.check(now + 10 * kMs, good, now), Rejection::kDuplicate);
  EXPECT_EQ(screen.check(now - 1'006 * kMs, good, now), Rejection::kStale);
  EXPECT_EQ(screen.check(now - 1'005 * kMs, good, now), Rejection::kNone);  // reordered, not stale
  EXPECT_EQ(screen.check(now, CommandSample{99.0, 1.0, 0.0, 0.0, std::nullopt}, now), Rejection::kOutOfRange);
  EXPECT_EQ(screen.check(now, CommandSample{0.5, NAN, 0.0, 0.0, std::nullopt}, now), Rejection::kNonFinite);
  // Computed from a heading taken after the command itself: impossible.
  EXPECT_EQ(screen.check(now + kMs, CommandSample{0.5, 1.0, 0.0, 0.0, now + 2 * kMs}, now), Rejection::kOutOfRange);
  EXPECT_EQ(screen.counts().future, 1u);
  EXPECT_EQ(screen.counts().stale, 1u);
  EXPECT_EQ(screen.counts().duplicate, 1u);
  EXPECT_EQ(screen.counts().out_of_range, 2u);
}

// What a command carries for the model-based downlink is screened too: a non-finite
// model state or announced r, and steps of r out of order, never reach the rebuild.
TEST(SampleScreen, rejects_commands_whose_reference_model_points_are_not_finite_or_out_of_order) {
  SampleScreen screen(ScreenParams{}, 5 * kMs);
  const TimeNs now = 2'000 * kMs;
  CommandSample good{0.5, 1.0, 0.0, 0.0, std::nullopt};
  good.reference_now.order = good.reference_delayed.order = 3;
  good.reference_now.change_count = 2;
  good.reference_now.changes[0] = InputChange{kMs, 1.2};
  good.reference_now.changes[1] = InputChange{2 * kMs, 1.0};
  EXPECT_EQ(screen.check(now, good, now), Rejection::kNone);

  CommandSample bad_state = good;
  bad_state.reference_delayed.x[2] = NAN;
  EXPECT_EQ(screen.check(now + kMs, bad_state, now), Rejection::kNonFinite);
  CommandSample bad_input = good;
  bad_input.reference_now.changes[1].input = INFINITY;
  EXPECT_EQ(screen.check(now + kMs, bad_input, now), Rejection::kNonFinite);
  CommandSample unordered = good;
  unordered.reference_now.changes[1].after = kMs;  // not after the first step
  EXPECT_EQ(screen.check(now + kMs, unordered, now), Rejection::kOutOfRange);
  CommandSample at_the_point = good;
  at_the_point.reference_now.changes[0].after = 0;  // a step at the point itself is its input
  EXPECT_EQ(screen.check(now + kMs, at_the_point, now), Rejection::kOutOfRange);
  // Beyond the count nothing is looked at.
  CommandSample counted = good;
  counted.reference_now.changes[3] = InputChange{-5, NAN};
  EXPECT_EQ(screen.check(now + kMs, counted, now), Rejection::kNone);
}

TEST(SampleScreen, without_a_clock_skips_the_timing_rules_but_not_the_duplicates) {
  SampleScreen screen(ScreenParams{}, kHold);
  const HeadingSample good{1.0, 0.0};
  EXPECT_EQ(screen.check(10'000 * kMs, good, std::nullopt), Rejection::kNone);  // far ahead: fine in lockstep
  EXPECT_EQ(screen.check(10'000 * kMs, good, std::nullopt), Rejection::kDuplicate);
}

// An intruder that guesses stamps before the run has begun stamps them below 0. Such a
// sample once reached the model-based uplink rebuild, which indexed its ring with it.
TEST(SampleScreen, rejects_a_stamp_before_the_run_began_as_stale_with_a_clock_or_without) {
  SampleScreen screen(ScreenParams{}, 5 * kMs);
  const HeadingSample good{1.0, 0.0};
  EXPECT_EQ(screen.check(-kMs, good, 2 * kMs), Rejection::kStale);  // within stale_after of now: still stale
  EXPECT_EQ(screen.check(-1, good, std::nullopt), Rejection::kStale);
  const CommandSample command{0.5, 1.0, 0.0, 0.0, std::nullopt};
  EXPECT_EQ(screen.check(-kMs, command, 0), Rejection::kStale);
  EXPECT_EQ(screen.check(0, good, 0), Rejection::kNone);  // the run's first instant is fine
  EXPECT_EQ(screen.counts().stale, 3u);
}

TEST(ScreenParams, each_rule_names_its_field) {
  ScreenParams p;
  p.max_abs_heading_rate = 0.0;
  try {
    p.validate();
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), "max_abs_heading_rate");
  }
  p = ScreenParams{};
  p.future_tolerance = -1.0;
  EXPECT_THROW(p.validate(), ConfigError);
}

}  // namespace
}  // namespace ddmr::core
