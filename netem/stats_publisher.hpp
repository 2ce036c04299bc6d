#pragma once
// The netem's link statistics, written to DDS by a thread of its own. Each served robot's
// core publishes its three links' statistics every second, and the robots of one run do
// so at the same instant: with 16 robots, 48 writes on the release path held back the
// next release by about 0.2 ms, once a second, which is a 1 % tail on 100 Hz links. The
// loop only copies each sample into a preallocated ring (app::SpscRing); the thread writes
// them in order. It keeps the process's priority, as Fast DDS's own threads do (SCHED_FIFO
// where permitted), below the loop's boost. close() writes what is queued and ends the
// thread; the writers must outlive it.
#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <thread>

#include "app/spsc_ring.hpp"
#include "dds/topics.hpp"
#include "dds/writer.hpp"

namespace ddmr::netem {

class StatsPublisher {
 public:
  using Writer = dds::Writer<::ddmr::LinkStatsPubSubType>;

  // `capacity` samples in flight at most (the loop waits, counted, beyond that).
  explicit StatsPublisher(std::size_t capacity = 4096) : ring_(capacity), thread_([this] { write_queued(); }) {}
  ~StatsPublisher() { close(); }
  StatsPublisher(const StatsPublisher&) = delete;
  StatsPublisher& operator=(const StatsPublisher&) = delete;

  // From the one thread that serves the robots.
  void publish(Writer& writer, const ::ddmr::LinkStats& sample) { ring_.push(Item{&writer, sample}); }

  void close() {
    if (!thread_.joinable()) return;
    done_.store(true, std::memory_order_release);
    thread_.join();
  }
  // How often the loop found the ring full and waited for the thread.
  std::uint64_t full_waits() const { return ring_.full_waits(); }

 private:
  struct Item {
    Writer* writer = nullptr;
    ::ddmr::LinkStats sample;
  };

  void write_queued() {
    const auto write = [](const Item& item) { item.writer->write(item.sample); };  // refusals: Writer counts them
    while (!done_.load(std::memory_order_acquire)) {
      if (ring_.pop_all(write) == 0) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    ring_.pop_all(write);  // what came before close()
  }

  app::SpscRing<Item> ring_;
  std::atomic<bool> done_{false};
  std::thread thread_;  // last: started once the rest is made
};

}  // namespace ddmr::netem
