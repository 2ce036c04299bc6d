#pragma once
// How many endpoints of other participants a Writer or Reader is matched with. Fast DDS
// also matches a writer with a reader of its own participant (a node that reads back a
// topic it writes, e.g. the lockstep markers), and the DDS matched status counts that too;
// it proves nothing about a peer, so it is left out here. Fed by the endpoint's listener.
#include <cstddef>
#include <mutex>

#include <fastdds/rtps/common/Guid.h>
#include <fastdds/rtps/common/InstanceHandle.h>

namespace ddmr::dds::detail {

class PeerCount {
 public:
  explicit PeerCount(const eprosima::fastrtps::rtps::GuidPrefix_t& own) : own_(own) {}

  // From on_publication_matched / on_subscription_matched: `other` matched (change +1) or
  // unmatched (change -1).
  void on_matched(const eprosima::fastrtps::rtps::InstanceHandle_t& other, int change) {
    if (eprosima::fastrtps::rtps::iHandle2GUID(other).guidPrefix == own_) return;
    std::lock_guard<std::mutex> lock(mutex_);
    peers_ += change;
  }

  std::size_t count() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return peers_ > 0 ? static_cast<std::size_t>(peers_) : 0;
  }

 private:
  const eprosima::fastrtps::rtps::GuidPrefix_t own_;
  mutable std::mutex mutex_;
  long peers_ = 0;
};

}  // namespace ddmr::dds::detail
