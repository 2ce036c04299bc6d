// Loop-timing statistics (rttest-like), the overrun guard's rule, and lockstep promises.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "core/link/lockstep.hpp"
#include "core/link/loop_timing.hpp"

namespace ddmr::core {
namespace {

TEST(LoopTiming, reports_min_mean_stddev_p99_max_and_missed_deadlines) {
  LoopTiming t(100'000);  // 10 kHz
  // 1000 samples: 990 at 10 us, 9 at 50 us, 1 at 150 us (a missed deadline).
  for (int i = 0; i < 990; ++i) t.record(10'000);
  for (int i = 0; i < 9; ++i) t.record(50'000);
  t.record(150'000);
  const LoopTiming::Report r = t.report();
  EXPECT_EQ(r.samples, 1000u);
  EXPECT_EQ(r.missed, 1u);
  EXPECT_DOUBLE_EQ(r.min_ns, 10'000);
  EXPECT_DOUBLE_EQ(r.max_ns, 150'000);
  const double mean = (990 * 10'000.0 + 9 * 50'000.0 + 150'000.0) / 1000.0;
  EXPECT_NEAR(r.mean_ns, mean, 1e-6);
  double ss = 990 * std::pow(10'000 - mean, 2) + 9 * std::pow(50'000 - mean, 2) + std::pow(150'000 - mean, 2);
  EXPECT_NEAR(r.stddev_ns, std::sqrt(ss / 999.0), 1e-6);
  EXPECT_DOUBLE_EQ(r.p99_ns, 10'000);  // the 990th sample is at 10 us (1 us bins, rounded down)
}

TEST(LoopTiming, early_wakeups_and_huge_latencies_are_counted_without_unbounded_memory) {
  LoopTiming t(1'000'000);
  EXPECT_FALSE(t.record(-5'000));
  EXPECT_TRUE(t.record(5'000'000'000));  // 5 s: beyond the histogram, still counted; a missed deadline
  const LoopTiming::Report r = t.report();
  EXPECT_EQ(r.samples, 2u);
  EXPECT_EQ(r.missed, 1u);
  EXPECT_DOUBLE_EQ(r.min_ns, -5'000);
  EXPECT_DOUBLE_EQ(r.p99_ns, 5'000'000'000.0);
}

TEST(Upstream, covers_a_time_only_with_a_promise_and_all_its_samples) {
  Upstream u;
  EXPECT_FALSE(u.covers(0));
  u.on_promise(StepPromise{999'999, 1, false});
  EXPECT_FALSE(u.covers(0));  // promised one sample, none received yet
  u.on_samples(1);
  EXPECT_TRUE(u.covers(999'999));
  EXPECT_FALSE(u.covers(1'000'000));
  u.on_promise(StepPromise{500, 1, false});  // stale: ignored
  EXPECT_TRUE(u.covers(999'999));
  u.on_promise(StepPromise{1'999'999, 1, false});  // a step with nothing sent (all lost)
  EXPECT_TRUE(u.covers(1'999'999));
  u.on_promise(StepPromise{2'000'000, 2, true});
  EXPECT_FALSE(u.finished());
  u.on_samples(1);
  EXPECT_TRUE(u.finished());
  EXPECT_TRUE(u.covers(1'000'000'000'000));
}

TEST(SustainedOverrun, trips_once_after_the_limit_of_unbroken_overrun_and_a_pause_starts_the_count_again) {
  constexpr TimeNs ms = 1'000'000;
  SustainedOverrun o(1000 * ms);
  // Behind from 0 to 998 ms, then one wake-up on time: no trip, and the count restarts.
  for (TimeNs t = 0; t < 999 * ms; t += ms) EXPECT_FALSE(o.update(t, true)) << t;
  EXPECT_FALSE(o.update(999 * ms, false));
  for (TimeNs t = 1000 * ms; t < 2000 * ms; t += ms) EXPECT_FALSE(o.update(t, true)) << t;
  EXPECT_FALSE(o.tripped());
  EXPECT_TRUE(o.update(2000 * ms, true));  // 1 s behind since 1000 ms
  EXPECT_TRUE(o.tripped());
  EXPECT_FALSE(o.update(2001 * ms, true));  // once only
  EXPECT_FALSE(o.update(5000 * ms, false));
  EXPECT_TRUE(o.tripped());
}

TEST(SustainedOverrun, a_loop_that_sleeps_now_and_then_never_trips) {
  constexpr TimeNs ms = 1'000'000;
  SustainedOverrun o(100 * ms);
  for (TimeNs t = 0; t < 10'000 * ms; t += ms) EXPECT_FALSE(o.update(t, t % (50 * ms) != 0)) << t;
  EXPECT_FALSE(o.tripped());
  EXPECT_THROW(SustainedOverrun(0), std::invalid_argument);
}

}  // namespace
}  // namespace ddmr::core
