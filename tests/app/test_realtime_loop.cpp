// The real-time loop's overrun guard: the rule's action app::leave_fifo (every thread of a
// SCHED_FIFO process back on the normal scheduler; needs SCHED_FIFO to be permitted, root
// or ulimit -r >= 1, skipped where it is not), and app::run_realtime reporting a loop that
// has fallen behind for good, once.
#include <gtest/gtest.h>
#include <sched.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <thread>
#include <vector>

#include "app/clock_driver.hpp"
#include "app/realtime.hpp"
#include "app/steady_clock.hpp"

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

TEST(LeaveFifo, leaves_a_process_on_the_normal_scheduler_alone) {
  ASSERT_EQ(sched_getscheduler(0), SCHED_OTHER);
  EXPECT_EQ(leave_fifo(), 0);
  EXPECT_EQ(sched_getscheduler(0), SCHED_OTHER);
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
  run_realtime(node, steady_now() + 1'000'000, io, 0, [&](const core::Event& e) { events.push_back(e); });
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

}  // namespace
}  // namespace ddmr::app
