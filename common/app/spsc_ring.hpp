#pragma once
// A single-producer single-consumer ring of fixed capacity, allocated once: how a
// real-time loop hands records to a writer thread without allocating, locking or
// waiting for the writer's I/O. The producer is the loop; if the ring is full (the
// writer fell behind by `capacity` items) push() waits for room and counts it, so that
// nothing is lost and the stall is reported.
#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <thread>
#include <vector>

namespace ddmr::app {

template <typename T>
class SpscRing {
 public:
  explicit SpscRing(std::size_t capacity) : slots_(capacity) {
    if (capacity == 0) throw std::invalid_argument("SpscRing: capacity must be > 0");
  }

  // Producer side.
  void push(const T& item) {
    const std::uint64_t tail = tail_.load(std::memory_order_relaxed);
    if (tail - head_.load(std::memory_order_acquire) == slots_.size()) {
      ++full_waits_;
      // A sleep, not a yield: a SCHED_FIFO producer's yield would not let a consumer on
      // the normal scheduler run on its CPU.
      while (tail - head_.load(std::memory_order_acquire) == slots_.size()) {
        std::this_thread::sleep_for(std::chrono::microseconds(100));
      }
    }
    slots_[tail % slots_.size()] = item;
    tail_.store(tail + 1, std::memory_order_release);
  }
  // How often push() found the ring full (producer side).
  std::uint64_t full_waits() const { return full_waits_; }

  // Consumer side: hands every item queued so far to `consume`, oldest first; returns how many.
  template <class F>
  std::size_t pop_all(F&& consume) {
    const std::uint64_t head = head_.load(std::memory_order_relaxed);
    const std::uint64_t tail = tail_.load(std::memory_order_acquire);
    for (std::uint64_t i = head; i < tail; ++i) {
      consume(slots_[i % slots_.size()]);
      head_.store(i + 1, std::memory_order_release);
    }
    return static_cast<std::size_t>(tail - head);
  }

  std::size_t capacity() const { return slots_.size(); }

 private:
  std::vector<T> slots_;
  std::atomic<std::uint64_t> head_{0};  // next to consume
  std::atomic<std::uint64_t> tail_{0};  // next to fill
  std::uint64_t full_waits_ = 0;
};

}  // namespace ddmr::app
