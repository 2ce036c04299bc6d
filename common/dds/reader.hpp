#pragma once
// A typed DataReader on one topic, with the topic's QoS profile. The middleware's thread
// takes every valid sample as it arrives (on_data_available) into a queue and notifies
// the Inbox; the node's loop swaps the queue out with take():
//
//   Reader<CommandPubSubType> commands(participant, topic::kCommandDownlink, inbox);
//   std::vector<ddmr::Command> batch;
//   inbox.wait_until(deadline, [&] { return commands.available() > 0; });
//   commands.take(batch);
#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <fastdds/dds/core/status/SubscriptionMatchedStatus.hpp>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>

#include "core/safety/single_writer.hpp"
#include "dds/inbox.hpp"
#include "dds/participant.hpp"
#include "dds/peer_count.hpp"
#include "dds/wait.hpp"

namespace ddmr::dds {

template <class PubSubType>
class Reader {
 public:
  using Sample = typename PubSubType::type;

  // In the participant's default partition (a node's: its robot's).
  Reader(Participant& participant, const TopicSpec<PubSubType>& spec, Inbox& inbox,
         std::optional<std::chrono::nanoseconds> deadline = std::nullopt)
      : Reader(participant, participant.default_partition(), spec, inbox, deadline) {}

  // In `partition`. Throws DdsError if the profile is missing or the reader cannot be
  // created. Samples may arrive (and `inbox` be notified) before the constructor returns:
  // transient-local history is delivered on matching. `deadline`: the DDS deadline this
  // reader requests (a writer must offer one at least as short; the stream profile offers 10 ms).
  Reader(Participant& participant, const std::string& partition, const TopicSpec<PubSubType>& spec, Inbox& inbox,
         std::optional<std::chrono::nanoseconds> deadline = std::nullopt)
      : participant_(participant),
        topic_name_(participant.topic_name(spec)),
        peers_(participant.native().guid().guidPrefix),
        listener_(*this),
        inbox_(inbox),
        refuse_unexpected_(participant.secure()) {
    namespace fdds = eprosima::fastdds::dds;
    using eprosima::fastrtps::types::ReturnCode_t;
    fdds::Subscriber& sub = participant.subscriber(partition);
    subscriber_ = &sub;
    fdds::DataReaderQos qos;
    if (sub.get_datareader_qos_from_profile(spec.profile, qos) != ReturnCode_t::RETCODE_OK)
      throw DdsError("DDS: data_reader profile '" + std::string(spec.profile) + "' not found (topic " + topic_name_ +
                     ")");
    if (deadline) {
      const auto s = std::chrono::duration_cast<std::chrono::seconds>(*deadline);
      qos.deadline().period = eprosima::fastrtps::Duration_t(static_cast<std::int32_t>(s.count()),
                                                             static_cast<std::uint32_t>((*deadline - s).count()));
    }
    if (spec.one_writer) gate_.emplace();
    reader_ = sub.create_datareader(&participant.topic(spec), qos, &listener_);
    if (reader_ == nullptr)
      throw DdsError("DDS: create_datareader on topic " + topic_name_ + " with profile '" + spec.profile + "' failed" +
                     (participant.secure() ? " (DDS-Security: do this participant's permissions grant it in partition '" +
                                                 partition + "'?)"
                                           : ""));
    participant_.attach();
  }

  // Deleting the DataReader waits for a running callback, so the listener is unused after.
  ~Reader() {
    subscriber_->delete_datareader(reader_);
    participant_.detach();
  }
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  // Everything received since the last take(), in arrival order, into `out` (its previous
  // content is discarded). Returns how many.
  std::size_t take(std::vector<Sample>& out) {
    out.clear();
    std::lock_guard<std::mutex> lock(mutex_);
    queue_.swap(out);
    return out.size();
  }

  // Samples waiting to be taken.
  std::size_t available() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return queue_.size();
  }

