// The DDS layer in one process: two participants on a domain of their own (from the PID,
// plus a topic suffix), so parallel test runs do not see each other. Fast DDS's
// intra-process shortcut is switched off, so that samples take the transports (SHM, UDP)
// as they do between the robot, netem and operator processes.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <cstdint>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <gtest/gtest.h>

#include "core/config/scenario_yaml.hpp"
#include "core/base/config_error.hpp"
#include "dds/config.hpp"
#include "dds/inbox.hpp"
#include "dds/node_support.hpp"
#include "dds/participant.hpp"
#include "dds/reader.hpp"
#include "dds/topics.hpp"
#include "dds/wait.hpp"
#include "dds/writer.hpp"
#include "stats_publisher.hpp"
#include "through_transports.hpp"

namespace {

using namespace std::chrono_literals;
using ddmr::dds::Inbox;
using ddmr::dds::Participant;
using ddmr::dds::ParticipantOptions;
using ddmr::dds::Reader;
using ddmr::dds::Writer;
namespace topic = ddmr::dds::topic;

void deliver_through_transports() {
  ASSERT_TRUE(ddmr::dds::testing::deliver_through_transports()) << "could not switch intra-process delivery off";
}

ParticipantOptions test_options(const std::string& name) {
  deliver_through_transports();
  ParticipantOptions o;
  o.domain_id = static_cast<std::uint32_t>(100 + getpid() % 100);
  o.profiles_file = DDMR_SOURCE_DIR "/deploy/dds/profiles.xml";
  o.name = name;
  o.topic_suffix = "_test" + std::to_string(getpid());
  return o;
}

// A writer and a reader of one topic, each on a participant of its own, matched; then
// every sample the writer sent, once the reader has them all (or fewer after 10 s).
template <class PubSubType>
struct MatchedPair {
  using Sample = typename PubSubType::type;
  MatchedPair(const ddmr::dds::TopicSpec<PubSubType>& topic, const char* from, const char* to)
      : sender(test_options(from)), receiver(test_options(to)), writer(sender, topic), reader(receiver, topic, inbox) {}
  bool matched() { return writer.wait_for_matched(1, 10s) && reader.wait_for_matched(1, 10s); }
  std::vector<Sample> all_received(std::uint64_t count) {
    EXPECT_TRUE(writer.wait_for_acknowledgments(10s));
    inbox.wait_for(10s, [&] { return reader.received() >= count; });
    std::vector<Sample> got;
    reader.take(got);
    return got;
  }

