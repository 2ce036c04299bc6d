#pragma once
// Items a real-time loop hands to a thread of their own: the loop copies each into a
// preallocated ring (SpscRing) and goes on; the thread hands them, oldest first, to
// `consume`, and sleeps `poll` whenever it found none. close() hands over what is queued
// and ends the thread. For the writers that must keep I/O and middleware calls off a
// loop: app::BackgroundCsv, the netem's statistics.
#include <pthread.h>
#include <sched.h>

#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <thread>
#include <utility>

#include "app/spsc_ring.hpp"

namespace ddmr::app {

// A writer thread whose I/O may block leaves the process's real-time priority
// (app/realtime.hpp): it must not take a CPU from a loop.
inline void leave_realtime_priority() {
  sched_param normal{};
  pthread_setschedparam(pthread_self(), SCHED_OTHER, &normal);
}

template <typename T>
class BackgroundQueue {
 public:
  enum class Priority {
    kNormal,   // the normal scheduler (leave_realtime_priority): for blocking I/O
    kProcess,  // the process's own, as its other threads have it (SCHED_FIFO where it runs so)
  };

  // `capacity` items in flight at most (the loop waits, counted, beyond that).
  BackgroundQueue(std::size_t capacity, std::function<void(const T&)> consume, Priority priority,
                  std::chrono::milliseconds poll)
      : ring_(capacity), consume_(std::move(consume)), priority_(priority), poll_(poll), thread_([this] { run(); }) {}
  ~BackgroundQueue() { close(); }
  BackgroundQueue(const BackgroundQueue&) = delete;
  BackgroundQueue& operator=(const BackgroundQueue&) = delete;

  // From the one producing thread.
  void push(const T& item) { ring_.push(item); }

  void close() {
    if (!thread_.joinable()) return;
    done_.store(true, std::memory_order_release);
    thread_.join();
  }
  // How often the producer found the ring full and waited for the thread.
  std::uint64_t full_waits() const { return ring_.full_waits(); }

 private:
  void run() {
    if (priority_ == Priority::kNormal) leave_realtime_priority();
    while (!done_.load(std::memory_order_acquire)) {
      if (ring_.pop_all(consume_) == 0) std::this_thread::sleep_for(poll_);
    }
    ring_.pop_all(consume_);  // what came before close()
  }

  SpscRing<T> ring_;
  std::function<void(const T&)> consume_;
  Priority priority_;
  std::chrono::milliseconds poll_;
  std::atomic<bool> done_{false};
  std::thread thread_;  // last: started once the rest is made
};

}  // namespace ddmr::app
