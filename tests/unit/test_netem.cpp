// The netem core: tc-netem-like impairments and the timestamp-and-hold playout buffer.
// Statistical checks use fixed seeds and bounds of 4 standard deviations or more, so
// they are deterministic and still fail if a rate or a law is wrong.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "core/base/config_error.hpp"
#include "core/link/netem.hpp"
#include "core/nodes/netem_links.hpp"

namespace ddmr::core {
namespace {

constexpr TimeNs kUs = 1'000;
constexpr TimeNs kMs = 1'000'000;

using Buffer = PlayoutBuffer<int>;

LinkParams link(TimeNs hold, TimeNs lead, const ImpairmentParams& imp, std::uint64_t seed = 7) {
  LinkParams p;
  p.hold = hold;
  p.release_lead = lead;
  p.impairment = imp;
  p.seed = seed;
  return p;
}

ImpairmentParams constant_delay(double seconds) {
  ImpairmentParams imp;
  imp.delay = seconds;
  return imp;
}

// Offers n samples, one per `period`, each received at its own stamp (a zero-latency
// transport), releasing what is due at every offer time, then everything left.
std::vector<Buffer::Released> run(Buffer& b, int n, TimeNs period) {
  std::vector<Buffer::Released> out;
  for (int k = 0; k < n; ++k) {
    const TimeNs t = k * period;
    b.offer(t, k, t);
    b.release_due(t, out);
  }
  b.release_due(std::numeric_limits<TimeNs>::max(), out);
  return out;
}

// The same seeded impairment, driven on its own: what the buffer must have seen.
std::vector<Decision> replay(const ImpairmentParams& imp, std::uint64_t seed, int n) {
  Impairment i(imp, seed);
  std::vector<Decision> d;
  for (int k = 0; k < n; ++k) d.push_back(i.offer(static_cast<TimeNs>(k) * 1'000'000));
  return d;
}

// ---------------------------------------------------------------- playout buffer

TEST(NetemPlayoutBuffer, below_the_hold_each_sample_is_released_exactly_at_stamp_plus_hold_minus_lead) {
  Buffer b(link(300 * kMs, 2 * kMs, constant_delay(0.1)));
  const auto out = run(b, 1000, kMs);
  ASSERT_EQ(out.size(), 1000u);
  for (std::size_t k = 0; k < out.size(); ++k) {
    EXPECT_EQ(out[k].stamp, static_cast<TimeNs>(k) * kMs);
    EXPECT_EQ(out[k].payload, static_cast<int>(k));
    EXPECT_EQ(out[k].release_at, out[k].stamp + 298 * kMs);
  }
  const LinkStats s = b.stats();
  EXPECT_EQ(s.received, 1000u);
  EXPECT_EQ(s.delivered, 1000u);
  EXPECT_EQ(s.late, 0u);
  EXPECT_EQ(s.lost, 0u);
  EXPECT_EQ(s.reordered, 0u);
}

TEST(NetemPlayoutBuffer, a_sample_is_not_released_one_nanosecond_before_its_release_time_and_is_at_it) {
  Buffer b(link(300 * kMs, 2 * kMs, constant_delay(0.1)));
  EXPECT_FALSE(b.next_release().has_value());
  b.offer(5 * kMs, 1, 5 * kMs);
  ASSERT_TRUE(b.next_release().has_value());
  EXPECT_EQ(*b.next_release(), 303 * kMs);
  std::vector<Buffer::Released> out;
  b.release_due(303 * kMs - 1, out);
  EXPECT_TRUE(out.empty());
  b.release_due(303 * kMs, out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].release_at, 303 * kMs);
  EXPECT_FALSE(b.next_release().has_value());
}

TEST(NetemPlayoutBuffer, a_delay_equal_to_hold_is_in_time_and_one_nanosecond_more_is_late) {
  Buffer exact(link(300 * kMs, 2 * kMs, constant_delay(0.3)));
  const auto out = run(exact, 10, kMs);
  ASSERT_EQ(out.size(), 10u);
  EXPECT_EQ(out[0].release_at, 300 * kMs);  // the arrival is after stamp + hold - lead
  EXPECT_EQ(exact.stats().late, 0u);

  Buffer over(link(300 * kMs - 1, 2 * kMs, constant_delay(0.3)));
  EXPECT_TRUE(run(over, 10, kMs).empty());
  EXPECT_EQ(over.stats().late, 10u);
}

TEST(NetemPlayoutBuffer, delay_above_hold_makes_every_sample_late_and_counts_it) {
  Buffer b(link(200 * kMs, 2 * kMs, constant_delay(0.25)));
  EXPECT_TRUE(run(b, 500, kMs).empty());
  const LinkStats s = b.stats();
  EXPECT_EQ(s.late, 500u);
  EXPECT_EQ(s.late_copies, 500u);
  EXPECT_EQ(s.delivered, 0u);
}

TEST(NetemPlayoutBuffer, real_transport_latency_is_part_of_the_network_delay) {
  Buffer b(link(300 * kMs, 2 * kMs, ImpairmentParams{}));
  std::vector<Buffer::Released> out;
  b.offer(0, 1, 50 * kMs);             // arrives early: held until 298 ms
  b.offer(1 * kMs, 2, 1 * kMs + 299 * kMs);  // arrives within the lead: released on arrival
  b.offer(2 * kMs, 3, 2 * kMs + 301 * kMs);  // arrives after stamp + hold: late
  b.release_due(std::numeric_limits<TimeNs>::max(), out);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].release_at, 298 * kMs);
  EXPECT_EQ(out[1].release_at, 300 * kMs);
  EXPECT_EQ(b.stats().late, 1u);
}

