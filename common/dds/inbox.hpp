#pragma once
// The one place a node's loop sleeps waiting for data. Readers call notify() after they
// queued new samples (from the middleware's thread); the loop waits until its own
// predicate over its readers holds, or the deadline passes:
//
//   Inbox inbox;
//   Reader<HeadingSamplePubSubType> heading(participant, topic::kHeadingLoopback, inbox);
//   inbox.wait_until(deadline, [&] { return heading.available() > 0 || stop_requested(); });
//
// No lost wake-up: the predicate runs under the inbox's mutex and notify() takes it, so a
// sample queued after the predicate said "not yet" is notified after the wait began.
#include <chrono>
#include <condition_variable>
#include <mutex>

namespace ddmr::dds {

class Inbox {
 public:
  using Clock = std::chrono::steady_clock;

  // Wakes every waiter so that it re-evaluates its predicate.
  void notify() {
    { std::lock_guard<std::mutex> lock(mutex_); }
    cv_.notify_all();
  }

  // Returns ready() as last evaluated: true when it holds, false at the deadline.
  // `ready` must not call notify() (it runs under the inbox's mutex).
  template <class Predicate>
  bool wait_until(Clock::time_point deadline, Predicate ready) {
    std::unique_lock<std::mutex> lock(mutex_);
    return cv_.wait_until(lock, deadline, ready);
  }

  template <class Predicate>
  bool wait_for(Clock::duration timeout, Predicate ready) {
    return wait_until(Clock::now() + timeout, ready);
  }

 private:
  std::mutex mutex_;
  std::condition_variable cv_;
};

}  // namespace ddmr::dds
