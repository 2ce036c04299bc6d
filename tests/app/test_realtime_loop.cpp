// The real-time loop's thread: app::raise_loop_thread (the loop above the rest of its
// SCHED_FIFO process), the overrun guard's action app::leave_fifo (every thread of a
// SCHED_FIFO process back on the normal scheduler), and app::run_realtime raising its
// thread and reporting a loop that has fallen behind for good, once; and its wake-up,
// app::sleep_then_spin_until (asleep until `spin` before the deadline, then on the CPU
// to it, never out before it). The SCHED_FIFO cases
// need it permitted (root or ulimit -r >= 21) and are skipped where it is not.
#include <gtest/gtest.h>
#include <linux/capability.h>
#include <sched.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <ctime>
#include <string>
#include <thread>
#include <vector>

#include "app/clock_driver.hpp"
#include "app/realtime.hpp"
#include "app/steady_clock.hpp"
#include "core/base/config_error.hpp"

namespace ddmr::app {
namespace {

using namespace std::chrono_literals;

TEST(LeaveFifo, moves_every_thread_of_a_fifo_process_to_the_normal_scheduler) {
  sched_param fifo{};
  fifo.sched_priority = 1;
  if (sched_setscheduler(0, SCHED_FIFO, &fifo) != 0) GTEST_SKIP() << "SCHED_FIFO is not permitted here";
  std::atomic<pid_t> other_tid{0};
  std::atomic<bool> done{false};
  std::thread other([&] {  // inherits SCHED_FIFO, as Fast DDS's threads do
    other_tid = gettid();
    while (!done) std::this_thread::sleep_for(1ms);
  });
  while (other_tid == 0) std::this_thread::sleep_for(1ms);
  ASSERT_EQ(sched_getscheduler(other_tid), SCHED_FIFO);

  EXPECT_GE(leave_fifo(), 2);
  EXPECT_EQ(sched_getscheduler(0), SCHED_OTHER);
  EXPECT_EQ(sched_getscheduler(other_tid), SCHED_OTHER);
  done = true;
  other.join();
}

int fifo_priority(pid_t tid) {
  sched_param p{};
  return sched_getscheduler(tid) == SCHED_FIFO && sched_getparam(tid, &p) == 0 ? p.sched_priority : 0;
}

// This thread and one it starts (as Fast DDS's threads are started) on SCHED_FIFO 20;
// both back on the normal scheduler at the end.
class FifoProcess : public ::testing::Test {
 protected:
  void SetUp() override {
    sched_param fifo{};
    fifo.sched_priority = 20;
    if (sched_setscheduler(0, SCHED_FIFO, &fifo) != 0) GTEST_SKIP() << "SCHED_FIFO 20 is not permitted here";
    other_ = std::thread([this] {
      other_tid_ = gettid();
      while (!done_) std::this_thread::sleep_for(1ms);
    });
    while (other_tid_ == 0) std::this_thread::sleep_for(1ms);
  }
  void TearDown() override {
    done_ = true;
    if (other_.joinable()) other_.join();
    leave_fifo();
  }
  std::atomic<pid_t> other_tid_{0};
  std::atomic<bool> done_{false};
  std::thread other_;
};

TEST_F(FifoProcess, raise_loop_thread_puts_the_calling_thread_loop_boost_above_the_others) {
  RealtimeOptions o;
  o.priority = 20;
  o.loop_boost = 3;
  EXPECT_EQ(raise_loop_thread(o), 23);
  EXPECT_EQ(fifo_priority(gettid()), 23);
  EXPECT_EQ(fifo_priority(other_tid_), 20);  // the middleware's threads stay where they were
}

TEST_F(FifoProcess, raise_loop_thread_with_no_boost_leaves_the_loop_with_the_others) {
  RealtimeOptions o;
  o.loop_boost = 0;
  EXPECT_EQ(raise_loop_thread(o), 20);
  EXPECT_EQ(fifo_priority(gettid()), 20);
}

// Where a higher priority than the process's is not permitted (here: SCHED_FIFO 20 set
// first, then CAP_SYS_NICE given up under RLIMIT_RTPRIO 0, which permits no raise, as
// `ulimit -r 20` permits none above 20), the loop stays with the others and runs on.
// In a child process, which gives up the capability for good.
TEST(RaiseLoopThread, stays_at_the_process_priority_where_a_higher_one_is_not_permitted) {
  rlimit rtprio{};
  if (getrlimit(RLIMIT_RTPRIO, &rtprio) != 0 || rtprio.rlim_cur >= 21) {
    GTEST_SKIP() << "RLIMIT_RTPRIO permits 21 here: nothing would refuse the raise";
  }
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    sched_param fifo{};
    fifo.sched_priority = 20;
    if (sched_setscheduler(0, SCHED_FIFO, &fifo) != 0) _exit(3);
    __user_cap_header_struct header{_LINUX_CAPABILITY_VERSION_3, 0};
    __user_cap_data_struct caps[2]{};
    if (syscall(SYS_capget, &header, caps) != 0) _exit(4);
    caps[CAP_SYS_NICE / 32].effective &= ~(1u << (CAP_SYS_NICE % 32));
    if (syscall(SYS_capset, &header, caps) != 0) _exit(4);
    RealtimeOptions o;  // --loop-boost 1: asks for 21
    _exit(raise_loop_thread(o) == 20 && fifo_priority(gettid()) == 20 ? 0 : 1);
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  if (WEXITSTATUS(status) == 3) GTEST_SKIP() << "SCHED_FIFO 20 is not permitted here";
  ASSERT_NE(WEXITSTATUS(status), 4) << "could not give up CAP_SYS_NICE";
  EXPECT_EQ(WEXITSTATUS(status), 0) << "the loop's thread did not stay at SCHED_FIFO 20, or raise_loop_thread said otherwise";
}

TEST(RaiseLoopThread, leaves_a_thread_on_the_normal_scheduler_alone) {
  ASSERT_EQ(sched_getscheduler(0), SCHED_OTHER);
  EXPECT_EQ(raise_loop_thread(RealtimeOptions{}), 0);
  EXPECT_EQ(sched_getscheduler(0), SCHED_OTHER);
}

TEST(RealtimeOptionsCheck, a_loop_boost_below_zero_or_above_priority_99_is_refused_naming_the_flag) {
  const auto refused = [](int priority, int boost) {
    RealtimeOptions o;
    o.priority = priority;
    o.loop_boost = boost;
    try {
      o.validate();
    } catch (const core::ConfigError& e) {
      return std::string(e.what()).find("--loop-boost") != std::string::npos;
    }
    return false;
  };
  EXPECT_TRUE(refused(20, -1));
  EXPECT_TRUE(refused(20, 80));
  EXPECT_FALSE(refused(20, 79));
  EXPECT_FALSE(refused(0, 1));
}

TEST(LeaveFifo, leaves_a_process_on_the_normal_scheduler_alone) {
  ASSERT_EQ(sched_getscheduler(0), SCHED_OTHER);
  EXPECT_EQ(leave_fifo(), 0);
  EXPECT_EQ(sched_getscheduler(0), SCHED_OTHER);
}

// CPU time of the calling thread [ns].
core::TimeNs thread_cpu_ns() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<core::TimeNs>(t.tv_sec) * 1'000'000'000 + t.tv_nsec;
}

// The CPU time [ns] of `rounds` waits for a deadline `interval` ahead, `spin` of each on
// the CPU; every wait must end at or after its deadline.
core::TimeNs cpu_of_waits(core::TimeNs interval, core::TimeNs spin, int rounds) {
  const core::TimeNs before = thread_cpu_ns();
  for (int i = 0; i < rounds; ++i) {
    const core::TimeNs deadline = steady_now() + interval;
    sleep_then_spin_until(deadline, spin);
    EXPECT_GE(steady_now(), deadline) << "out before its deadline, round " << i;
  }
  return thread_cpu_ns() - before;
}

TEST(SleepThenSpin, sleeps_to_spin_before_the_deadline_then_spins_to_it) {
  // 20 waits of 10 ms with a 4 ms spin: 80 ms on the CPU if nothing preempts the spins,
  // 200 ms if it never slept. The bounds leave room for a loaded host (a spin preempted,
  // a sleep that woke late and left less to spin).
  constexpr core::TimeNs kInterval = 10'000'000, kSpin = 4'000'000;
  constexpr int kRounds = 20;
  const core::TimeNs spinning = cpu_of_waits(kInterval, kSpin, kRounds);
  EXPECT_GT(spinning, kRounds * kSpin / 4) << "it did not spin its last " << kSpin << " ns";
  EXPECT_LT(spinning, kRounds * kInterval * 6 / 10) << "it did not sleep first";
  // Without a spin it sleeps to the deadline: the wake-ups alone cost the CPU.
  EXPECT_LT(cpu_of_waits(kInterval, 0, kRounds), kRounds * kInterval / 10);
}

// A 1 kHz node whose steps take `work` of steady-clock time each.
class BusyNode final : public core::PeriodicNode {
 public:
  BusyNode(core::TimeNs end, core::TimeNs work) : end_(end), work_(work) {}
  core::TimeNs period() const override { return 1'000'000; }
  core::TimeNs first_step() const override { return 0; }
  core::TimeNs end() const override { return end_; }
  void begin_step(core::TimeNs) override {}
  bool inputs_cover(core::TimeNs) const override { return true; }
  void end_step(core::TimeNs) override {
    const core::TimeNs until = steady_now() + work_;
    while (steady_now() < until) {
    }
  }
  core::StepPromise promise() const override { return {}; }
  void send_marker(const core::StepPromise&) override {}

