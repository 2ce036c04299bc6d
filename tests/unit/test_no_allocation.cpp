// The real-time path allocates nothing per cycle: the node cores of the robot, the
// operator and the netem, stepped in real-time mode on in-memory ports for a warm-up
// (histories, windows and pending queues reach their steady size), then counted with
// a replaced heap allocator (malloc, which operator new and Eigen call) over many cycles. A heap allocation in a 1 kHz loop
// can take the allocator's lock or fault in a fresh page: a latency spike at random.
#include <gtest/gtest.h>

#include <cstdint>
#include <optional>

#include "core/config/scenario_yaml.hpp"
#include "core/nodes/netem_node.hpp"
#include "core/nodes/operator_node.hpp"
#include "core/nodes/robot_node.hpp"
#include "counting_allocator.hpp"

namespace ddmr::core {
namespace {

using ddmr::testing::AllocationCount;

constexpr TimeNs kMs = 1'000'000;
constexpr TimeNs kWarmUp = 1'000 * kMs;   // longer than tau and the netem's 2 tau window
constexpr TimeNs kCounted = 2'000 * kMs;  // 2000 cycles

// The main job's scenario: real time, tau_up 0.295 s, tau_down 0.005 s, a jittery lossy
// uplink and loop-back (every sample reordered), 1 kHz sensor and operator, 10 kHz inner loop.
// Its model-based holds are switched back to the polynomial ones: the tests below choose.
Scenario network(double duration) {
  Scenario s = load_scenario(DDMR_SOURCE_DIR "/deploy/scenarios/paper-network.yaml");
  s.duration = duration;
  s.schemes.loopback_hold = LoopbackHold::kHeadingHold;
  s.schemes.downlink_hold = DownlinkHold::kCommandHold;
  s.schemes.uplink_hold = UplinkHold::kHeadingHold;
  return s;
}

// Ports that keep only what a test checks: no container grows.
struct RobotSink final : RobotPorts {
  std::uint64_t headings = 0, telemetry_rows = 0, events = 0;
  HeadingMessage last;
  void heading(const HeadingMessage& m) override {
    ++headings;
    last = m;
  }
  void telemetry(const RobotReport&, const DelayedHeading&) override { ++telemetry_rows; }
  void marker(const StepPromise&) override {}
  void event(const Event&) override { ++events; }
};

struct OperatorSink final : OperatorPorts {
  std::uint64_t commands = 0, events = 0;
  CommandMessage last;
  void command(const CommandMessage& c) override {
    ++commands;
    last = c;
  }
  void telemetry(TimeNs, const OuterLayerOutput&, const DelayedHeading&) override {}
  void marker(const StepPromise&) override {}
  void event(const Event&) override { ++events; }
};

struct NetemSink final : NetemPorts {
  std::uint64_t uplinks = 0, loopbacks = 0, downlinks = 0, offers = 0, stats_rows = 0, events = 0;
  void uplink(const HeadingMessage&) override { ++uplinks; }
  void loopback(const HeadingMessage&) override { ++loopbacks; }
  void downlink(const CommandMessage&) override { ++downlinks; }
  void marker(MarkerSource, const StepPromise&) override {}
  void link_config(const LinkConfig&) override {}
  void stats(LinkId, TimeNs, const LinkStats&) override { ++stats_rows; }
  void event(const Event&) override { ++events; }
  void offered(TimeNs, LinkId, int, TimeNs) override { ++offers; }
};

// The robot and the operator as the clock driver runs them (begin_step, end_step each
// period), wired directly: each consumer holds every sample by its stamp itself.
struct Loop {
  explicit Loop(const Scenario& s) : robot(s, robot_ports), op(s, operator_ports) {}
  void step(TimeNs t) {
    robot.begin_step(t);
    op.on_uplink_heading(robot_ports.last, t);
    robot.on_loopback_heading(robot_ports.last, t);
    op.begin_step(t);
    op.end_step(t);
    robot.on_command(operator_ports.last, t);
    robot.end_step(t);
  }
  RobotSink robot_ports;
  OperatorSink operator_ports;
  RobotNode robot;
  OperatorNode op;
};

// The robot and operator cores over `s`: no allocation per cycle once warmed up.
void expect_no_allocation_per_cycle(const Scenario& s) {
  Loop loop(s);
  loop.robot.announce_engagement();
  TimeNs t = 0;
  for (; t < kWarmUp; t += kMs) loop.step(t);
  const std::uint64_t telemetry_before = loop.robot_ports.telemetry_rows;
  std::uint64_t allocations = 0;
  std::string where;
  {
    AllocationCount count;
    for (; t < kWarmUp + kCounted; t += kMs) loop.step(t);
    allocations = count.count();
    if (allocations > 0) where = count.where();
  }
  EXPECT_EQ(allocations, 0u) << where;
  // The loop did run: a heading and a command per cycle, telemetry at the record rate.
  EXPECT_EQ(loop.robot_ports.headings, static_cast<std::uint64_t>((kWarmUp + kCounted) / kMs));
  EXPECT_EQ(loop.operator_ports.commands, static_cast<std::uint64_t>((kWarmUp + kCounted) / kMs));
  EXPECT_EQ(loop.robot_ports.telemetry_rows - telemetry_before, static_cast<std::uint64_t>(kCounted / kMs));
  EXPECT_EQ(loop.robot.summary().final_mode, RobotMode::kClosedLoop);
  EXPECT_EQ(loop.robot.summary().mode_changes, 0u);
}

TEST(NoAllocation, the_robot_and_operator_cores_allocate_nothing_per_cycle_in_steady_state) {
  expect_no_allocation_per_cycle(network(4.0));
}

// The model-based holds (loop-back, downlink, uplink): their rings and model steps are
// all made up front.
TEST(NoAllocation, nor_with_the_model_based_holds_on_all_three_links) {
  Scenario s = network(4.0);
  s.schemes.loopback_hold = LoopbackHold::kModel;
  s.schemes.downlink_hold = DownlinkHold::kModel;
  s.schemes.uplink_hold = UplinkHold::kModel;
  s.validate();
  expect_no_allocation_per_cycle(s);
}

TEST(NoAllocation, the_netem_core_allocates_nothing_per_cycle_when_it_offers_and_releases) {
  const Scenario s = network(4.0);
  NetemSink ports;
  NetemNode netem(s, ports);
  const RunTiming timing = resolve_timing(s);
  ASSERT_TRUE(netem.on_run_start(RunStart{s.run.robot_id, 0, timing.end, netem.links().uplink_hold(),
                                          netem.links().downlink_hold()},
                                 0));
  TimeNs clock_now = 0;
  const std::function<TimeNs()> clock = [&clock_now] { return clock_now; };
  std::uint64_t seq = 0;
  // Each period: the robot's heading and the operator's command arrive, then the netem
  // releases what is due, as serve_realtime does when it wakes (twice: mid-period too).
  const auto cycle = [&](TimeNs t) {
    ++seq;
    clock_now = t;
    netem.on_raw_heading(HeadingMessage{s.run.robot_id, seq, t, HeadingSample{1e-3 * static_cast<double>(seq), 0.1, 0.0}}, t);
    netem.on_raw_command(CommandMessage{s.run.robot_id, seq, t, CommandSample{0.5, 1.0, 0.0, 0.0, t, 0.0}}, t);
    netem.advance_realtime(t, clock);
    clock_now = t + kMs / 2;
    netem.advance_realtime(t + kMs / 2, clock);
  };
  TimeNs t = 0;
  for (; t < kWarmUp; t += kMs) cycle(t);
  const std::uint64_t delivered_before = ports.uplinks + ports.loopbacks + ports.downlinks;
  std::uint64_t allocations = 0;
  std::string where;
  {
    AllocationCount count;
    for (; t < kWarmUp + kCounted; t += kMs) cycle(t);
    allocations = count.count();
    if (allocations > 0) where = count.where();
  }
  EXPECT_EQ(allocations, 0u) << where;
  // Samples went through all three links (1 % loss on two of them) and were logged.
  const std::uint64_t delivered = ports.uplinks + ports.loopbacks + ports.downlinks - delivered_before;
  EXPECT_GT(delivered, 3 * static_cast<std::uint64_t>(kCounted / kMs) * 95 / 100);
  EXPECT_EQ(ports.offers, 3 * seq);
  EXPECT_GT(ports.stats_rows, 0u);  // periodic statistics were published within the counted cycles
}

}  // namespace
}  // namespace ddmr::core
