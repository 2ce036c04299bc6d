// app::leave_fifo, the overrun guard's action: every thread of a SCHED_FIFO process back
// on the normal scheduler. Needs SCHED_FIFO to be permitted (root, or ulimit -r >= 1);
// skipped where it is not.
#include <gtest/gtest.h>
#include <sched.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <thread>

#include "app/realtime.hpp"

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

  EXPECT_GE(leave_fifo("test", "a test"), 2);
  EXPECT_EQ(sched_getscheduler(0), SCHED_OTHER);
  EXPECT_EQ(sched_getscheduler(other_tid), SCHED_OTHER);
  done = true;
  other.join();
}

TEST(LeaveFifo, leaves_a_process_on_the_normal_scheduler_alone) {
  ASSERT_EQ(sched_getscheduler(0), SCHED_OTHER);
  EXPECT_EQ(leave_fifo("test", "a test"), 0);
  EXPECT_EQ(sched_getscheduler(0), SCHED_OTHER);
}

}  // namespace
}  // namespace ddmr::app