TEST(NetemPlayoutBuffer, uniform_jitter_20_to_250_ms_is_never_late_with_hold_300_ms) {
  ImpairmentParams imp;
  imp.delay = 0.135;
  imp.jitter = 0.115;  // delays in [20, 250] ms
  Buffer b(link(300 * kMs, 2 * kMs, imp, 42));
  const auto out = run(b, 20000, kMs);
  EXPECT_EQ(out.size(), 20000u);
  EXPECT_EQ(b.stats().late, 0u);
  for (const auto& r : out) EXPECT_EQ(r.release_at, r.stamp + 298 * kMs);
}

TEST(NetemPlayoutBuffer, with_hold_200_ms_the_late_count_matches_an_independent_replay) {
  ImpairmentParams imp;
  imp.delay = 0.135;
  imp.jitter = 0.115;
  constexpr int kN = 20000;
  Buffer b(link(200 * kMs, 2 * kMs, imp, 42));
  const auto out = run(b, kN, kMs);

  std::uint64_t expected_late = 0;
  for (const Decision& d : replay(imp, 42, kN)) expected_late += d.copy[0].delay > 200 * kMs ? 1 : 0;
  // About 50/230 of the samples: a count that can only match by construction.
  EXPECT_GT(expected_late, 3500u);
  EXPECT_EQ(b.stats().late, expected_late);
  EXPECT_EQ(out.size(), kN - expected_late);
}

TEST(NetemPlayoutBuffer, emulated_reordering_is_counted_and_undone) {
  ImpairmentParams imp;
  imp.delay = 0.1;
  imp.reorder = 0.25;  // a reordered sample skips the 100 ms and overtakes the last ones
  constexpr int kN = 5000;
  constexpr TimeNs kPeriod = 10 * kMs;
  Buffer b(link(300 * kMs, 2 * kMs, imp, 3));
  const auto out = run(b, kN, kPeriod);

  // Independent count from the definition: an arrival earlier than the latest arrival
  // of the samples stamped before it.
  std::uint64_t expected = 0;
  TimeNs latest = std::numeric_limits<TimeNs>::min();
  int k = 0;
  for (const Decision& d : replay(imp, 3, kN)) {
    const TimeNs arrival = k++ * kPeriod + d.copy[0].delay;
    if (arrival < latest) ++expected;
    latest = std::max(latest, arrival);
  }
  EXPECT_GT(expected, 1000u);
  EXPECT_EQ(b.stats().reordered, expected);

  ASSERT_EQ(out.size(), static_cast<std::size_t>(kN));
  for (std::size_t i = 0; i < out.size(); ++i) {
    EXPECT_EQ(out[i].stamp, static_cast<TimeNs>(i) * kPeriod);  // stamp order restored
    EXPECT_EQ(out[i].release_at, out[i].stamp + 298 * kMs);    // and the constant delay
  }
}

TEST(NetemPlayoutBuffer, samples_offered_out_of_stamp_order_are_released_in_stamp_order_and_counted) {
  Buffer b(link(100 * kMs, 0, ImpairmentParams{}));
  b.offer(20 * kMs, 2, 25 * kMs);
  b.offer(10 * kMs, 1, 26 * kMs);  // stamped earlier, arrived later
  std::vector<Buffer::Released> out;
  b.release_due(200 * kMs, out);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].payload, 1);
  EXPECT_EQ(out[1].payload, 2);
  EXPECT_EQ(b.stats().reordered, 1u);
}

TEST(NetemPlayoutBuffer, emulated_duplicates_are_delivered_once_and_late_copies_are_counted_apart) {
  ImpairmentParams imp;
  imp.delay = 0.05;
  imp.jitter = 0.04;  // 10..90 ms
  imp.duplicate = 0.3;
  constexpr int kN = 10000;
  const TimeNs hold = 70 * kMs;
  Buffer b(link(hold, 1 * kMs, imp, 11));
  const auto out = run(b, kN, kMs);

  std::uint64_t dup = 0, late = 0, late_copies = 0;
  for (const Decision& d : replay(imp, 11, kN)) {
    dup += d.copies == 2 ? 1 : 0;
    int in_time = 0;
    for (int i = 0; i < d.copies; ++i) {
      const bool copy_late = d.copy[static_cast<std::size_t>(i)].delay > hold;
      late_copies += copy_late ? 1 : 0;
      in_time += copy_late ? 0 : 1;
    }
    late += in_time == 0 ? 1 : 0;
  }
  const LinkStats s = b.stats();
  EXPECT_GT(dup, 2500u);
  EXPECT_EQ(s.duplicated, dup);
  EXPECT_EQ(s.late, late);
  EXPECT_EQ(s.late_copies, late_copies);
  EXPECT_GT(s.late_copies, s.late);  // some duplicated samples made it on one copy only
  EXPECT_EQ(s.delivered, kN - late);

  std::set<TimeNs> stamps;
  for (const auto& r : out) EXPECT_TRUE(stamps.insert(r.stamp).second) << "stamp " << r.stamp << " twice";
}

