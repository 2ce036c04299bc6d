#pragma once
// A typed DataWriter on one topic, with the topic's QoS profile.
//
//   Writer<HeadingSamplePubSubType> heading(participant, topic::kHeadingRaw);
//   heading.wait_for_matched(1, 10s);
//   heading.write(sample);
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <string>

#include <fastdds/dds/core/status/PublicationMatchedStatus.hpp>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>

#include "dds/participant.hpp"
#include "dds/peer_count.hpp"
#include "dds/wait.hpp"

namespace ddmr::dds {

template <class PubSubType>
class Writer {
 public:
  using Sample = typename PubSubType::type;

  // In the participant's default partition (a node's: its robot's).
  Writer(Participant& participant, const TopicSpec<PubSubType>& spec)
      : Writer(participant, participant.default_partition(), spec) {}

  // In `partition`. Throws DdsError if the profile is missing or the writer cannot be created.
  Writer(Participant& participant, const std::string& partition, const TopicSpec<PubSubType>& spec)
      : participant_(participant),
        topic_name_(participant.topic_name(spec)),
        peers_(participant.native().guid().guidPrefix),
        listener_(peers_) {
    namespace fdds = eprosima::fastdds::dds;
    using eprosima::fastrtps::types::ReturnCode_t;
    fdds::Publisher& pub = participant.publisher(partition);
    fdds::DataWriterQos qos;
    if (pub.get_datawriter_qos_from_profile(spec.profile, qos) != ReturnCode_t::RETCODE_OK)
      throw DdsError("DDS: data_writer profile '" + std::string(spec.profile) + "' not found (topic " + topic_name_ +
                     ")");
    publisher_ = &pub;
    writer_ = pub.create_datawriter(&participant.topic(spec), qos, &listener_);
    if (writer_ == nullptr)
      throw DdsError("DDS: create_datawriter on topic " + topic_name_ + " with profile '" + spec.profile + "' failed" +
                     (participant.secure() ? " (DDS-Security: do this participant's permissions grant it in partition '" +
                                                 partition + "'?)"
                                           : ""));
    participant_.attach();
  }

  // Deletes the writer once every reader acknowledged what it holds (the nodes wait for
  // that first: flush_writers); otherwise abandons it (Participant::abandon_writer).
  ~Writer() {
    if (wait_for_acknowledgments(std::chrono::milliseconds(200))) {
      publisher_->delete_datawriter(writer_);  // waits for a running callback: the listener is unused after
    } else {
      participant_.abandon_writer(topic_name_);
    }
    participant_.detach();
  }
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  // False if the middleware refused the sample (e.g. a keep-all history still full after
  // the profile's max_blocking_time); refused() counts them, and flush_writers()
  // (node_support.hpp) reports them at the end. Never throws.
  bool write(const Sample& sample) {
    // DataWriter::write takes a non-const void*; it only serializes the sample. This
    // overload returns bool (the one with an instance handle returns ReturnCode_t, and
    // comparing this bool with RETCODE_OK would compile and invert the result).
    const bool ok = writer_->write(const_cast<Sample*>(&sample));
    if (!ok) ++refused_;
    return ok;
  }

  // Samples the middleware refused so far.
  std::uint64_t refused() const { return refused_; }

  // Readers of other participants currently matched with this writer (peer_count.hpp).
  std::size_t matched() const { return peers_.count(); }

  // True once at least n readers of other participants are matched; false at the timeout.
  bool wait_for_matched(std::size_t n, std::chrono::nanoseconds timeout) const {
    return detail::poll_until(timeout, [&] { return matched() >= n; });
  }

  // True once every matched reliable reader acknowledged everything written (use before
  // teardown, so that the last samples are not lost with the writer); false at the timeout.
  bool wait_for_acknowledgments(std::chrono::nanoseconds timeout) {
    const auto ns = timeout.count() > 0 ? timeout.count() : 0;
    const eprosima::fastrtps::Duration_t max_wait(static_cast<std::int32_t>(ns / 1'000'000'000),
                                                  static_cast<std::uint32_t>(ns % 1'000'000'000));
    return writer_->wait_for_acknowledgments(max_wait) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK;
  }

  const std::string& topic_name() const { return topic_name_; }
  eprosima::fastdds::dds::DataWriter& native() { return *writer_; }

 private:
  class Listener : public eprosima::fastdds::dds::DataWriterListener {
   public:
    explicit Listener(detail::PeerCount& peers) : peers_(peers) {}
    void on_publication_matched(eprosima::fastdds::dds::DataWriter*,
                                const eprosima::fastdds::dds::PublicationMatchedStatus& s) override {
      peers_.on_matched(s.last_subscription_handle, s.current_count_change);
    }

   private:
    detail::PeerCount& peers_;
  };

  Participant& participant_;
  std::string topic_name_;
  detail::PeerCount peers_;
  Listener listener_;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::DataWriter* writer_ = nullptr;
  std::uint64_t refused_ = 0;
};

}  // namespace ddmr::dds
