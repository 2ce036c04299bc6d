// Lockstep promises through the netem core: over links that lose and duplicate, the
// markers it emits promise exactly the samples it released, so that a consumer goes on
// once it holds them; and the stepper's marker pacing.
#include <gtest/gtest.h>

#include <limits>
#include <set>

#include "node_fakes.hpp"

namespace ddmr::core {
namespace {

using testing::kMs;
using testing::RecordingNetemPorts;

// Bernoulli loss 0.3 on the uplink and the loop-back, impairment duplicates on the
// loop-back and the downlink; the seed fixed, so the losses are the same every run.
Scenario lossy_lockstep() {
  Scenario s = testing::paper(0.2);
  s.run.clock = ClockMode::kLockstep;
  for (ImpairmentParams* link : {&s.links.uplink, &s.links.loopback}) {
    link->loss_model = LossModel::kBernoulli;
    link->loss = 0.3;
  }
  s.links.loopback.duplicate = 0.5;
  s.links.downlink.duplicate = 0.5;
  s.links.seed = 7;
  s.validate();
  return s;
}

constexpr int kHeadings = 100;  // one per ms, stamps 0 .. 99 ms

HeadingMessage raw_heading(int k, std::uint32_t robot_id = 1) {
  return HeadingMessage{robot_id, static_cast<std::uint64_t>(k + 1), k * kMs, {1.0 + 1e-3 * k, 0.0}};
}

// The robot's promise after the heading of `last_ms`: everything before the next one.
MarkerMessage robot_marker(int last_ms, std::uint64_t sent) {
  return MarkerMessage{1, MarkerSource::kRobot, StepPromise{(last_ms + 1) * kMs - 1, sent, false}};
}

TEST(LockstepPromises, netem_markers_promise_exactly_the_headings_it_released_over_lossy_links) {
  const Scenario s = lossy_lockstep();
  RecordingNetemPorts ports;
  NetemNode netem(s, ports);
  for (int k = 0; k < kHeadings; ++k) netem.on_raw_heading(raw_heading(k), k * kMs);
  netem.on_marker(robot_marker(kHeadings - 1, kHeadings));
  netem.advance_lockstep();

  const StepPromise robot_promise = robot_marker(kHeadings - 1, kHeadings).promise;
  const NetemSummary stats = netem.summary();
  ASSERT_GT(stats.uplink.lost, 0u) << "loss 0.3 over 100 samples must lose some";
  ASSERT_GT(stats.loopback.lost, 0u);
  ASSERT_GT(stats.loopback.duplicated, 0u) << "duplicate 0.5 must duplicate some";
  EXPECT_EQ(ports.uplinks.size(), kHeadings - stats.uplink.lost);
  EXPECT_EQ(ports.loopbacks.size(), kHeadings - stats.loopback.lost) << "a duplicated sample is released once";
  std::set<TimeNs> loopback_stamps;
  for (const HeadingMessage& m : ports.loopbacks) loopback_stamps.insert(m.stamp);
  EXPECT_EQ(loopback_stamps.size(), ports.loopbacks.size());

  const auto uplink = ports.markers_of(MarkerSource::kUplink);
  const auto loopback = ports.markers_of(MarkerSource::kLoopback);
  ASSERT_EQ(uplink.size(), 1u);
  ASSERT_EQ(loopback.size(), 1u);
  EXPECT_EQ(uplink[0].sent, ports.uplinks.size());
  EXPECT_EQ(uplink[0].time, robot_promise.time + netem.links().uplink_hold());
  EXPECT_EQ(loopback[0].sent, ports.loopbacks.size());
  EXPECT_EQ(loopback[0].time, robot_promise.time + netem.links().loopback_hold());
  EXPECT_FALSE(uplink[0].final);

  // The operator's view of the uplink: it covers the promise once, and only once, it
  // has received every released sample.
  Upstream consumer;
  consumer.on_promise(uplink[0]);
  for (std::size_t i = 0; i < ports.uplinks.size(); ++i) {
    EXPECT_FALSE(consumer.covers(uplink[0].time)) << "covered with " << i << " of " << ports.uplinks.size();
    consumer.on_samples(1);
  }
  EXPECT_TRUE(consumer.covers(uplink[0].time));
}

TEST(LockstepPromises, the_netem_promises_nothing_onward_until_it_holds_every_sample_the_robot_promised) {
  const Scenario s = lossy_lockstep();
  RecordingNetemPorts ports;
  NetemNode netem(s, ports);
  for (int k = 0; k < kHeadings - 1; ++k) netem.on_raw_heading(raw_heading(k), k * kMs);
  netem.on_marker(robot_marker(kHeadings - 1, kHeadings));  // promises one more than arrived
  netem.advance_lockstep();
  EXPECT_TRUE(ports.markers.empty());
  EXPECT_TRUE(ports.uplinks.empty());

  netem.on_raw_heading(raw_heading(kHeadings - 1), (kHeadings - 1) * kMs);
  netem.advance_lockstep();
  EXPECT_EQ(ports.markers_of(MarkerSource::kUplink).size(), 1u);
  EXPECT_EQ(ports.markers_of(MarkerSource::kLoopback).size(), 1u);
  // A promise already passed on is not passed on again.
  netem.advance_lockstep();
  EXPECT_EQ(ports.markers.size(), 2u);
}

TEST(LockstepPromises, final_promises_are_passed_on_final_and_the_netem_is_finished_once_both_sources_are) {
  const Scenario s = lossy_lockstep();
  RecordingNetemPorts ports;
  NetemNode netem(s, ports);
  for (int k = 0; k < kHeadings; ++k) netem.on_raw_heading(raw_heading(k), k * kMs);
  netem.on_marker(MarkerMessage{1, MarkerSource::kRobot, StepPromise{kHeadings * kMs, kHeadings, true}});
  netem.advance_lockstep();
  EXPECT_FALSE(netem.lockstep_finished()) << "the operator has not finished";
  netem.on_marker(MarkerMessage{1, MarkerSource::kOperator, StepPromise{kHeadings * kMs, 0, true}});
  netem.advance_lockstep();
  EXPECT_TRUE(netem.lockstep_finished());
  ASSERT_EQ(ports.markers.size(), 3u);
  for (const auto& [link, p] : ports.markers) EXPECT_TRUE(p.final) << static_cast<int>(link);

  Upstream loopback;
  loopback.on_promise(ports.markers_of(MarkerSource::kLoopback).at(0));
  loopback.on_samples(ports.loopbacks.size());
  EXPECT_TRUE(loopback.finished());
  EXPECT_TRUE(loopback.covers(std::numeric_limits<TimeNs>::max())) << "a final promise covers all time";
  // A later, stale promise does not undo it.
  loopback.on_promise(StepPromise{0, 0, false});
  EXPECT_TRUE(loopback.finished());
}

TEST(LockstepPromises, a_raw_command_offered_twice_is_released_once_and_the_first_content_wins) {
  const Scenario s = lossy_lockstep();
  RecordingNetemPorts ports;
  NetemNode netem(s, ports);
  constexpr int kCommands = 20;
  for (int k = 0; k < kCommands; ++k) {
    CommandMessage first{1, static_cast<std::uint64_t>(k + 1), k * kMs, CommandSample{0.5, 1.0, 0.0, 0.0, {}}};
    CommandMessage copy = first;
    copy.command.w1 = 9.0;  // same stamp, other content: the transport's duplicate must not replace it
    netem.on_raw_command(first, k * kMs);
    netem.on_raw_command(copy, k * kMs);
  }
  const StepPromise op{kCommands * kMs - 1, kCommands, false};  // the operator sent 20
  netem.on_marker(MarkerMessage{1, MarkerSource::kOperator, op});
  netem.advance_lockstep();

  ASSERT_EQ(ports.downlinks.size(), static_cast<std::size_t>(kCommands));
  for (int k = 0; k < kCommands; ++k) {
    EXPECT_EQ(ports.downlinks[k].stamp, k * kMs);
    EXPECT_EQ(ports.downlinks[k].command.w1, 0.5) << "stamp " << k << " ms: the copy replaced the first";
    EXPECT_EQ(ports.downlinks[k].seq, static_cast<std::uint64_t>(k + 1)) << "the netem numbers what it sends";
  }
  const NetemSummary stats = netem.summary();
  EXPECT_EQ(stats.downlink.duplicate_offers, static_cast<std::uint64_t>(kCommands));
  EXPECT_GT(stats.downlink.duplicated, 0u) << "the impairment duplicated some too; still delivered once";
  const auto downlink = ports.markers_of(MarkerSource::kDownlink);
  ASSERT_EQ(downlink.size(), 1u);
  EXPECT_EQ(downlink[0].sent, static_cast<std::uint64_t>(kCommands));
  EXPECT_EQ(downlink[0].time, op.time + netem.links().downlink_hold());
}

// A periodic node of 1 ms whose inputs are in hand up to `inputs_until`; its promise
// after the step of t is "everything before t + 1 ms".
class CountingNode final : public PeriodicNode {
 public:
  TimeNs period() const override { return kMs; }
  TimeNs first_step() const override { return 0; }
  TimeNs end() const override { return 200 * kMs; }
  void begin_step(TimeNs) override {}
  bool inputs_cover(TimeNs t) const override { return t < inputs_until; }
  void end_step(TimeNs t) override {
    ++steps;
    promise_ = StepPromise{t + kMs - 1, steps, t + kMs >= end()};
  }
  StepPromise promise() const override { return promise_; }
  void send_marker(const StepPromise& p) override { sent.push_back(p); }