TEST(NetemPlayoutBuffer, a_stamp_offered_twice_by_the_transport_is_delivered_once_and_counted) {
  Buffer b(link(100 * kMs, 0, constant_delay(0.01)));
  std::vector<Buffer::Released> out;
  b.offer(0, 1, 0);
  b.offer(0, 2, 1 * kMs);  // pending: not queued again
  b.release_due(100 * kMs, out);
  b.offer(0, 3, 100 * kMs);  // already delivered: not delivered again
  b.release_due(std::numeric_limits<TimeNs>::max(), out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].payload, 1);
  EXPECT_EQ(b.stats().duplicate_offers, 2u);
  EXPECT_EQ(b.stats().delivered, 1u);
}

TEST(NetemPlayoutBuffer, a_transport_duplicate_of_a_lost_sample_stays_lost) {
  ImpairmentParams imp;
  imp.loss_model = LossModel::kBernoulli;
  imp.loss = 1.0;
  Buffer b(link(100 * kMs, 0, imp));
  std::vector<Buffer::Released> out;
  b.offer(0, 1, 0);
  b.offer(0, 1, 0);
  b.release_due(std::numeric_limits<TimeNs>::max(), out);
  EXPECT_TRUE(out.empty());
  EXPECT_EQ(b.stats().lost, 1u);
  EXPECT_EQ(b.stats().duplicate_offers, 1u);
}

TEST(NetemPlayoutBuffer, an_offer_older_than_the_duplicate_window_is_late_and_never_delivered) {
  Buffer b(link(100 * kMs, 0, ImpairmentParams{}));
  std::vector<Buffer::Released> out;
  b.offer(0, 1, 0);
  b.release_due(1000 * kMs, out);
  b.offer(0, 1, 1000 * kMs);  // the window forgot stamp 0 (it is 10 holds old)
  b.release_due(std::numeric_limits<TimeNs>::max(), out);
  EXPECT_EQ(out.size(), 1u);
  EXPECT_EQ(b.stats().late, 1u);
  EXPECT_EQ(b.stats().delivered, 1u);
}

