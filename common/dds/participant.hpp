#pragma once
// One DDS participant per process, with a publisher and a subscriber per DDS partition.
// Built in a fixed order, each step checked, an error naming the step:
//   factory -> load profiles -> participant -> register types -> publisher/subscriber
//   -> check endpoint profiles
// Each robot's traffic has its own partition (robot_partition): a robot's endpoints match
// only its own netem and operator endpoints, so one robot leaving touches no writer or
// reader that serves another (in Fast DDS 2.9.1 a reader's removal can deadlock with the
// writer's sending thread: deploy/dds/profiles.xml, telemetry).
// Teardown: delete_contained_entities, then the participant. Writers and Readers hold a
// reference to it: declare the Participant before them, so that it outlives them.
#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "dds/config.hpp"
#include "dds/security.hpp"
#include "dds/topics.hpp"

namespace eprosima::fastdds::dds {
class DomainParticipant;
class Publisher;
class Subscriber;
class Topic;
}  // namespace eprosima::fastdds::dds

namespace ddmr::dds {

struct ParticipantOptions {
  std::uint32_t domain_id = 0;                                // resolve_domain_id()
  std::string profiles_file = default_profiles_path();        // resolve_profiles_path()
  std::string participant_profile = profile::kParticipantDefault;
  std::string name = "ddmr";                                  // shown by discovery tools
  std::string topic_suffix;                                   // appended to every topic name (test isolation)
  std::string partition;  // of the endpoints that name none; "" is DDS's default partition
  // Announce an infinite lease instead of the profile's (2 s), so that no peer ever runs
  // a lease check on this participant. Fast DDS 2.9.1 aborts a process when its lease
  // check of a peer runs while that peer's orderly leave is processed on another thread:
  // the check finds the peer's proxy cleared (assertion in
  // PDP::check_remote_participant_liveliness; seen in CI, in the netem serving four robots
  // in lockstep as one robot left). Lockstep turns the lease off: a lost peer stops a
  // lockstep run anyway, and the others report the stall. Real time keeps it: there a
  // killed peer must be dropped within 2 s, or its readers hold back our writers.
  bool infinite_lease = false;
  // DDS-Security (security.hpp): off when security.dir is empty. With it, the credentials
  // are checked before any DDS entity is made (core::ConfigError naming the file).
  SecurityOptions security;
};

// The partition of one robot's traffic: "ddmr/robot/<robot_id>".
std::string robot_partition(std::uint32_t robot_id);
// A pattern matching every robot's partition (for looking around the domain).
std::string every_robot_partition();

class Participant {
 public:
  explicit Participant(const ParticipantOptions& options);  // throws DdsError
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  std::uint32_t domain_id() const { return options_.domain_id; }
  const ParticipantOptions& options() const { return options_; }

  // The name a topic has on the wire: its name followed by the suffix.
  template <class PubSubType>
  std::string topic_name(const TopicSpec<PubSubType>& spec) const {
    return spec.name + options_.topic_suffix;
  }

  // For Writer and Reader: the topic, created on first use (throws DdsError).
  template <class PubSubType>
  eprosima::fastdds::dds::Topic& topic(const TopicSpec<PubSubType>& spec) {
    return topic(topic_name(spec), PubSubType().getName());
  }
  // The publisher and subscriber of a partition, created on first use (throws DdsError).
  eprosima::fastdds::dds::Publisher& publisher(const std::string& partition);
  eprosima::fastdds::dds::Subscriber& subscriber(const std::string& partition);
  const std::string& default_partition() const { return options_.partition; }
  eprosima::fastdds::dds::DomainParticipant& native() { return *participant_; }

  // Writers and Readers count themselves in and out (checked at teardown).
  void attach() { ++endpoints_; }
  void detach() { --endpoints_; }

  // Fast DDS 2.9.1 can hang for ever deleting a writer that a reader has not acknowledged
  // everything from: the writer's heartbeat walks the history while the deletion frees it
  // (it spins in StatefulWriter::add_gaps_for_holes_in_history_, seen with gdb). Such a
  // writer is left undeleted, and then so is its participant; the process must end
  // through end_process(), which skips the library's own teardown.
  void abandon_writer(const std::string& topic_name);

  bool secure() const { return options_.security.enabled(); }

 private:
  eprosima::fastdds::dds::Topic& topic(const std::string& name, const std::string& type_name);
  void teardown() noexcept;

  ParticipantOptions options_;
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  std::mutex entities_mutex_;  // guards the three maps
  std::map<std::string, eprosima::fastdds::dds::Publisher*> publishers_;    // by partition
  std::map<std::string, eprosima::fastdds::dds::Subscriber*> subscribers_;  // by partition
  std::map<std::string, eprosima::fastdds::dds::Topic*> topics_;
  std::atomic<int> endpoints_{0};
  bool abandoned_ = false;
  std::atomic<std::uint64_t> refused_participants_{0};  // so that only the first is logged
  class Listener;
  std::unique_ptr<Listener> listener_;  // outlives participant_ (deleted after it)
};

// The last call of a node's main(): returns `exit_code`, or, if a writer was abandoned
// (Participant::abandon_writer), flushes the output streams and ends the process at once
// with it, before Fast DDS's static teardown can reach that writer.
int end_process(int exit_code);

}  // namespace ddmr::dds