  // Valid samples received since construction.
  std::uint64_t received() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return received_;
  }

  // What DDS itself reports about the writers (a second opinion next to the stamps):
  // deadlines missed (per instance, cumulative) and writers that lost their liveliness
  // (e.g. their process was killed), cumulative.
  std::uint64_t deadlines_missed() const { return deadlines_missed_.load(); }
  // Samples DDS reported lost for good (cumulative; 0 on a healthy reliable stream).
  std::uint64_t samples_lost() const { return samples_lost_.load(); }
  std::uint64_t liveliness_lost() const { return liveliness_lost_.load(); }

  // Writers of other participants currently matched with this reader (peer_count.hpp).
  std::size_t matched() const { return peers_.count(); }

  // True once at least n writers of other participants are matched; false at the timeout.
  bool wait_for_matched(std::size_t n, std::chrono::nanoseconds timeout) const {
    return detail::poll_until(timeout, [&] { return matched() >= n; });
  }

  // On a one-writer stream (TopicSpec::one_writer): samples that came from a writer other
  // than the one in use, and such writers still matched (core::SingleWriterGate). They
  // are refused with DDS-Security on and passed on (but counted) without it.
  std::uint64_t unexpected_samples() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return gate_ ? gate_->unexpected_samples() : 0;
  }
  std::size_t unexpected_writers() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return gate_ ? gate_->unexpected_writers() : 0;
  }
  bool refuses_unexpected() const { return refuse_unexpected_; }
  // The unexpected-sample count when it is news worth an event (the first one, then every
  // 1000th), else nullopt: a flood of them does not flood the log.
  std::optional<std::uint64_t> unexpected_to_report() {
    const std::uint64_t n = unexpected_samples();
    if (n == reported_unexpected_) return std::nullopt;
    const bool news = reported_unexpected_ == 0 || n / 1000 > reported_unexpected_ / 1000;
    if (!news) return std::nullopt;
    reported_unexpected_ = n;
    return n;
  }

  const std::string& topic_name() const { return topic_name_; }
  eprosima::fastdds::dds::DataReader& native() { return *reader_; }

 private:
  class Listener : public eprosima::fastdds::dds::DataReaderListener {
   public:
    explicit Listener(Reader& owner) : owner_(owner) {}
    void on_data_available(eprosima::fastdds::dds::DataReader* reader) override { owner_.drain(*reader); }
    void on_subscription_matched(eprosima::fastdds::dds::DataReader*,
                                 const eprosima::fastdds::dds::SubscriptionMatchedStatus& s) override {
      owner_.peers_.on_matched(s.last_publication_handle, s.current_count_change);
      if (s.current_count_change < 0) owner_.writer_gone(s.last_publication_handle);
    }
    // Reliable samples the writer could no longer repair (it removed them): a real loss.
    void on_sample_lost(eprosima::fastdds::dds::DataReader*, const eprosima::fastdds::dds::SampleLostStatus& s) override {
      owner_.samples_lost_.store(static_cast<std::uint64_t>(s.total_count));
      owner_.inbox_.notify();
    }
    void on_requested_deadline_missed(eprosima::fastdds::dds::DataReader*,
                                      const eprosima::fastdds::dds::RequestedDeadlineMissedStatus& s) override {
      owner_.deadlines_missed_.store(static_cast<std::uint64_t>(s.total_count));
      owner_.inbox_.notify();
    }
    void on_liveliness_changed(eprosima::fastdds::dds::DataReader*,
                               const eprosima::fastdds::dds::LivelinessChangedStatus& s) override {
      // A writer that stops asserting goes not-alive; one whose participant's lease ran out
      // (process killed) is removed: either way it is lost.
      if (s.not_alive_count_change > 0) owner_.liveliness_lost_ += static_cast<std::uint64_t>(s.not_alive_count_change);
      if (s.alive_count_change < 0 && s.not_alive_count_change <= 0) {
        owner_.liveliness_lost_ += static_cast<std::uint64_t>(-s.alive_count_change);
      }
      owner_.inbox_.notify();
    }

   private:
    Reader& owner_;
  };

  void writer_gone(const eprosima::fastrtps::rtps::InstanceHandle_t& writer) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (gate_) gate_->on_writer_gone(eprosima::fastrtps::rtps::iHandle2GUID(writer));
  }

  // Whether a sample of `writer` goes to the node (the one-writer rule; mutex_ held).
  bool admit_writer(const eprosima::fastrtps::rtps::InstanceHandle_t& writer) {
    if (!gate_) return true;
    const auto verdict = gate_->on_sample(eprosima::fastrtps::rtps::iHandle2GUID(writer));
    return verdict == core::SingleWriterGate<eprosima::fastrtps::rtps::GUID_t>::Verdict::kExpected ||
           !refuse_unexpected_;
  }

  // On the middleware's thread: take every sample (skipping dispose/unregister notices).
  void drain(eprosima::fastdds::dds::DataReader& reader) {
    std::vector<Sample> batch;
    Sample sample;
    eprosima::fastdds::dds::SampleInfo info;
    while (reader.take_next_sample(&sample, &info) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      std::lock_guard<std::mutex> lock(mutex_);
      if (admit_writer(info.publication_handle)) batch.push_back(sample);
    }
    if (batch.empty()) return;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      received_ += batch.size();
      if (queue_.empty()) {
        queue_.swap(batch);
      } else {
        for (Sample& s : batch) queue_.push_back(std::move(s));
      }
    }
    inbox_.notify();
  }

  Participant& participant_;
  std::string topic_name_;
  detail::PeerCount peers_;
  Listener listener_;
  Inbox& inbox_;
  mutable std::mutex mutex_;
  std::vector<Sample> queue_;
  std::uint64_t received_ = 0;
  std::atomic<std::uint64_t> deadlines_missed_{0}, liveliness_lost_{0}, samples_lost_{0};
  const bool refuse_unexpected_;
  std::optional<core::SingleWriterGate<eprosima::fastrtps::rtps::GUID_t>> gate_;  // guarded by mutex_
  std::uint64_t reported_unexpected_ = 0;  // the node's thread only
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  eprosima::fastdds::dds::DataReader* reader_ = nullptr;
};

}  // namespace ddmr::dds