TEST(NetemPlayoutBuffer, memory_stays_bounded_over_a_million_samples) {
  ImpairmentParams imp;
  imp.delay = 0.15;
  imp.jitter = 0.1;
  imp.loss_model = LossModel::kBernoulli;
  imp.loss = 0.05;
  imp.duplicate = 0.1;
  imp.reorder = 0.05;
  Buffer b(link(300 * kMs, 2 * kMs, imp));
  std::vector<Buffer::Released> out;
  std::size_t max_pending = 0, max_window = 0, delivered = 0;
  for (int k = 0; k < 1'000'000; ++k) {
    const TimeNs t = k * kMs;
    b.offer(t, k, t);
    out.clear();
    b.release_due(t, out);
    delivered += out.size();
    max_pending = std::max(max_pending, b.pending_size());
    max_window = std::max(max_window, b.window_size());
  }
  EXPECT_LE(max_pending, 301u);  // at most hold / period samples wait
  EXPECT_LE(max_window, 602u);   // the stamps of the last 2 holds
  const LinkStats s = b.stats();
  EXPECT_EQ(s.received, 1'000'000u);
  EXPECT_EQ(s.delivered + s.lost + s.late + b.pending_size(), s.received);
  EXPECT_EQ(s.delivered, delivered);

  // Also when nothing is ever delivered: the window follows the clock, not deliveries.
  imp.loss = 1.0;
  imp.duplicate = 0.0;
  imp.reorder = 0.0;
  Buffer all_lost(link(300 * kMs, 2 * kMs, imp));
  for (int k = 0; k < 100'000; ++k) all_lost.offer(k * kMs, k, k * kMs);
  EXPECT_LE(all_lost.window_size(), 602u);
}

TEST(NetemPlayoutBuffer, release_error_statistics_from_known_inputs) {
  Buffer b(link(100 * kMs, 0, ImpairmentParams{}));
  LinkStats s = b.stats();
  EXPECT_EQ(s.release_errors, 0u);
  EXPECT_EQ(s.release_error_max, 0);
  EXPECT_EQ(s.release_error_p99, 0);
  for (TimeNs e = 1; e <= 100; ++e) b.record_release(Buffer::Released{0, 0, 0}, e * kUs);  // 1..100 us late
  s = b.stats();
  EXPECT_EQ(s.release_errors, 100u);
  EXPECT_EQ(s.release_error_min, 1 * kUs);
  EXPECT_EQ(s.release_error_max, 100 * kUs);
  EXPECT_DOUBLE_EQ(s.release_error_mean, 50.5 * kUs);
  EXPECT_EQ(s.release_error_p99, 99 * kUs);  // the 99th smallest of 100
}

TEST(NetemPlayoutBuffer, a_release_after_its_gate_is_counted_and_its_times_kept) {
  Buffer b(link(10 * kMs, 2 * kMs, ImpairmentParams{}));
  b.prepare_realtime(16);
  // Due at stamp + hold - lead = 8 ms; the gate is stamp + hold = 10 ms.
  const Buffer::Released x{0, 0, 8 * kMs};
  b.record_release(x, 8 * kMs + 150 * kUs);  // 150 us late: inside the lead
  b.record_release(x, 10 * kMs);             // at the gate itself: still in time
  EXPECT_EQ(b.stats().released_past_gate, 0u);
  EXPECT_TRUE(b.past_gate().empty());
  b.record_release(x, 10 * kMs + 1);  // 1 ns past it
  ASSERT_EQ(b.past_gate().size(), 1u);
  EXPECT_EQ(b.past_gate()[0].stamp, 0);
  EXPECT_EQ(b.past_gate()[0].scheduled, 8 * kMs);
  EXPECT_EQ(b.past_gate()[0].actual, 10 * kMs + 1);
  EXPECT_FALSE(b.past_gate()[0].came_in_late);
  // One that came in 9.5 ms after its stamp was scheduled at its arrival: the netem had
  // less than the lead for it.
  b.record_release(Buffer::Released{0, 0, 9'500 * kUs}, 10 * kMs + 2);
  ASSERT_EQ(b.past_gate().size(), 2u);
  EXPECT_TRUE(b.past_gate()[1].came_in_late);
  EXPECT_EQ(b.stats().past_gate_came_in_late, 1u);
  // Counted whatever their number; kept up to kPastGateKept, the first ones.
  for (std::size_t i = 0; i < Buffer::kPastGateKept + 10; ++i) b.record_release(x, 20 * kMs + static_cast<TimeNs>(i));
  EXPECT_EQ(b.stats().released_past_gate, Buffer::kPastGateKept + 12);
  EXPECT_EQ(b.stats().past_gate_came_in_late, 1u);
  ASSERT_EQ(b.past_gate().size(), Buffer::kPastGateKept);
  EXPECT_EQ(b.past_gate()[2].actual, 20 * kMs);
  EXPECT_EQ(b.stats().release_errors, Buffer::kPastGateKept + 14);
}

TEST(NetemPlayoutBuffer, keeps_the_slowest_releases_with_their_instants_in_scheduled_order) {
  Buffer b(link(100 * kMs, 0, ImpairmentParams{}));
  b.prepare_realtime(16);
  EXPECT_TRUE(b.slowest_releases().empty());
  // 1000 releases 1 ms apart; release k is (k * 7919) % 1000 us late: every error from 0
  // to 999 us once, in an order unrelated to time.
  constexpr TimeNs kReleases = 1000;
  for (TimeNs k = 0; k < kReleases; ++k) {
    b.record_release(Buffer::Released{0, 0, k * kMs}, k * kMs + (k * 7919 % kReleases) * kUs);
  }
  const std::vector<SlowRelease> kept = b.slowest_releases();
  ASSERT_EQ(kept.size(), Buffer::kSlowestKept);
  std::vector<TimeNs> errors;
  for (std::size_t i = 0; i < kept.size(); ++i) {
    if (i > 0) {
      EXPECT_LT(kept[i - 1].scheduled, kept[i].scheduled);
    }
    const TimeNs k = kept[i].scheduled / kMs;
    EXPECT_EQ(kept[i].error, (k * 7919 % kReleases) * kUs);  // each with its own instant
    errors.push_back(kept[i].error);
  }
  std::sort(errors.begin(), errors.end());
  EXPECT_EQ(errors.front(), (kReleases - static_cast<TimeNs>(Buffer::kSlowestKept)) * kUs);  // the 64 largest
  EXPECT_EQ(errors.back(), (kReleases - 1) * kUs);
}

TEST(NetemPlayoutBuffer, release_error_p99_is_the_overflow_bin_only_when_over_one_percent_is_there) {
  LatencyStats one;
  for (int i = 0; i < 50; ++i) one.add(10 * kUs);
  for (int i = 0; i < 49; ++i) one.add(10 * kUs + 400);  // 10.4 us: rounded down to 10 us
  one.add(150 * kMs);
  EXPECT_EQ(one.p99(), 10 * kUs);
  EXPECT_EQ(one.max(), 150 * kMs);

  LatencyStats two;
  for (int i = 0; i < 98; ++i) two.add(10 * kUs);
  two.add(150 * kMs);
  two.add(120 * kMs);
  EXPECT_EQ(two.p99(), 150 * kMs);  // beyond the histogram: the max
  EXPECT_EQ(two.min(), 10 * kUs);

  LatencyStats single;
  single.add(-3 * kUs);  // released early: kept exactly in min/max
  EXPECT_EQ(single.p99(), -3 * kUs);
  EXPECT_EQ(single.min(), -3 * kUs);
}

// ---------------------------------------------------------------- impairment

TEST(NetemImpairment, bernoulli_loss_rate_is_within_four_binomial_sigmas_of_p) {
  ImpairmentParams imp;
  imp.loss_model = LossModel::kBernoulli;
  imp.loss = 0.1;
  constexpr int kN = 100000;
  int lost = 0;
  for (const Decision& d : replay(imp, 5, kN)) lost += d.lost ? 1 : 0;
  const double sigma = std::sqrt(kN * 0.1 * 0.9);  // ~95
  EXPECT_NEAR(lost, kN * 0.1, 4.0 * sigma);
}

TEST(NetemImpairment, correlated_bernoulli_loss_keeps_its_rate_and_clusters) {
  ImpairmentParams imp;
  imp.loss_model = LossModel::kBernoulli;
  imp.loss = 0.1;
  imp.loss_correlation = 0.5;
  constexpr int kN = 200000;
  int lost = 0, pairs = 0, after_loss = 0;
  bool previous = false;
  for (const Decision& d : replay(imp, 5, kN)) {
    lost += d.lost ? 1 : 0;
    if (previous) {
      ++after_loss;
      pairs += d.lost ? 1 : 0;
    }
    previous = d.lost;
  }
  // A Markov chain with lag-1 correlation rho inflates the variance by (1 + rho)/(1 - rho).
  const double sigma = std::sqrt(kN * 0.1 * 0.9 * 3.0);
  EXPECT_NEAR(lost, kN * 0.1, 4.0 * sigma);
  // P(loss | loss before) = p + rho (1 - p) = 0.55, against 0.1 without correlation.
  EXPECT_NEAR(static_cast<double>(pairs) / after_loss, 0.55, 0.02);
}

TEST(NetemImpairment, gilbert_elliott_loss_rate_matches_its_stationary_value) {
  ImpairmentParams imp;
  imp.loss_model = LossModel::kGilbertElliott;
  imp.ge_p = 0.05;
  imp.ge_r = 0.3;
  imp.ge_h = 0.2;   // loss 0.8 in Bad
  imp.ge_k = 0.99;  // loss 0.01 in Good
  constexpr int kN = 1'000'000;
  int lost = 0;
  for (const Decision& d : replay(imp, 9, kN)) lost += d.lost ? 1 : 0;

  // pi_B = p / (p + r); loss = pi_G (1 - k) + pi_B (1 - h) = 0.122857.
  const double pi_b = 0.05 / 0.35, pi_g = 1.0 - pi_b;
  const double l_b = 0.8, l_g = 0.01;
  const double rate = pi_g * l_g + pi_b * l_b;
  // Asymptotic variance of the loss indicator's mean: the losses are independent given
  // the state, whose indicator has autocovariance pi_B pi_G lambda^j, lambda = 1 - p - r:
  // n Var = l (1 - l) + 2 (l_B - l_G)^2 pi_B pi_G lambda / (1 - lambda).
  const double lambda = 1.0 - 0.05 - 0.3;
  const double var = rate * (1 - rate) + 2 * (l_b - l_g) * (l_b - l_g) * pi_b * pi_g * lambda / (1 - lambda);
  EXPECT_NEAR(static_cast<double>(lost) / kN, rate, 4.0 * std::sqrt(var / kN));  // 4 sigma = 0.0025
}

TEST(NetemImpairment, four_state_loss_rate_matches_its_stationary_value) {
  ImpairmentParams imp;
  imp.loss_model = LossModel::kFourState;
  imp.p13 = 0.02;
  imp.p31 = 0.4;
  imp.p32 = 0.3;
  imp.p23 = 0.5;
  imp.p14 = 0.01;
  // Balance equations of the chain (see ImpairmentParams):
  //   pi4 = p14 pi1                        (4 is entered from 1 only, left always)
  //   p13 pi1 + p23 pi2 = (p31 + p32) pi3   and   p32 pi3 = p23 pi2   =>   pi3 = p13 pi1 / p31
  //   pi2 = p32 pi3 / p23 = p13 p32 pi1 / (p23 p31)
  //   pi1 = 1 / (1 + p14 + p13 / p31 + p13 p32 / (p23 p31))
  // loss = pi3 + pi4 = pi1 (p13 / p31 + p14) = 0.06 / 1.09 = 0.055046.
  const double pi1 = 1.0 / (1.0 + 0.01 + 0.02 / 0.4 + 0.02 * 0.3 / (0.5 * 0.4));
  const double rate = pi1 * (0.02 / 0.4 + 0.01);

  // Losses come in bursts, so the binomial bound is too tight: estimate the standard
  // error by batch means (100 batches, each far longer than a burst).
  constexpr int kBatches = 100, kPerBatch = 10000;
  Impairment i(imp, 13);
  double sum = 0.0, sum_sq = 0.0;
  for (int b = 0; b < kBatches; ++b) {
    int lost = 0;
    for (int k = 0; k < kPerBatch; ++k) lost += i.offer(0).lost ? 1 : 0;
    const double m = static_cast<double>(lost) / kPerBatch;
    sum += m;
    sum_sq += m * m;
  }
  const double mean = sum / kBatches;
  const double se = std::sqrt((sum_sq / kBatches - mean * mean) / (kBatches - 1));
  EXPECT_GT(se, 0.0);
  EXPECT_NEAR(mean, rate, 4.5 * se);
  EXPECT_NEAR(mean, rate, 0.003);  // and the estimate itself is sane (se ~ 5e-4)
}

TEST(NetemImpairment, delay_correlation_makes_successive_delays_much_closer) {
  auto mean_step = [](double rho, double* mean_delay) {
    ImpairmentParams imp;
    imp.delay = 0.1;
    imp.jitter = 0.05;
    imp.delay_correlation = rho;
    const auto d = replay(imp, 21, 100000);
    double steps = 0.0, sum = 0.0;
    for (std::size_t k = 0; k < d.size(); ++k) {
      sum += static_cast<double>(d[k].copy[0].delay);
      if (k > 0) steps += std::abs(static_cast<double>(d[k].copy[0].delay - d[k - 1].copy[0].delay));
    }
    *mean_delay = sum / static_cast<double>(d.size());
    return steps / static_cast<double>(d.size() - 1);
  };
  double mean0 = 0.0, mean9 = 0.0;
  const double step0 = mean_step(0.0, &mean0);
  const double step9 = mean_step(0.9, &mean9);
  EXPECT_NEAR(step0, 100.0 / 3.0 * kMs, 1.0 * kMs);  // E|U1 - U2| = 1/3 of the 100 ms width
  EXPECT_LT(step9 / step0, 0.3);
  EXPECT_NEAR(mean0, 100.0 * kMs, 1.0 * kMs);  // correlation keeps the mean
  EXPECT_NEAR(mean9, 100.0 * kMs, 1.0 * kMs);
}

TEST(NetemImpairment, normal_jitter_above_the_mean_truncates_at_zero_and_counts_it) {
  ImpairmentParams imp;
  imp.distribution = DelayDistribution::kNormal;
  imp.delay = 0.01;
  imp.jitter = 0.05;
  EXPECT_NO_THROW(imp.validate());  // allowed for normal, unlike uniform
  constexpr int kN = 100000;
  const auto d = replay(imp, 17, kN);
  std::uint64_t truncated = 0;
  for (const Decision& x : d) {
    EXPECT_GE(x.copy[0].delay, 0);
    if (x.copy[0].truncated) {
      ++truncated;
      EXPECT_EQ(x.copy[0].delay, 0);
    }
  }
  const double p = 0.420740;  // Phi(-0.01 / 0.05)
  EXPECT_NEAR(static_cast<double>(truncated), kN * p, 4.0 * std::sqrt(kN * p * (1 - p)));

  Buffer b(link(300 * kMs, 2 * kMs, imp, 17));
  run(b, kN, kMs);
  EXPECT_EQ(b.stats().truncated, truncated);
}

TEST(NetemImpairment, normal_pareto_and_paretonormal_delays_have_the_documented_mean_and_spread) {
  auto moments = [](DelayDistribution dist, double* sd, double* min) {
    ImpairmentParams imp;
    imp.distribution = dist;
    imp.delay = 0.2;
    imp.jitter = 0.03;
    const auto d = replay(imp, 23, 200000);
    double s = 0.0, s2 = 0.0;
    *min = std::numeric_limits<double>::max();
    for (const Decision& x : d) {
      const double v = static_cast<double>(x.copy[0].delay) / kMs;
      s += v;
      s2 += v * v;
      *min = std::min(*min, v);
    }
    const double n = static_cast<double>(d.size());
    *sd = std::sqrt(s2 / n - (s / n) * (s / n));
    return s / n;
  };
  double sd = 0.0, min = 0.0;
  EXPECT_NEAR(moments(DelayDistribution::kNormal, &sd, &min), 200.0, 0.4);  // [ms]; se 0.07
  EXPECT_NEAR(sd, 30.0, 0.5);
  EXPECT_NEAR(moments(DelayDistribution::kPareto, &sd, &min), 200.0, 0.5);
  EXPECT_NEAR(sd, 30.0 * 1.1547, 3.0);  // heavy tail: the sample sd converges slowly
  EXPECT_GE(min, 200.0 - 30.0 * 2.0 / 3.0 - 1e-6);
  EXPECT_NEAR(moments(DelayDistribution::kParetoNormal, &sd, &min), 200.0, 0.5);
  EXPECT_NEAR(sd, 30.0 * 1.05, 2.0);
}

TEST(NetemImpairment, same_seed_gives_identical_decisions_and_another_seed_different_ones) {
  ImpairmentParams imp;
  imp.distribution = DelayDistribution::kParetoNormal;
  imp.delay = 0.1;
  imp.jitter = 0.08;
  imp.delay_correlation = 0.3;
  imp.loss_model = LossModel::kGilbertElliott;
  imp.ge_p = 0.05;
  imp.ge_r = 0.4;
  imp.duplicate = 0.1;
  imp.duplicate_correlation = 0.2;
  imp.reorder = 0.1;
  imp.reorder_delay = 0.005;
  auto same = [](const std::vector<Decision>& a, const std::vector<Decision>& b) {
    if (a.size() != b.size()) return false;
    for (std::size_t k = 0; k < a.size(); ++k) {
      if (a[k].lost != b[k].lost || a[k].copies != b[k].copies) return false;
      for (int i = 0; i < a[k].copies; ++i) {
        const auto& x = a[k].copy[static_cast<std::size_t>(i)];
        const auto& y = b[k].copy[static_cast<std::size_t>(i)];
        if (x.delay != y.delay || x.reordered != y.reordered || x.truncated != y.truncated) return false;
      }
    }
    return true;
  };
  const auto a = replay(imp, 1234, 10000);
  EXPECT_TRUE(same(a, replay(imp, 1234, 10000)));
  EXPECT_FALSE(same(a, replay(imp, 1235, 10000)));
  // Every feature is exercised, so the comparison covers them all.
  int lost = 0, dup = 0, reo = 0;
  for (const Decision& d : a) {
    lost += d.lost ? 1 : 0;
    dup += d.copies == 2 ? 1 : 0;
    reo += d.copy[0].reordered ? 1 : 0;
  }
  EXPECT_GT(lost, 0);
  EXPECT_GT(dup, 0);
  EXPECT_GT(reo, 0);
}

TEST(NetemImpairment, a_reordered_copy_gets_reorder_delay_instead_of_a_draw) {
  ImpairmentParams imp;
  imp.delay = 0.1;
  imp.jitter = 0.05;
  imp.reorder = 0.5;
  imp.reorder_delay = 0.003;
  int reordered = 0;
  for (const Decision& d : replay(imp, 8, 1000)) {
    if (d.copy[0].reordered) {
      ++reordered;
      EXPECT_EQ(d.copy[0].delay, 3 * kMs);
    } else {
      EXPECT_GE(d.copy[0].delay, 50 * kMs);
    }
  }
  EXPECT_NEAR(reordered, 500, 4 * std::sqrt(250.0));
}

// ---------------------------------------------------------------- validation

std::string failing_field(const ImpairmentParams& p) {
  try {
    p.validate();
  } catch (const ConfigError& e) {
    return e.field();
  }
  return "";
}

TEST(NetemImpairmentParams, defaults_are_valid_and_impair_nothing) {
  EXPECT_EQ(failing_field(ImpairmentParams{}), "");
  for (const Decision& d : replay(ImpairmentParams{}, 1, 100)) {
    EXPECT_FALSE(d.lost);
    EXPECT_EQ(d.copies, 1);
    EXPECT_EQ(d.copy[0].delay, 0);
  }
}

TEST(NetemImpairmentParams, uniform_jitter_larger_than_the_delay_is_rejected_naming_jitter) {
  ImpairmentParams p;
  p.delay = 0.02;
  p.jitter = 0.021;
  EXPECT_EQ(failing_field(p), "jitter");
  p.jitter = 0.02;
  EXPECT_EQ(failing_field(p), "");
}

TEST(NetemImpairmentParams, a_probability_of_1_5_is_rejected_naming_the_field) {
  ImpairmentParams p;
  p.duplicate = 1.5;
  EXPECT_EQ(failing_field(p), "duplicate");
}

TEST(NetemImpairmentParams, a_negative_delay_is_rejected_naming_delay) {
  ImpairmentParams p;
  p.delay = -0.001;
  EXPECT_EQ(failing_field(p), "delay");
}

TEST(NetemImpairmentParams, a_correlation_of_1_is_rejected_naming_the_field) {
  ImpairmentParams p;
  p.delay_correlation = 1.0;
  EXPECT_EQ(failing_field(p), "delay_correlation");
}

TEST(NetemImpairmentParams, nan_is_rejected_naming_the_field) {
  ImpairmentParams p;
  p.loss_model = LossModel::kBernoulli;
  p.loss = std::nan("");
  EXPECT_EQ(failing_field(p), "loss");
  ImpairmentParams q;
  q.reorder_delay = std::numeric_limits<double>::infinity();
  EXPECT_EQ(failing_field(q), "reorder_delay");
}

TEST(NetemImpairmentParams, a_loss_parameter_of_an_unselected_model_is_rejected) {
  ImpairmentParams p;
  p.loss = 0.1;  // forgot loss_model: bernoulli
  EXPECT_EQ(failing_field(p), "loss");
  ImpairmentParams q;
  q.loss_model = LossModel::kBernoulli;
  q.ge_h = 0.5;
  EXPECT_EQ(failing_field(q), "ge_h");
}

TEST(NetemImpairmentParams, four_state_exit_probabilities_summing_above_1_are_rejected) {
  ImpairmentParams p;
  p.loss_model = LossModel::kFourState;
  p.p13 = 0.6;
  p.p14 = 0.5;
  EXPECT_EQ(failing_field(p), "p14");
  p.p14 = 0.0;
  p.p31 = 0.7;
  p.p32 = 0.4;
  EXPECT_EQ(failing_field(p), "p32");
}

TEST(NetemLinkParams, a_release_lead_above_hold_is_rejected_and_impairment_fields_are_prefixed) {
  LinkParams p = link(10 * kMs, 11 * kMs, ImpairmentParams{});
  try {
    Buffer b(p);
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), "release_lead");
  }
  p.release_lead = 0;
  p.impairment.jitter = 0.1;  // uniform, delay 0
  try {
    p.validate();
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), "impairment.jitter");
  }
}