 private:
  core::TimeNs end_, work_;
};

std::vector<core::Event> run(BusyNode& node) {
  std::vector<core::Event> events;
  const NodeTransport io{[](std::optional<core::TimeNs>) {}, [](std::chrono::nanoseconds) { return true; },
                         [] { return std::string(); }};
  RealtimeOptions no_spin;
  no_spin.spin_us = 0;
  run_realtime(node, steady_now() + 1'000'000, io, no_spin, [&](const core::Event& e) { events.push_back(e); });
  return events;
}

TEST(RunRealtime, reports_once_a_loop_that_stays_behind_its_deadlines_for_the_overrun_limit) {
  // Steps of 1.3 ms at 1 ms: behind from the second step on, for the whole 1.2 s run
  // (about 1.6 s of wall time), so the 1 s limit is reached once.
  BusyNode node(1'200'000'000, 1'300'000);
  const std::vector<core::Event> events = run(node);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].kind, "loop_overrun");
  EXPECT_EQ(events[0].severity, core::Severity::kWarning);
  EXPECT_GT(events[0].t, 0);
  EXPECT_LT(events[0].t, 1'200'000'000);
  EXPECT_NE(events[0].message.find("behind its deadlines for 1000 ms without a pause"), std::string::npos)
      << events[0].message;
  EXPECT_NE(events[0].message.find("on the normal scheduler already"), std::string::npos) << events[0].message;
}

TEST(RunRealtime, a_loop_that_keeps_its_deadlines_reports_nothing) {
  BusyNode node(1'200'000'000, 0);
  EXPECT_TRUE(run(node).empty());
}

// A node that notes its thread's SCHED_FIFO priority at each step.
class PriorityProbe final : public core::PeriodicNode {
 public:
  core::TimeNs period() const override { return 1'000'000; }
  core::TimeNs first_step() const override { return 0; }
  core::TimeNs end() const override { return 5'000'000; }
  void begin_step(core::TimeNs) override { seen.push_back(fifo_priority(gettid())); }
  bool inputs_cover(core::TimeNs) const override { return true; }
  void end_step(core::TimeNs) override {}
  core::StepPromise promise() const override { return {}; }
  void send_marker(const core::StepPromise&) override {}
  std::vector<int> seen;
};

TEST_F(FifoProcess, run_realtime_steps_on_a_thread_raised_above_the_process) {
  PriorityProbe node;
  const NodeTransport io{[](std::optional<core::TimeNs>) {}, [](std::chrono::nanoseconds) { return true; },
                         [] { return std::string(); }};
  RealtimeOptions o;  // --rt-priority 20, --loop-boost 1
  run_realtime(node, steady_now() + 1'000'000, io, o, [](const core::Event&) {});
  EXPECT_EQ(node.seen, std::vector<int>(5, 21));
  EXPECT_EQ(fifo_priority(other_tid_), 20);
}

}  // namespace
}  // namespace ddmr::app
