// The model-based loop-back: the newest loop-back sample moved forward with the robot's
// own w2 must be the heading channel's exact response, however old the sample.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/control/loopback_rebuild.hpp"
#include "core/math/linear_model.hpp"

namespace ddmr::core {
namespace {

constexpr TimeNs kInner = 100'000;    // 10 kHz
constexpr TimeNs kDelay = 30'000'000;  // 30 ms

HeadingLayerGains paper_gains() { return derive_gains(DesignParams{}).layer2; }

// The heading channel y''' + l12 y'' + l02 y' = l02 w2 driven by a ZOH w2, stepped exactly
// by linear_model's discretisation, step by step from 0: what the rebuild must reproduce
// from any anchor, across any gap.
struct Reference {
  StateSpace model;
  explicit Reference(const HeadingLayerGains& g) {
    model.A = Eigen::MatrixXd::Zero(3, 3);
    model.A << 0, 1, 0, 0, 0, 1, 0, -g.lambda02, -g.lambda12;
    model.B = Eigen::VectorXd(3);
    model.B << 0, 0, g.lambda02;
    model.C = Eigen::RowVectorXd::Zero(3);
    model.C(0) = 1.0;
  }
};

double w2_of(TimeNs t) { return 0.3 * std::sin(7.0 * to_seconds(t)) + (t > 20'000'000 ? 0.05 : 0.0); }

TEST(LoopbackRebuild, is_the_exact_response_to_the_recorded_w2_however_old_the_sample) {
  const HeadingLayerGains g = paper_gains();
  Reference ref(g);
  const ZohDiscretization full = discretize_zoh(ref.model, to_seconds(kInner));
  const ZohDiscretization half = discretize_zoh(ref.model, to_seconds(kInner / 2));
  LoopbackRebuild rebuild(g, kDelay, kInner, 0);

  Eigen::VectorXd x(3);
  x << 1.0, 0.2, -0.5;
  std::vector<Eigen::VectorXd> states;  // the exact state at every inner step t = k kInner
  const int steps = 2000;                // 0.2 s
  for (int k = 0; k < steps; ++k) {
    states.push_back(x);
    x = full.Phi * x + full.Gamma * w2_of(k * kInner);
  }
  // The robot: samples every 10 ms, of which it keeps only those at 0, 10, 20 and 120 ms
  // (the rest lost); it asks at the midpoint of every inner step from the delay on.
  auto sample_at = [&](int k) {
    const Eigen::VectorXd& s = states[k];
    return HeadingSample{s[0], s[1], s[2]};
  };
  const std::vector<int> kept = {0, 100, 200, 1200};
  double worst = 0.0;
  for (int k = 0; k < steps; ++k) {
    const TimeNs t = k * kInner, now = t + kInner / 2;
    int anchor = -1;
    for (int s : kept) {
      if (s * kInner + kDelay <= now) anchor = s;
    }
    if (anchor >= 0) {
      const DelayedHeading d = rebuild.at(now, anchor * kInner, sample_at(anchor));
      // The exact heading at now - delay: half an inner step past step (now - delay) / kInner.
      const int j = static_cast<int>((now - kDelay) / kInner);
      const Eigen::VectorXd want = half.Phi * states[j] + half.Gamma * w2_of(j * kInner);
      worst = std::max({worst, std::abs(d.psi5 - want[0]), std::abs(d.psi6 - want[1]) * 1e-2});
      EXPECT_EQ(d.stamp, anchor * kInner);
    }
    rebuild.record(t, w2_of(t));
  }
  // Bridging up to 100 ms (the gap from 20 to 120 ms) without loss of exactness.
  EXPECT_LT(worst, 1e-11);
}

TEST(LoopbackRebuild, keeps_the_newer_anchor_when_an_older_sample_is_offered) {
  const HeadingLayerGains g = paper_gains();
  LoopbackRebuild rebuild(g, kDelay, kInner, 0);
  for (int k = 0; k < 400; ++k) rebuild.record(k * kInner, 0.0);
  // At rest (w2 = 0, phi' = phi'' = 0) the heading stays the anchor's.
  const DelayedHeading newer = rebuild.at(kDelay + 200 * kInner, 200 * kInner, HeadingSample{2.0, 0.0, 0.0});
  const DelayedHeading older = rebuild.at(kDelay + 201 * kInner, 100 * kInner, HeadingSample{1.0, 0.0, 0.0});
  EXPECT_DOUBLE_EQ(newer.psi5, 2.0);
  EXPECT_DOUBLE_EQ(older.psi5, 2.0);
  EXPECT_EQ(older.stamp, 200 * kInner);
}

// Real time: a stalled release can deliver a sample long after it was due. Past the
// memory its w2 has left the record: the rebuild keeps its anchor and counts the sample
// once (it used to throw, which stopped the robot).
TEST(LoopbackRebuild, keeps_its_anchor_and_counts_a_sample_that_arrives_after_its_memory) {
  const TimeNs memory = 10 * kInner;
  LoopbackRebuild rebuild(paper_gains(), kDelay, kInner, memory);
  TimeNs now = 0;
  const auto step = [&] {  // one robot inner step at rest (w2 = 0)
    rebuild.record(now, 0.0);
    now += kInner;
  };
  while (now <= kDelay + 100 * kInner) step();
  const TimeNs anchor = now - kDelay;
  EXPECT_DOUBLE_EQ(rebuild.at(now, anchor, HeadingSample{2.0, 0.0, 0.0}).psi5, 2.0);
  // The next sample is held up beyond the memory: the record no longer holds its stamp.
  for (int k = 0; k < 40; ++k) {
    step();
    rebuild.at(now, anchor, HeadingSample{2.0, 0.0, 0.0});
  }
  for (int repeat = 0; repeat < 3; ++repeat) {  // offered at each step until a newer one
    step();
    const DelayedHeading d = rebuild.at(now, anchor + kInner, HeadingSample{5.0, 0.0, 0.0});
    EXPECT_DOUBLE_EQ(d.psi5, 2.0);  // the anchor's, moved on at rest
    EXPECT_EQ(d.stamp, anchor);
  }
  EXPECT_EQ(rebuild.late_samples(), 1u);
  // One in the record is used again.
  step();
  const DelayedHeading fresh = rebuild.at(now, now - kDelay - 5 * kInner, HeadingSample{3.0, 0.0, 0.0});
  EXPECT_DOUBLE_EQ(fresh.psi5, 3.0);
  EXPECT_EQ(rebuild.late_samples(), 1u);
}

// A robot that joins a run finds loop-back samples older than anything it recorded: the
// first is used all the same, moved on with the rest value w2 = 0, and counted.
TEST(LoopbackRebuild, uses_a_first_sample_older_than_the_record_and_counts_it) {
  LoopbackRebuild rebuild(paper_gains(), kDelay, kInner, 0);
  const TimeNs start = 50 * kDelay;  // the robot's first step
  TimeNs now = start;
  for (int k = 0; k < 10; ++k, now += kInner) rebuild.record(now, 0.0);
  const DelayedHeading d = rebuild.at(now, start - kDelay, HeadingSample{1.0, 0.0, 0.0});
  EXPECT_DOUBLE_EQ(d.psi5, 1.0);
  EXPECT_EQ(rebuild.late_samples(), 1u);
}

TEST(LoopbackRebuild, refuses_a_delay_shorter_than_an_inner_period) {
  EXPECT_THROW(LoopbackRebuild(paper_gains(), kInner / 2, kInner, 0), std::invalid_argument);
  EXPECT_THROW(LoopbackRebuild(paper_gains(), kDelay, 0, 0), std::invalid_argument);
  EXPECT_THROW(LoopbackRebuild(paper_gains(), kDelay, kInner, -1), std::invalid_argument);
}

}  // namespace
}  // namespace ddmr::core
