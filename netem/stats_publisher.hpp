#pragma once
// The netem's link statistics, written to DDS by a thread of its own. Each served robot's
// core publishes its three links' statistics every second, and the robots of one run do
// so at the same instant: with 16 robots, 48 writes on the release path held back the
// next release by about 0.2 ms, once a second, which is a 1 % tail on 100 Hz links. The
// loop only queues each sample (app::BackgroundQueue); the thread writes them in order.
// It keeps the process's priority, as Fast DDS's own threads do (SCHED_FIFO where
// permitted), below the loop's boost. close() writes what is queued and ends the thread;
// the writers must outlive it.
#include <chrono>
#include <cstddef>
#include <cstdint>

#include "app/background_queue.hpp"
#include "dds/topics.hpp"
#include "dds/writer.hpp"

namespace ddmr::netem {

class StatsPublisher {
 public:
  using Writer = dds::Writer<::ddmr::LinkStatsPubSubType>;

  // `capacity` samples in flight at most (the loop waits, counted, beyond that).
  explicit StatsPublisher(std::size_t capacity = 4096)
      : queue_(capacity, [](const Item& item) { item.writer->write(item.sample); },  // refusals: Writer counts them
               app::BackgroundQueue<Item>::Priority::kProcess, std::chrono::milliseconds(10)) {}

  // From the one thread that serves the robots.
  void publish(Writer& writer, const ::ddmr::LinkStats& sample) { queue_.push(Item{&writer, sample}); }
  void close() { queue_.close(); }
  // How often the loop found the ring full and waited for the thread.
  std::uint64_t full_waits() const { return queue_.full_waits(); }

 private:
  struct Item {
    Writer* writer = nullptr;
    ::ddmr::LinkStats sample;
  };
  app::BackgroundQueue<Item> queue_;
};

}  // namespace ddmr::netem