  TimeNs inputs_until = 0;
  std::uint64_t steps = 0;
  std::vector<StepPromise> sent;

 private:
  StepPromise promise_;
};

TEST(LockstepPromises, the_stepper_sends_a_marker_every_50_ms_of_simulated_time_and_the_final_one_at_once) {
  CountingNode node;
  node.inputs_until = node.end();
  LockstepStepper stepper(node);
  EXPECT_TRUE(stepper.advance());
  ASSERT_EQ(node.sent.size(), 5u);
  const TimeNs expected[] = {1 * kMs - 1, 51 * kMs - 1, 101 * kMs - 1, 151 * kMs - 1, 200 * kMs - 1};
  for (std::size_t i = 0; i < node.sent.size(); ++i) {
    EXPECT_EQ(node.sent[i].time, expected[i]) << "marker " << i;
    EXPECT_EQ(node.sent[i].final, i + 1 == node.sent.size());
  }
  EXPECT_EQ(node.sent.back().sent, 200u);
}

TEST(LockstepPromises, before_a_wait_the_stepper_sends_the_pending_promise_only_when_newer_than_the_last_sent) {
  CountingNode node;
  node.inputs_until = 120 * kMs;
  LockstepStepper stepper(node);
  EXPECT_FALSE(stepper.advance());
  EXPECT_EQ(stepper.next_step(), 120 * kMs);
  ASSERT_EQ(node.sent.size(), 3u);  // 1, 51 and 101 ms
  EXPECT_EQ(node.sent.back().time, 101 * kMs - 1);

  stepper.before_wait();  // the promise up to 120 ms was made but not sent
  ASSERT_EQ(node.sent.size(), 4u);
  EXPECT_EQ(node.sent.back().time, 120 * kMs - 1);
  EXPECT_EQ(node.sent.back().sent, 120u);
  stepper.before_wait();  // nothing newer: nothing sent
  EXPECT_EQ(node.sent.size(), 4u);
  EXPECT_EQ(stepper.waits(), 2u);

  // The pacing counts from the marker sent last: the next one 50 ms after 120 ms.
  node.inputs_until = node.end();
  EXPECT_TRUE(stepper.advance());
  ASSERT_EQ(node.sent.size(), 6u);
  EXPECT_EQ(node.sent[4].time, 170 * kMs - 1);
  EXPECT_TRUE(node.sent[5].final);
}

}  // namespace
}  // namespace ddmr::core
