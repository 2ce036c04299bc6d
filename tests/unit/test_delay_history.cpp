// The consumer side of a constant-delay link: usable from stamp + tau on, never before.
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "core/control/delay_history.hpp"
#include "core/control/signals.hpp"

namespace ddmr::core {
namespace {

constexpr TimeNs kMs = 1'000'000;
constexpr TimeNs kTau = 300 * kMs;

TEST(DelayHistory, a_sample_is_unusable_one_nanosecond_before_stamp_plus_tau_and_usable_at_it) {
  HeadingHistory h(kTau, HeadingSample{1.0, 0.0});
  h.insert(700 * kMs, HeadingSample{1.5, 0.0});
  h.insert(701 * kMs, HeadingSample{1.6, 0.0});
  EXPECT_EQ(h.latest_usable(kTau + 700 * kMs - 1), nullptr);  // still the initial output
  ASSERT_NE(h.latest_usable(kTau + 700 * kMs), nullptr);      // 0.7 + 0.3 = 1.0 exactly
  EXPECT_DOUBLE_EQ(h.latest_usable(kTau + 700 * kMs)->payload.phi, 1.5);
  EXPECT_DOUBLE_EQ(h.latest_usable(kTau + 701 * kMs - 1)->payload.phi, 1.5);
  EXPECT_DOUBLE_EQ(h.latest_usable(kTau + 701 * kMs)->payload.phi, 1.6);
}

TEST(DelayHistory, answers_the_operating_point_before_the_first_sample) {
  HeadingHistory h(kTau, HeadingSample{1.0, 0.0});
  const DelayedHeading before = delayed_heading(h, 5 * kMs, HoldOrder::kSecond);
  EXPECT_DOUBLE_EQ(before.psi5, 1.0);
  EXPECT_DOUBLE_EQ(before.psi6, 0.0);
  h.insert(0, HeadingSample{2.0, 0.0});
  EXPECT_DOUBLE_EQ(delayed_heading(h, kTau - 1, HoldOrder::kSecond).psi5, 1.0);
  EXPECT_DOUBLE_EQ(delayed_heading(h, kTau, HoldOrder::kSecond).psi5, 2.0);
}

TEST(DelayHistory, reordered_samples_are_sorted_and_duplicates_ignored) {
  DelayHistory<int> h(0, -1);
  EXPECT_TRUE(h.insert(3, 30));
  EXPECT_TRUE(h.insert(1, 10));
  EXPECT_TRUE(h.insert(2, 20));
  EXPECT_FALSE(h.insert(2, 99));  // duplicate stamp: the first copy stays
  EXPECT_EQ(h.size(), 3u);
  const DelayHistory<int>::Entry* previous = nullptr;
  EXPECT_EQ(h.latest_usable(2, &previous)->payload, 20);
  EXPECT_EQ(previous->payload, 10);
  EXPECT_EQ(h.latest_usable(10)->payload, 30);
}

TEST(DelayHistory, forgetting_keeps_what_later_queries_need) {
  DelayHistory<int> h(10, -1);
  for (int i = 0; i < 100; ++i) h.insert(i, i);
  h.forget_before(60);  // usable at 60: stamps <= 50
  const DelayHistory<int>::Entry* previous = nullptr;
  EXPECT_EQ(h.latest_usable(60, &previous)->payload, 50);
  EXPECT_EQ(previous->payload, 49);
  EXPECT_EQ(h.size(), 51u);  // 49..99
  EXPECT_EQ(h.latest_usable(200)->payload, 99);
}

// count_usable starts from its previous answer: queries back and forth in time, between
// inserts (in and out of order) and forgets, must answer as a linear count does.
TEST(DelayHistory, queries_in_any_order_between_inserts_and_forgets_find_the_latest_usable_sample) {
  DelayHistory<int> h(10, -1);
  std::vector<TimeNs> stamps;
  const auto expected = [&](TimeNs now) {  // the latest stamp <= now - delay, by a linear scan
    TimeNs best = -1;
    for (TimeNs s : stamps) {
      if (s <= now - 10 && s > best) best = s;
    }
    return best;
  };
  const auto check = [&](TimeNs now) {
    const auto* e = h.latest_usable(now);
    EXPECT_EQ(e ? e->stamp : -1, expected(now)) << "now = " << now;
  };
  std::uint64_t state = 12345;  // a fixed LCG: the same sequence every run
  const auto next = [&state](std::uint64_t n) {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<TimeNs>((state >> 33) % n);
  };
  TimeNs now = 0;
  for (int i = 0; i < 2000; ++i) {
    const TimeNs stamp = now + next(40) - 5;  // mostly ahead of now - delay, sometimes out of order
    if (h.insert(stamp, i)) stamps.push_back(stamp);
    check(now);
    check(now + next(60) - 30);  // a jump either way
    check(now);
    now += next(3);
    if (i % 7 == 0) {
      h.forget_before(now, 2);
      std::vector<TimeNs> kept;
      for (std::size_t k = 0; k < h.size(); ++k) kept.push_back(h.usable(now + 1'000'000, h.size() - 1 - k)->stamp);
      stamps = kept;  // what is left, for the linear scan
      check(now);
    }
  }
}

TEST(Extrapolation, holds_to_zero_first_and_second_order) {
  const double v = 1.0, r = 2.0, a = -4.0, age = 0.5;
  EXPECT_DOUBLE_EQ(extrapolate(v, r, a, age, HoldOrder::kZero).value, 1.0);
  EXPECT_DOUBLE_EQ(extrapolate(v, r, a, age, HoldOrder::kFirst).value, 2.0);
  EXPECT_DOUBLE_EQ(extrapolate(v, r, a, age, HoldOrder::kFirst).rate, 2.0);
  EXPECT_DOUBLE_EQ(extrapolate(v, r, a, age, HoldOrder::kSecond).value, 1.5);  // 1 + 1 - 0.5
  EXPECT_DOUBLE_EQ(extrapolate(v, r, a, age, HoldOrder::kSecond).rate, 0.0);   // 2 - 2
}

TEST(DelayedHeading, extrapolates_a_parabola_exactly_at_second_order) {
  // phi(t) = 1 + 0.5 t + 0.3 t^2 sampled every ms with its rate; the rate difference
  // of two samples is exactly phi'' for a parabola.
  HeadingHistory h(kTau, HeadingSample{1.0, 0.0});
  auto phi = [](double t) { return 1.0 + 0.5 * t + 0.3 * t * t; };
  auto rate = [](double t) { return 0.5 + 0.6 * t; };
  for (TimeNs s = 0; s <= 10 * kMs; s += kMs) h.insert(s, HeadingSample{phi(to_seconds(s)), rate(to_seconds(s))});
  const TimeNs now = kTau + 5 * kMs + 400'000;  // 0.4 ms after sample 5 became usable
  const double t = to_seconds(5 * kMs + 400'000);
  const DelayedHeading second = delayed_heading(h, now, HoldOrder::kSecond);
  EXPECT_NEAR(second.psi5, phi(t), 1e-14);
  EXPECT_NEAR(second.psi6, rate(t), 1e-12);
  EXPECT_NEAR(second.phi_ddot, 0.6, 1e-9);
  const DelayedHeading first = delayed_heading(h, now, HoldOrder::kFirst);
  EXPECT_NEAR(first.psi5, phi(t) - 0.3 * 0.0004 * 0.0004, 1e-14);
  const DelayedHeading zero = delayed_heading(h, now, HoldOrder::kZero);
  EXPECT_DOUBLE_EQ(zero.psi5, phi(to_seconds(5 * kMs)));
}

TEST(HeldCommand, carries_w1_and_holds_w2_tilde_with_its_derivatives) {
  CommandHistory h(0, CommandSample{0.5, 1.0, 0.0, 0.0, std::nullopt});
  h.insert(kMs, CommandSample{0.55, 2.0, 10.0, -100.0, std::nullopt});
  const HeldCommand c = held_command(h, kMs + 500'000, HoldOrder::kSecond);
  EXPECT_DOUBLE_EQ(c.w1, 0.55);
  EXPECT_NEAR(c.w2_tilde, 2.0 + 10.0 * 5e-4 - 50.0 * 25e-8, 1e-15);
  EXPECT_DOUBLE_EQ(held_command(h, kMs - 1, HoldOrder::kSecond).w2_tilde, 1.0);
  EXPECT_DOUBLE_EQ(held_command(h, kMs + 500'000, HoldOrder::kZero).w2_tilde, 2.0);
}

}  // namespace
}  // namespace ddmr::core
