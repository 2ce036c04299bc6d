#pragma once
// Small pieces every node needs on top of the readers and writers: waiting for a state
// sample of our robot (link configuration, design, run start), and events that are
// both logged and published.
#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <chrono>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "app/node_app.hpp"
#include "core/nodes/messages.hpp"
#include "core/nodes/node_reports.hpp"
#include "dds/conversions.hpp"
#include "dds/inbox.hpp"
#include "dds/participant.hpp"
#include "dds/reader.hpp"
#include "dds/writer.hpp"

namespace ddmr::dds {

// A node's participant: domain id by dds::resolve_domain_id (flag, environment, scenario),
// profiles by resolve_profiles_path, a name that discovery tools show, and its robot's
// partition.
inline ParticipantOptions node_participant(const app::NodeOptions& options, const core::Scenario& scenario,
                                           const std::string& node) {
  ParticipantOptions po;
  po.domain_id = resolve_domain_id(options.domain_id, scenario.run.domain_id);
  po.profiles_file = resolve_profiles_path(options.dds_profiles);
  po.name = "ddmr-" + node + "-" + std::to_string(scenario.run.robot_id);
  po.partition = robot_partition(scenario.run.robot_id);  // a netem serving several robots names each one's
  po.infinite_lease = scenario.run.clock == core::ClockMode::kLockstep;  // see ParticipantOptions
  po.security = resolve_security(options.security_dir, options.security_level);
  // By clock: lockstep on shared memory (fastest); real time on UDP over loopback, because
  // a real-time run must ride out a peer killed and restarted, and Fast DDS 2.9's shared
  // memory transport does not (measured: a restarted netem got no state samples 2 runs in 4).
  const char* from_env = std::getenv("DDMR_DDS_PARTICIPANT");
  po.participant_profile = !options.dds_participant.empty()        ? options.dds_participant
                           : from_env != nullptr && *from_env != 0 ? std::string(from_env)
                           : scenario.run.clock == core::ClockMode::kLockstep ? profile::kParticipantDefault
                                                                              : profile::kParticipantUdpLoopback;
  return po;
}

// True once each endpoint (Writer or Reader) is matched with at least `n` peers; false at
// the timeout or when a stop is requested (checked every 10 ms).
template <class... Endpoints>
bool wait_for_peers(std::chrono::nanoseconds timeout, const std::atomic<bool>& stop, std::size_t n,
                    const Endpoints&... endpoints) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!stop.load()) {
    if (((endpoints.matched() >= n) && ...)) return true;
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

// The newest sample for `robot_id` on a state topic, waiting up to `timeout`; nullopt on
// timeout or stop. Samples naming another robot (none should, in our robot's partition)
// are skipped.
template <class PubSubType>
std::optional<typename PubSubType::type> wait_for_state(Reader<PubSubType>& reader, Inbox& inbox,
                                                        std::uint32_t robot_id, std::chrono::nanoseconds timeout,
                                                        const std::atomic<bool>& stop) {
  using Sample = typename PubSubType::type;
  std::optional<Sample> found;
  std::vector<Sample> batch;
  const auto deadline = Inbox::Clock::now() + timeout;
  while (!found && !stop.load()) {
    inbox.wait_until(deadline, [&] { return reader.available() > 0 || stop.load(); });
    reader.take(batch);
    for (const Sample& s : batch) {
      if (s.robot_id() == robot_id) found = s;
    }
    if (Inbox::Clock::now() >= deadline) break;
  }
  return found;
}

// The robot ids seen on a state topic in any robot's partition while it lives: who is out
// there, for when nobody answers for our robot. Short-lived on purpose (made before a wait
// for our robot's state, gone after it): while it lives, its reader is matched with every
// robot's writer of the topic, which the partitions otherwise keep apart.
template <class PubSubType>
class LookAround {
 public:
  LookAround(Participant& participant, const TopicSpec<PubSubType>& spec)
      : reader_(participant, every_robot_partition(), spec, inbox_) {}

  const std::set<std::uint32_t>& ids() {
    reader_.take(batch_);
    for (const auto& s : batch_) ids_.insert(s.robot_id());
    return ids_;
  }

 private:
  Inbox inbox_;
  Reader<PubSubType> reader_;
  std::vector<typename PubSubType::type> batch_;
  std::set<std::uint32_t> ids_;
};

// Why nobody answered for our robot: "no <what> for robot_id 7 within run.discovery_timeout
// (4 s); on domain 5 the <who> serves robot_id 1, 2" (or "... no <who> answered at all").
// Without `look` (secure mode, where a process may read its own robot's partition only)
// it says so instead of naming the robots served.
template <class PubSubType>
std::string unserved(const char* what, const char* who, std::uint32_t robot_id, std::uint32_t domain,
                     std::chrono::nanoseconds timeout, LookAround<PubSubType>* look) {
  std::string text = std::string("no ") + what + " for robot_id " + std::to_string(robot_id) +
                     " within run.discovery_timeout (" +
                     std::to_string(std::chrono::duration<double>(timeout).count()) + " s); ";
  if (look == nullptr) {
    return text + "no " + who + " answered on domain " + std::to_string(domain) +
           " (DDS-Security: only a peer whose credentials and permissions are valid for this robot can)";
  }
  const std::set<std::uint32_t>& others = look->ids();
  if (others.empty()) return text + "no " + who + " answered on domain " + std::to_string(domain) + " at all";
  text += "on domain " + std::to_string(domain) + " the " + who + " serves robot_id ";
  bool first = true;
  for (std::uint32_t id : others) {
    text += (first ? "" : ", ") + std::to_string(id);
    first = false;
  }
  return text + ", not " + std::to_string(robot_id);
}

// Our robot's newest sample on state topic `spec` (read by `reader`, in our partition),
// waiting up to `timeout`; nullopt if a stop was requested. At the timeout, throws a
// runtime_error saying which robot ids the <who> serves (unserved, LookAround; not in
// secure mode, whose permissions keep a process out of other robots' partitions).
template <class PubSubType>
std::optional<typename PubSubType::type> await_state(Participant& participant, const TopicSpec<PubSubType>& spec,
                                                     Reader<PubSubType>& reader, Inbox& inbox, std::uint32_t robot_id,
                                                     std::chrono::nanoseconds timeout, const char* what,
                                                     const char* who) {
  std::optional<LookAround<PubSubType>> look;
  if (!participant.secure()) look.emplace(participant, spec);
  auto found = wait_for_state(reader, inbox, robot_id, timeout, app::stop_flag());
  if (!found && !app::stop_requested()) {
    throw std::runtime_error(
        unserved(what, who, robot_id, participant.domain_id(), timeout, look ? &*look : nullptr));
  }
  return found;
}

// A node's last step before its writers are deleted: waits, with one deadline for all,
// until every matched reader acknowledged everything each writer wrote. Deleting a writer
// drops what it still holds: samples in flight or waiting for a repair (measured: a robot
// that did not wait lost its last 78 heading samples to the netem, whose lockstep run then
// stalled). Prints one warning per writer that could not deliver everything (samples
// refused by DDS, or not acknowledged in time) and returns false if there was one.
template <class... Writers>
bool flush_writers(const char* node, std::chrono::steady_clock::time_point deadline, Writers&... writers) {
  bool all = true;
  const auto flush = [&](auto& w) {
    const auto left = std::max(std::chrono::nanoseconds(0), deadline - std::chrono::steady_clock::now());
    if (!w.wait_for_acknowledgments(left)) {
      spdlog::warn("{}: {}: not every reader acknowledged the last samples within run.discovery_timeout; "
                   "a reader may miss them", node, w.topic_name());
      all = false;
    }
    if (w.refused() > 0) {
      spdlog::warn("{}: {}: DDS refused {} samples (history full)", node, w.topic_name(), w.refused());
      all = false;
    }
  };
  (flush(writers), ...);
  return all;
}
// The same, with the deadline `timeout` from now.
template <class... Writers>
bool flush_writers(const char* node, std::chrono::nanoseconds timeout, Writers&... writers) {
  return flush_writers(node, std::chrono::steady_clock::now() + timeout, writers...);
}

// Logs a node's event with spdlog and publishes it on ddmr/events.
inline void publish_event(Writer<EventPubSubType>& writer, std::uint32_t robot_id, const char* source,
                          const core::Event& e) {
  switch (e.severity) {
    case core::Severity::kInfo:
      spdlog::info("{}: {}", e.kind, e.message);
      break;
    case core::Severity::kWarning:
      spdlog::warn("{}: {}", e.kind, e.message);
      break;
    case core::Severity::kError:
      spdlog::error("{}: {}", e.kind, e.message);
      break;
  }
  writer.write(to_wire(robot_id, source, e));
}

// Samples from a writer other than the one in use on a command or heading stream
// (Reader::unexpected_samples) are reported as an event: the first, then every 1000th.
template <class PubSubType>
void report_unexpected_writers(Reader<PubSubType>& reader, Writer<EventPubSubType>& events, std::uint32_t robot_id,
                               core::TimeNs t, const char* source) {
  const std::optional<std::uint64_t> n = reader.unexpected_to_report();
  if (!n) return;
  publish_event(events, robot_id, source,
                core::Event{t, core::Severity::kError, "unexpected_writer",
                            reader.topic_name() + ": " + std::to_string(*n) +
                                " samples so far from a writer other than the one in use (" +
                                std::to_string(reader.unexpected_writers()) + " such writer(s) matched now); " +
                                (reader.refuses_unexpected()
                                     ? "refused"
                                     : "used, since plain DDS cannot tell who wrote them (--security refuses them)")});
}

// What the transport knows of a one-writer stream, for the node's summary.
template <class PubSubType>
core::UnexpectedWriters unexpected_writers(const Reader<PubSubType>& reader) {
  return core::UnexpectedWriters{reader.unexpected_samples(), reader.refuses_unexpected()};
}

// Takes what `reader` holds into `batch` and hands each sample, converted to the core's
// message (from_wire), to `to_core`.
template <class PubSubType, class F>
void feed(Reader<PubSubType>& reader, std::vector<typename PubSubType::type>& batch, F&& to_core) {
  reader.take(batch);
  for (const auto& w : batch) to_core(from_wire(w));
}

}  // namespace ddmr::dds