// ---------------------------------------------------------------- real-time schedule

TEST(NetemLinks, next_release_is_the_earliest_pending_release_of_the_three_links) {
  Scenario s;  // tau_up 0.3 s, tau_down 0, lead 2 ms
  s.run.clock = ClockMode::kLockstep;
  NetemLinks links(s);
  EXPECT_FALSE(links.next_release().has_value());
  links.loopback().offer(0, HeadingSample{}, 0);  // held until 300 - 2 ms
  ASSERT_TRUE(links.next_release().has_value());
  EXPECT_EQ(*links.next_release(), 298 * kMs);
  links.uplink().offer(-10 * kMs, HeadingSample{}, 0);  // until 288 ms
  EXPECT_EQ(*links.next_release(), 288 * kMs);
  links.downlink().offer(5 * kMs, CommandMessage{}, 5 * kMs);  // hold 0: due at once
  EXPECT_EQ(*links.next_release(), 5 * kMs);
}

// The paper-network split: the uplink sample of one period, the loop-back sample tau_down
// before it and the command of that instant all fall due at stamp + hold - lead = 300 ms.
// In real time each goes out at an instant of its own, in the order uplink, loop-back,
// downlink; in lockstep all at that one instant.
TEST(NetemLinks, in_real_time_three_links_due_at_one_instant_go_out_a_stagger_apart) {
  const auto due = [](ClockMode clock) {
    Scenario s;
    s.run.clock = clock;
    s.links.tau_up = 0.295;
    s.links.tau_down = 0.005;  // lead 2 ms
    NetemLinks links(s);
    links.uplink().offer(7 * kMs, HeadingSample{}, 7 * kMs);  // each arrives at its stamp
    links.loopback().offer(2 * kMs, HeadingSample{}, 2 * kMs);
    links.downlink().offer(297 * kMs, CommandMessage{}, 297 * kMs);
    return std::vector<TimeNs>{links.uplink().next_release().value(), links.loopback().next_release().value(),
                               links.downlink().next_release().value()};
  };
  EXPECT_EQ(due(ClockMode::kRealTime),
            (std::vector<TimeNs>{300 * kMs - 2 * kLinkStagger, 300 * kMs - kLinkStagger, 300 * kMs}));
  EXPECT_EQ(due(ClockMode::kLockstep), (std::vector<TimeNs>{300 * kMs, 300 * kMs, 300 * kMs}));
}