  Participant sender, receiver;
  Inbox inbox;
  Writer<PubSubType> writer;
  Reader<PubSubType> reader;
};

class StreamOverProfile : public ::testing::TestWithParam<const char*> {};

TEST_P(StreamOverProfile, delivers_1000_samples_at_2khz_in_order_without_loss) {
  ParticipantOptions sender_options = test_options("sender");
  sender_options.participant_profile = GetParam();
  ParticipantOptions receiver_options = test_options("receiver");
  receiver_options.participant_profile = GetParam();
  Participant sender(sender_options);
  Participant receiver(receiver_options);
  Inbox inbox;
  Writer<ddmr::HeadingSamplePubSubType> writer(sender, topic::kHeadingRaw);
  Reader<ddmr::HeadingSamplePubSubType> reader(receiver, topic::kHeadingRaw, inbox);
  ASSERT_TRUE(writer.wait_for_matched(1, 10s));
  ASSERT_TRUE(reader.wait_for_matched(1, 10s));

  constexpr std::uint64_t kCount = 1000;
  const auto period = 500us;  // 2 kHz
  auto next = std::chrono::steady_clock::now();
  for (std::uint64_t seq = 1; seq <= kCount; ++seq) {
    ddmr::HeadingSample s;
    s.robot_id(7);
    s.seq(seq);
    s.stamp_ns(static_cast<long long>(seq) * 500'000);
    s.phi(0.001 * static_cast<double>(seq));
    s.phi_rate(-1.0);
    ASSERT_TRUE(writer.write(s)) << "seq " << seq;
    next += period;
    std::this_thread::sleep_until(next);
  }

  std::vector<ddmr::HeadingSample> got;
  std::vector<ddmr::HeadingSample> batch;
  const auto deadline = std::chrono::steady_clock::now() + 20s;
  while (got.size() < kCount &&
         inbox.wait_until(deadline, [&] { return reader.available() > 0; })) {
    reader.take(batch);
    got.insert(got.end(), batch.begin(), batch.end());
  }
  ASSERT_EQ(got.size(), kCount);
  for (std::uint64_t i = 0; i < kCount; ++i) {
    ASSERT_EQ(got[i].seq(), i + 1) << "out of order or lost at index " << i;
    EXPECT_EQ(got[i].robot_id(), 7u);
    EXPECT_EQ(got[i].stamp_ns(), static_cast<long long>(i + 1) * 500'000);
    EXPECT_DOUBLE_EQ(got[i].phi(), 0.001 * static_cast<double>(i + 1));
  }
  EXPECT_EQ(reader.received(), kCount);
  EXPECT_TRUE(writer.wait_for_acknowledgments(5s));
}

INSTANTIATE_TEST_SUITE_P(DdsLayer, StreamOverProfile,
                         ::testing::Values(ddmr::dds::profile::kParticipantDefault,
                                           ddmr::dds::profile::kParticipantUdpLoopback),
                         [](const ::testing::TestParamInfo<const char*>& param) {
                           const std::string profile = param.param;  // "ddmr_udp_loopback" -> "udp_loopback"
                           return profile.rfind("ddmr_", 0) == 0 ? profile.substr(5) : profile;
                         });

// The netem's statistics go out from a thread of their own (netem/stats_publisher.hpp):
// every sample the loop queued reaches the reader, in order, those queued just before
// close() too, and a queue smaller than the burst loses nothing (the loop waits).
TEST(StatsPublisher, writes_every_queued_sample_in_order_by_close) {
  MatchedPair<ddmr::LinkStatsPubSubType> stats(topic::kNetemStats, "netem", "operator");
  ASSERT_TRUE(stats.matched());

  constexpr std::uint64_t kCount = 300;
  ddmr::netem::StatsPublisher publisher(64);
  for (std::uint64_t i = 1; i <= kCount; ++i) {
    ddmr::LinkStats s;
    s.robot_id(3);
    s.link(1);  // one instance, so that the reader's order is the write order
    s.stamp_ns(static_cast<long long>(i));
    s.received(i);
    publisher.publish(stats.writer, s);
  }
  publisher.close();
  EXPECT_EQ(stats.writer.refused(), 0u);
  const std::vector<ddmr::LinkStats> got = stats.all_received(kCount);
  ASSERT_EQ(got.size(), kCount);
  for (std::uint64_t i = 0; i < kCount; ++i) {
    ASSERT_EQ(got[i].stamp_ns(), static_cast<long long>(i + 1)) << "out of order or lost at index " << i;
    EXPECT_EQ(got[i].received(), i + 1);
  }
}

TEST(DdsLayer, state_topic_reaches_a_reader_that_joins_after_the_write) {
  Participant netem(test_options("netem"));
  Writer<ddmr::LinkConfigPubSubType> writer(netem, topic::kLinkConfig);
  // Two robots (two instances); robot 1's configuration changes once: keep-last 1 per
  // instance means a late joiner gets robot 1's newest and robot 2's only sample.
  for (auto [robot, version] : {std::pair{1u, 1u}, std::pair{2u, 1u}, std::pair{1u, 2u}}) {
    ddmr::LinkConfig c;
    c.robot_id(robot);
    c.tau_up_ns(300'000'000);
    c.tau_down_ns(100'000'000 * version);
    c.impairment_up("constant");
    c.config_version(version);
    ASSERT_TRUE(writer.write(c));
  }

  Participant robot(test_options("robot"));  // joins late: no reader existed at the writes
  Inbox inbox;
  Reader<ddmr::LinkConfigPubSubType> reader(robot, topic::kLinkConfig, inbox);
  ASSERT_TRUE(inbox.wait_for(10s, [&] { return reader.available() >= 2; }));
  std::this_thread::sleep_for(100ms);  // nothing else may follow
  std::vector<ddmr::LinkConfig> got;
  ASSERT_EQ(reader.take(got), 2u);
  std::uint32_t seen = 0;
  for (const ddmr::LinkConfig& c : got) {
    seen |= 1u << c.robot_id();
    if (c.robot_id() == 1) {
      EXPECT_EQ(c.config_version(), 2u);
      EXPECT_EQ(c.tau_down_ns(), 200'000'000);
    } else {
      EXPECT_EQ(c.config_version(), 1u);
    }
    EXPECT_EQ(c.impairment_up(), "constant");
  }
  EXPECT_EQ(seen, (1u << 1) | (1u << 2));
}

TEST(DdsLayer, telemetry_topic_delivers_every_sample_of_a_burst) {
  MatchedPair<ddmr::RobotTelemetryPubSubType> telemetry(topic::kRobotTelemetry, "robot", "recorder");
  ASSERT_TRUE(telemetry.matched());

  // Batches of the IDL's largest size (16 rows), written back to back, no pacing.
  constexpr int kCount = 2000, kRows = 16;
  for (int i = 0; i < kCount; ++i) {
    ddmr::RobotTelemetry t;
    t.robot_id(1);
    for (int k = 0; k < kRows; ++k) {
      ddmr::RobotStateRow row;
      row.stamp_ns(i * kRows + k + 1);
      row.mode(1);
      t.rows().push_back(row);
    }
    ASSERT_TRUE(telemetry.writer.write(t));
  }
  const std::vector<ddmr::RobotTelemetry> got = telemetry.all_received(kCount);
  ASSERT_EQ(got.size(), static_cast<std::size_t>(kCount));
  std::int64_t next = 1;
  for (const auto& batch : got) {
    ASSERT_EQ(batch.rows().size(), static_cast<std::size_t>(kRows));
    for (const auto& row : batch.rows()) ASSERT_EQ(row.stamp_ns(), next++);
  }
}

TEST(DdsLayer, profiles_set_the_documented_qos) {
  namespace fdds = eprosima::fastdds::dds;
  Participant p(test_options("qos"));
  Inbox inbox;
  Writer<ddmr::CommandPubSubType> stream_w(p, topic::kCommandRaw);
  Reader<ddmr::CommandPubSubType> stream_r(p, topic::kCommandRaw, inbox);
  Writer<ddmr::DesignParametersPubSubType> state_w(p, topic::kDesign);
  Reader<ddmr::DesignParametersPubSubType> state_r(p, topic::kDesign, inbox);
  Writer<ddmr::EventPubSubType> telemetry_w(p, topic::kEvents);

  const fdds::DataWriterQos sw = stream_w.native().get_qos();
  EXPECT_EQ(sw.reliability().kind, fdds::RELIABLE_RELIABILITY_QOS);
  EXPECT_EQ(sw.durability().kind, fdds::VOLATILE_DURABILITY_QOS);
  EXPECT_EQ(sw.history().kind, fdds::KEEP_ALL_HISTORY_QOS);
  EXPECT_EQ(sw.resource_limits().max_samples_per_instance, 5000);
  EXPECT_EQ(sw.publish_mode().kind, fdds::SYNCHRONOUS_PUBLISH_MODE);
  EXPECT_EQ(sw.data_sharing().kind(), fdds::OFF);  // keyed types never share in 2.9 (profiles.xml)
  const fdds::DataReaderQos sr = stream_r.native().get_qos();
  EXPECT_EQ(sr.reliability().kind, fdds::RELIABLE_RELIABILITY_QOS);
  EXPECT_EQ(sr.history().kind, fdds::KEEP_ALL_HISTORY_QOS);
  EXPECT_EQ(sr.data_sharing().kind(), fdds::OFF);

  const fdds::DataWriterQos tw = state_w.native().get_qos();
  EXPECT_EQ(tw.durability().kind, fdds::TRANSIENT_LOCAL_DURABILITY_QOS);
  EXPECT_EQ(tw.history().kind, fdds::KEEP_LAST_HISTORY_QOS);
  EXPECT_EQ(tw.history().depth, 1);
  const fdds::DataReaderQos tr = state_r.native().get_qos();
  EXPECT_EQ(tr.durability().kind, fdds::TRANSIENT_LOCAL_DURABILITY_QOS);
  EXPECT_EQ(tr.history().depth, 1);

  const fdds::DataWriterQos ew = telemetry_w.native().get_qos();
  EXPECT_EQ(ew.reliability().kind, fdds::RELIABLE_RELIABILITY_QOS);
  EXPECT_EQ(ew.history().kind, fdds::KEEP_ALL_HISTORY_QOS);
  // Never asynchronous: Fast DDS 2.9.1's asynchronous flow controller deadlocks with the
  // removal of a reader (profiles.xml says more).
  EXPECT_EQ(ew.publish_mode().kind, fdds::SYNCHRONOUS_PUBLISH_MODE);
}

TEST(DdsLayer, a_udp_participant_never_uses_data_sharing) {
  ParticipantOptions o = test_options("udp_only");
  o.participant_profile = ddmr::dds::profile::kParticipantUdpLoopback;
  Participant p(o);
  Inbox inbox;
  Writer<ddmr::HeadingSamplePubSubType> w(p, topic::kHeadingRaw);
  Reader<ddmr::HeadingSamplePubSubType> r(p, topic::kHeadingRaw, inbox);
  EXPECT_EQ(w.native().get_qos().data_sharing().kind(), eprosima::fastdds::dds::OFF);
  EXPECT_EQ(r.native().get_qos().data_sharing().kind(), eprosima::fastdds::dds::OFF);
}

TEST(DdsLayer, participant_profiles_choose_the_transports) {
  Participant both(test_options("default"));
  const auto& local = both.native().get_qos().transport();
  EXPECT_FALSE(local.use_builtin_transports);  // SHM + UDPv4 on loopback only
  ASSERT_EQ(local.user_transports.size(), 2u);
  const auto* loopback =
      dynamic_cast<const eprosima::fastdds::rtps::UDPv4TransportDescriptor*>(local.user_transports[1].get());
  ASSERT_NE(loopback, nullptr);
  ASSERT_EQ(loopback->interfaceWhiteList.size(), 1u);
  EXPECT_EQ(loopback->interfaceWhiteList[0], "127.0.0.1");

  ParticipantOptions o = test_options("udp_only");
  o.participant_profile = ddmr::dds::profile::kParticipantUdpLoopback;
  Participant udp(o);
  const auto& transport = udp.native().get_qos().transport();
  EXPECT_FALSE(transport.use_builtin_transports);
  ASSERT_EQ(transport.user_transports.size(), 1u);
  EXPECT_NE(dynamic_cast<const eprosima::fastdds::rtps::UDPv4TransportDescriptor*>(transport.user_transports[0].get()),
            nullptr);
}

TEST(DdsLayer, topic_names_carry_the_suffix) {
  ParticipantOptions o = test_options("names");
  Participant p(o);
  EXPECT_EQ(p.topic_name(topic::kHeadingUplink), "ddmr/heading/uplink" + o.topic_suffix);
}

// A netem serving two robots: one participant, a writer in each robot's partition; each
// robot's participant (its default partition) must match its own writer only.
TEST(DdsLayer, each_robot_partition_matches_only_its_own_endpoints) {
  ParticipantOptions netem_options = test_options("netem");
  Participant netem(netem_options);
  Writer<ddmr::HeadingSamplePubSubType> to_robot1(netem, ddmr::dds::robot_partition(1), topic::kHeadingLoopback);
  Writer<ddmr::HeadingSamplePubSubType> to_robot2(netem, ddmr::dds::robot_partition(2), topic::kHeadingLoopback);
  ParticipantOptions robot1_options = test_options("robot1");
  robot1_options.partition = ddmr::dds::robot_partition(1);
  ParticipantOptions robot2_options = test_options("robot2");
  robot2_options.partition = ddmr::dds::robot_partition(2);
  Participant robot1(robot1_options), robot2(robot2_options);
  Inbox inbox1, inbox2;
  Reader<ddmr::HeadingSamplePubSubType> reader1(robot1, topic::kHeadingLoopback, inbox1);
  Reader<ddmr::HeadingSamplePubSubType> reader2(robot2, topic::kHeadingLoopback, inbox2);
  ASSERT_TRUE(reader1.wait_for_matched(1, 10s));
  ASSERT_TRUE(reader2.wait_for_matched(1, 10s));
  ASSERT_TRUE(to_robot1.wait_for_matched(1, 10s));
  ASSERT_TRUE(to_robot2.wait_for_matched(1, 10s));
  std::this_thread::sleep_for(300ms);  // time for a wrong match to show
  EXPECT_EQ(reader1.matched(), 1u);
  EXPECT_EQ(reader2.matched(), 1u);
  EXPECT_EQ(to_robot1.matched(), 1u);
  EXPECT_EQ(to_robot2.matched(), 1u);

  ddmr::HeadingSample s;
  s.robot_id(1);
  s.seq(1);
  ASSERT_TRUE(to_robot1.write(s));
  s.robot_id(2);
  ASSERT_TRUE(to_robot2.write(s));
  ASSERT_TRUE(to_robot1.wait_for_acknowledgments(5s));
  ASSERT_TRUE(to_robot2.wait_for_acknowledgments(5s));
  std::vector<ddmr::HeadingSample> got1, got2;
  ASSERT_TRUE(inbox1.wait_until(std::chrono::steady_clock::now() + 5s, [&] { return reader1.available() > 0; }));
  ASSERT_TRUE(inbox2.wait_until(std::chrono::steady_clock::now() + 5s, [&] { return reader2.available() > 0; }));
  reader1.take(got1);
  reader2.take(got2);
  ASSERT_EQ(got1.size(), 1u);
  ASSERT_EQ(got2.size(), 1u);
  EXPECT_EQ(got1[0].robot_id(), 1u);
  EXPECT_EQ(got2[0].robot_id(), 2u);
}

// A node reads back its own markers: Fast DDS matches its writer with its own reader,
// which must not pass for a peer (a marker written before the peer's reader matched is lost).
TEST(DdsLayer, matched_counts_only_endpoints_of_other_participants) {
  Participant robot(test_options("robot"));
  Inbox inbox;
  Writer<ddmr::StepMarkerPubSubType> writer(robot, topic::kStepMarkers);
  Reader<ddmr::StepMarkerPubSubType> own_reader(robot, topic::kStepMarkers, inbox);
  std::this_thread::sleep_for(300ms);  // time for the local match to show
  EXPECT_EQ(writer.matched(), 0u);
  EXPECT_EQ(own_reader.matched(), 0u);
  {
    Participant netem(test_options("netem"));
    Reader<ddmr::StepMarkerPubSubType> netem_reader(netem, topic::kStepMarkers, inbox);
    ASSERT_TRUE(writer.wait_for_matched(1, 10s));
    ASSERT_TRUE(netem_reader.wait_for_matched(1, 10s));
    EXPECT_EQ(writer.matched(), 1u);
    EXPECT_EQ(netem_reader.matched(), 1u);
  }
  // The peer left: its reader is unmatched again.
  EXPECT_TRUE(ddmr::dds::detail::poll_until(10s, [&] { return writer.matched() == 0; }));
}

// Records the lease each discovered participant announces, by name.
class LeaseRecorder : public eprosima::fastdds::dds::DomainParticipantListener {
 public:
  void on_participant_discovery(eprosima::fastdds::dds::DomainParticipant*,
                                eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override {
    if (info.status != eprosima::fastrtps::rtps::ParticipantDiscoveryInfo::DISCOVERED_PARTICIPANT) return;
    std::lock_guard<std::mutex> lock(mutex_);
    leases_[info.info.m_participantName.to_string()] = info.info.m_leaseDuration;
  }
  std::optional<eprosima::fastrtps::Duration_t> lease_of(const std::string& name) {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = leases_.find(name);
    if (it == leases_.end()) return std::nullopt;
    return it->second;
  }

 private:
  std::mutex mutex_;
  std::map<std::string, eprosima::fastrtps::Duration_t> leases_;
};

// What peers see: a participant with infinite_lease (lockstep) announces an infinite
// lease, so no peer runs a lease check on it; otherwise the profile's 2 s.
TEST(DdsLayer, an_infinite_lease_participant_announces_it_to_its_peers) {
  namespace fdds = eprosima::fastdds::dds;
  ParticipantOptions lockstep_options = test_options("lease-infinite");
  lockstep_options.infinite_lease = true;
  Participant lockstep(lockstep_options);
  Participant realtime(test_options("lease-profile"));

  LeaseRecorder recorder;
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  fdds::DomainParticipantQos qos;
  ASSERT_EQ(factory->get_participant_qos_from_profile(ddmr::dds::profile::kParticipantDefault, qos),
            eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK);
  fdds::DomainParticipant* observer = factory->create_participant(
      static_cast<fdds::DomainId_t>(lockstep.domain_id()), qos, &recorder, fdds::StatusMask::none());
  ASSERT_NE(observer, nullptr);
  const bool both_seen = ddmr::dds::detail::poll_until(10s, [&] {
    return recorder.lease_of("lease-infinite").has_value() && recorder.lease_of("lease-profile").has_value();
  });
  EXPECT_EQ(factory->delete_participant(observer), eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK);
  ASSERT_TRUE(both_seen) << "the observer did not discover both participants within 10 s";
  EXPECT_EQ(*recorder.lease_of("lease-infinite"), eprosima::fastrtps::c_TimeInfinite);
  EXPECT_EQ(*recorder.lease_of("lease-profile"), eprosima::fastrtps::Duration_t(2, 0));
}

// The nodes' choice, by clock: lockstep turns the lease off, real time keeps it.
TEST(DdsLayer, node_participants_have_an_infinite_lease_in_lockstep_only) {
  ddmr::core::Scenario scenario = ddmr::core::load_scenario(DDMR_SOURCE_DIR "/deploy/scenarios/paper.yaml");
  const ddmr::app::NodeOptions options;
  scenario.run.clock = ddmr::core::ClockMode::kLockstep;
  EXPECT_TRUE(ddmr::dds::node_participant(options, scenario, "netem").infinite_lease);
  scenario.run.clock = ddmr::core::ClockMode::kRealTime;
  EXPECT_FALSE(ddmr::dds::node_participant(options, scenario, "netem").infinite_lease);
}

TEST(DdsLayer, robot_partitions_are_named_by_robot_id) {
  EXPECT_EQ(ddmr::dds::robot_partition(3), "ddmr/robot/3");
  ParticipantOptions o = test_options("partition");
  o.partition = ddmr::dds::robot_partition(3);
  Participant p(o);
  EXPECT_EQ(p.default_partition(), "ddmr/robot/3");
}

// The DdsError that building a participant with `o` throws; a test failure if none is thrown.
std::string participant_error(const ParticipantOptions& o) {
  try {
    Participant p(o);
  } catch (const ddmr::dds::DdsError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no error";
  return "";
}

TEST(DdsLayer, missing_profiles_file_is_an_error_naming_the_step_and_the_path) {
  ParticipantOptions o = test_options("bad");
  o.profiles_file = "/nonexistent/ddmr/profiles.xml";
  const std::string what = participant_error(o);
  EXPECT_NE(what.find("'load profiles'"), std::string::npos) << what;
  EXPECT_NE(what.find("/nonexistent/ddmr/profiles.xml"), std::string::npos) << what;
  EXPECT_NE(what.find("DDMR_DDS_PROFILES"), std::string::npos) << what;
}

TEST(DdsLayer, unparsable_profiles_file_is_an_error_naming_the_step_and_the_path) {
  const std::string path = ::testing::TempDir() + "ddmr_bad_profiles_" + std::to_string(getpid()) + ".xml";
  std::FILE* f = std::fopen(path.c_str(), "w");
  ASSERT_NE(f, nullptr);
  std::fputs("<dds><profiles><participant profile_name=", f);
  std::fclose(f);
  ParticipantOptions o = test_options("bad");
  o.profiles_file = path;
  const std::string what = participant_error(o);
  EXPECT_NE(what.find("'load profiles'"), std::string::npos) << what;
  EXPECT_NE(what.find("could not parse '" + path + "'"), std::string::npos) << what;
  std::remove(path.c_str());
}

TEST(DdsLayer, unknown_participant_profile_is_an_error_naming_the_profile) {
  ParticipantOptions o = test_options("bad");
  o.participant_profile = "no_such_participant_profile";
  const std::string what = participant_error(o);
  EXPECT_NE(what.find("no_such_participant_profile"), std::string::npos) << what;
  EXPECT_NE(what.find("not found"), std::string::npos) << what;
}

// Domain id: --domain, else DDMR_DOMAIN_ID, else run.domain_id, else 0.
TEST(DomainId, flag_wins_over_env_and_scenario) {
  EXPECT_EQ(ddmr::dds::resolve_domain_id(5, 7, "9"), 5u);
}

TEST(DomainId, env_wins_over_scenario) { EXPECT_EQ(ddmr::dds::resolve_domain_id(std::nullopt, 7, "9"), 9u); }

TEST(DomainId, scenario_is_used_when_flag_and_env_are_unset_or_empty) {
  EXPECT_EQ(ddmr::dds::resolve_domain_id(std::nullopt, 7, nullptr), 7u);
  EXPECT_EQ(ddmr::dds::resolve_domain_id(std::nullopt, 7, ""), 7u);
}

TEST(DomainId, zero_when_nothing_is_given) {
  EXPECT_EQ(ddmr::dds::resolve_domain_id(std::nullopt, std::nullopt, nullptr), 0u);
}

TEST(DomainId, bounds_are_0_and_232) {
  EXPECT_EQ(ddmr::dds::resolve_domain_id(0, std::nullopt, nullptr), 0u);
  EXPECT_EQ(ddmr::dds::resolve_domain_id(232, std::nullopt, nullptr), 232u);
  EXPECT_EQ(ddmr::dds::resolve_domain_id(std::nullopt, std::nullopt, "232"), 232u);
}

std::string domain_error(std::optional<long long> flag, std::optional<long long> scenario, const char* env) {
  try {
    ddmr::dds::resolve_domain_id(flag, scenario, env);
  } catch (const ddmr::core::ConfigError& e) {
    return e.field() + " | " + e.what();
  }
  return "no error";
}

TEST(DomainId, out_of_range_value_is_an_error_naming_its_source) {
  EXPECT_NE(domain_error(233, std::nullopt, nullptr).find("--domain | "), std::string::npos);
  EXPECT_NE(domain_error(-1, std::nullopt, nullptr).find("[0, 232]"), std::string::npos);
  EXPECT_NE(domain_error(std::nullopt, std::nullopt, "300").find("DDMR_DOMAIN_ID | "), std::string::npos);
  EXPECT_NE(domain_error(std::nullopt, 233, nullptr).find("run.domain_id | "), std::string::npos);
  // An out-of-range scenario value is irrelevant when a flag or env value decides.
  EXPECT_EQ(domain_error(3, 233, nullptr), "no error");
}

TEST(DomainId, env_value_that_is_not_an_integer_is_an_error) {
  for (const char* bad : {"abc", "12x", " 12", "1.5", "99999999999999999999"}) {
    const std::string e = domain_error(std::nullopt, 1, bad);
    EXPECT_NE(e.find("DDMR_DOMAIN_ID | "), std::string::npos) << bad << ": " << e;
  }
}

TEST(ProfilesPath, flag_then_env_then_default) {
  EXPECT_EQ(ddmr::dds::resolve_profiles_path("/a.xml", "/b.xml"), "/a.xml");
  EXPECT_EQ(ddmr::dds::resolve_profiles_path("", "/b.xml"), "/b.xml");
  EXPECT_EQ(ddmr::dds::resolve_profiles_path("", nullptr), ddmr::dds::default_profiles_path());
  EXPECT_EQ(ddmr::dds::resolve_profiles_path("", ""), ddmr::dds::default_profiles_path());
}

TEST(ProfilesPath, default_is_the_source_tree_file) {
  EXPECT_EQ(ddmr::dds::default_profiles_path(), DDMR_SOURCE_DIR "/deploy/dds/profiles.xml");
}

// Credentials for the secure tests, made once per test process by the project's script
// (empty if it failed) and removed when the process ends.
const std::string& test_credentials() {
  struct Made {
    std::string dir;
    ~Made() {
      std::error_code ec;
      if (!dir.empty()) std::filesystem::remove_all(dir, ec);
    }
  };
  static const Made made = [] {
    const std::string d = "/tmp/ddmr-test-credentials-" + std::to_string(getpid());
    const std::string cmd = std::string(DDMR_SOURCE_DIR) + "/deploy/security/make-credentials.sh --force --days 1 --out " +
                            d + " > /dev/null";
    return Made{std::system(cmd.c_str()) == 0 ? d : std::string()};
  }();
  return made.dir;
}

// A participant of robot 1's partition on the UDP loopback profile, secure with the
// credentials of `identity` when that is not empty. No topic suffix: the grants name
// the real topics (the domain id from the PID still isolates parallel runs).
ParticipantOptions robot1_options(const std::string& name, const std::string& identity) {
  ParticipantOptions o = test_options(name);
  o.topic_suffix.clear();
  o.partition = ddmr::dds::robot_partition(1);
  o.participant_profile = ddmr::dds::profile::kParticipantUdpLoopback;
  if (!identity.empty()) o.security.dir = test_credentials() + "/" + identity;
  return o;
}

// Two writers on one command stream, both permitted (two netems): the reader keeps to the
// one whose sample came first. Secure, it refuses the other's samples; plain, it passes
// them on. Either way it counts them.
class OneWriterPerStream : public ::testing::TestWithParam<bool> {};

TEST_P(OneWriterPerStream, a_second_writer_is_counted_and_refused_only_when_secure) {
  const bool secure = GetParam();
  if (secure) {
    ASSERT_FALSE(test_credentials().empty()) << "make-credentials.sh failed";
  }
  Participant robot(robot1_options("robot", secure ? "robot-1" : ""));
  Participant first(robot1_options("netem-a", secure ? "netem" : ""));
  Participant second(robot1_options("netem-b", secure ? "netem" : ""));
  Inbox inbox;
  Reader<ddmr::CommandPubSubType> reader(robot, topic::kCommandDownlink, inbox);
  Writer<ddmr::CommandPubSubType> a(first, topic::kCommandDownlink);
  Writer<ddmr::CommandPubSubType> b(second, topic::kCommandDownlink);
  ASSERT_TRUE(reader.wait_for_matched(2, 20s));
  ASSERT_TRUE(a.wait_for_matched(1, 20s) && b.wait_for_matched(1, 20s));
  const auto write = [](Writer<ddmr::CommandPubSubType>& w, std::int64_t first_stamp) {
    for (std::int64_t i = 0; i < 10; ++i) {
      ddmr::Command c;
      c.robot_id(1);
      c.stamp_ns(first_stamp + i);
      ASSERT_TRUE(w.write(c));
    }
  };
  std::vector<ddmr::Command> got, batch;
  const auto collect_until = [&](auto done) {
    return ddmr::dds::detail::poll_until(10s, [&] {
      reader.take(batch);
      got.insert(got.end(), batch.begin(), batch.end());
      return done();
    });
  };
  write(a, 1000);
  ASSERT_TRUE(collect_until([&] { return got.size() >= 10; }));  // a holds the stream now
  write(b, 2000);
  write(a, 1010);
  ASSERT_TRUE(collect_until([&] {
    return reader.unexpected_samples() >= 10 && got.size() >= (secure ? 20u : 30u);
  }));
  std::size_t from_a = 0, from_b = 0;
  for (const auto& c : got) (c.stamp_ns() < 2000 ? from_a : from_b) += 1;
  EXPECT_EQ(from_a, 20u);
  EXPECT_EQ(from_b, secure ? 0u : 10u);
  EXPECT_EQ(reader.unexpected_samples(), 10u);
  EXPECT_EQ(reader.unexpected_writers(), 1u);
  EXPECT_EQ(reader.refuses_unexpected(), secure);
  ASSERT_TRUE(a.wait_for_acknowledgments(5s) && b.wait_for_acknowledgments(5s));
}

INSTANTIATE_TEST_SUITE_P(PlainAndSecure, OneWriterPerStream, ::testing::Bool(),
                         [](const ::testing::TestParamInfo<bool>& p) { return p.param ? "secure" : "plain"; });

}  // namespace
