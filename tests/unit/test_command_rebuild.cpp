// The model-based downlink: a command moved on by the robot must be what the operator
// would have sent later, whatever the span (lost commands) and across steps of r that
// the command announced.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/config/scenario_yaml.hpp"
#include "core/control/command_rebuild.hpp"
#include "core/nodes/stations.hpp"

namespace ddmr::core {
namespace {

constexpr TimeNs kInner = 100'000;  // 10 kHz
constexpr TimeNs kMs = 1'000'000;

// The paper scenario's operator at 1 kHz with tau_down = 0 and the model-based downlink;
// its uplink stays empty, so its heading is the resting one and w2~ moves with g alone.
Scenario operator_scenario() {
  Scenario s = load_scenario(DDMR_SOURCE_DIR "/deploy/scenarios/paper.yaml");
  s.schemes.downlink_hold = DownlinkHold::kModel;
  s.validate();
  return s;
}

struct Sent {
  TimeNs stamp;
  CommandSample command;
};

// Every command of the operator over [0, end).
std::vector<Sent> commands(const Scenario& s, TimeNs end) {
  OperatorStation op(s);
  std::vector<Sent> out;
  for (TimeNs t = 0; t < end; t += op.period()) out.push_back({t, op.tick(t).command});
  return out;
}

CommandRebuild rebuild_for(const Scenario& s) {
  const DesignGains gains = derive_gains(s.design);
  return CommandRebuild(gains.k1, gains.k2, Precompensator(s.design, ReferenceModel(s.reference_model)), 0, kInner,
                        10 * kMs);
}

// The robot holds the command sent at `from` alone (the next ones lost) and asks at each
// operator tick after it, up to `periods` later: how far is it from what the operator sent there?
double worst_gap(const Scenario& s, const std::vector<Sent>& sent, std::size_t from, int periods, bool announce) {
  CommandRebuild rebuild = rebuild_for(s);
  CommandSample held = sent[from].command;
  if (!announce) held.reference_now.change_count = held.reference_delayed.change_count = 0;
  const DelayedHeading resting{1.0, 0.0, 0.0, 0.0, 0.0, std::nullopt};
  double worst = 0.0;
  const TimeNs stamp = sent[from].stamp;
  for (TimeNs at = stamp; at <= stamp + periods * kMs; at += kInner) {
    rebuild.record(at, resting);
    const double w2_tilde = rebuild.w2_tilde(at, stamp, held);
    if ((at - stamp) % kMs == 0) {
      worst = std::max(worst, std::abs(w2_tilde - sent[from + static_cast<std::size_t>((at - stamp) / kMs)].command.w2_tilde));
    }
  }
  return worst;
}

TEST(CommandRebuild, moves_g_on_exactly_across_lost_commands_and_announced_steps_of_r) {
  const Scenario s = operator_scenario();
  const std::vector<Sent> sent = commands(s, 1000 * kMs);
  // Across the step of r at 0.5 s (the model's input now) and at 0.8 s (tau = 0.3 s later,
  // its delayed input), and away from both: four commands lost in a row.
  for (const std::size_t from : {498u, 798u, 300u}) {
    EXPECT_LE(worst_gap(s, sent, from, 4, true), 1e-9) << "from the command at " << from << " ms";
  }
  // Without the announcement the robot cannot know the steps: the test can tell.
  EXPECT_GT(worst_gap(s, sent, 498, 4, false), 1e-3);
  EXPECT_GT(worst_gap(s, sent, 798, 4, false), 1e-3);
}

TEST(CommandRebuild, adds_the_gains_times_the_change_of_the_robots_own_loop_back_heading) {
  const Scenario s = operator_scenario();
  const DesignGains gains = derive_gains(s.design);
  CommandRebuild rebuild = rebuild_for(s);
  CommandSample held = commands(s, 300 * kMs).back().command;  // g settled: only the heading moves
  const TimeNs stamp = 299 * kMs;
  double first = 0.0;
  for (TimeNs at = stamp; at <= stamp + 5 * kMs; at += kInner) {
    const double d = to_seconds(at - stamp);
    rebuild.record(at, DelayedHeading{1.0 + 0.2 * d + 3.0 * d * d, 0.2 + 6.0 * d, 6.0, 0.0, 0.0, std::nullopt});
    const double w2_tilde = rebuild.w2_tilde(at, stamp, held);
    if (at == stamp) first = w2_tilde;
    EXPECT_NEAR(w2_tilde - first, gains.k1 * (0.2 * d + 3.0 * d * d) + gains.k2 * 6.0 * d, 1e-12) << d;
  }
  EXPECT_DOUBLE_EQ(first, held.w2_tilde);  // at its own instant the command is what was sent
}

TEST(CommandRebuild, counts_a_command_first_used_after_its_base_left_the_record) {
  const Scenario s = operator_scenario();
  const DesignGains gains = derive_gains(s.design);
  CommandRebuild rebuild(gains.k1, gains.k2, Precompensator(s.design, ReferenceModel(s.reference_model)), 0, kInner,
                         kMs);  // 1 ms of record
  const CommandSample held = commands(s, 2 * kMs).front().command;
  const DelayedHeading resting{1.0, 0.0, 0.0, 0.0, 0.0, std::nullopt};
  TimeNs at = 0;
  for (; at < 5 * kMs; at += kInner) rebuild.record(at, resting);
  rebuild.record(at, resting);
  rebuild.w2_tilde(at, 0, held);  // its base, at 0, is 5 ms old
  EXPECT_EQ(rebuild.late_bases(), 1u);
  EXPECT_EQ(rebuild.foreign_models(), 0u);
  CommandSample foreign = held;
  foreign.reference_now.order = 2;
  rebuild.w2_tilde(at, kMs, foreign);
  EXPECT_EQ(rebuild.foreign_models(), 1u);
}

}  // namespace
}  // namespace ddmr::core