TEST(NetemServeSchedule, wakes_at_the_earliest_of_a_release_the_statistics_and_the_end) {
  const ServeSchedule schedule(3000 * kMs, 3500 * kMs, 1000 * kMs);
  EXPECT_EQ(*schedule.next_wake(0, std::nullopt), 1000 * kMs);  // the first statistics
  EXPECT_EQ(*schedule.next_wake(0, 7 * kMs), 7 * kMs);
  EXPECT_EQ(*schedule.next_wake(0, 2000 * kMs), 1000 * kMs);
}

// The loop sleeps until the next wake-up: one that has passed would make it spin. The
// netem did, from the run's end to serve_end (the statistics after the last ones stayed
// due at the end), and while one served robot waited for others to finish.
TEST(NetemServeSchedule, a_wake_up_time_is_never_one_that_has_passed) {
  ServeSchedule schedule(3000 * kMs, 3500 * kMs, 1000 * kMs);
  std::vector<TimeNs> stats;
  for (TimeNs t = 0; t < 3500 * kMs; t += kMs) {
    if (schedule.stats_due(t)) stats.push_back(t);
    const std::optional<TimeNs> wake = schedule.next_wake(t, std::nullopt);
    ASSERT_TRUE(wake.has_value()) << "at t = " << t;
    ASSERT_GT(*wake, t) << "at t = " << t;
  }
  EXPECT_EQ(stats, (std::vector<TimeNs>{1000 * kMs, 2000 * kMs}));  // the final ones are the node's
  EXPECT_TRUE(schedule.served(3500 * kMs));
  EXPECT_FALSE(schedule.next_wake(3500 * kMs, std::nullopt).has_value());
  EXPECT_FALSE(schedule.next_wake(9000 * kMs, 1 * kMs).has_value());
}

TEST(NetemServeSchedule, a_late_loop_gets_one_statistics_and_the_next_after_it) {
  ServeSchedule schedule(10'000 * kMs, 10'500 * kMs, 1000 * kMs);
  EXPECT_TRUE(schedule.stats_due(3200 * kMs));  // 1, 2 and 3 s passed unseen: one publication
  EXPECT_FALSE(schedule.stats_due(3300 * kMs));
  EXPECT_EQ(*schedule.next_wake(3300 * kMs, std::nullopt), 4000 * kMs);
}

TEST(NetemServeSchedule, rejects_a_non_positive_period_and_a_serve_end_before_the_run_end) {
  try {
    ServeSchedule(1000 * kMs, 1500 * kMs, 0);
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), "stats_period");
  }
  try {
    ServeSchedule(1000 * kMs, 999 * kMs, 1000 * kMs);
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), "serve_end");
  }
}

}  // namespace
}  // namespace ddmr::core
