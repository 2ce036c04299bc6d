#include <fmt/format.h>
#include "dds/participant.hpp"

#include <atomic>
#include <cassert>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/PublisherQos.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/SubscriberQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

namespace ddmr::dds {

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

namespace {

[[noreturn]] void fail(const std::string& step, const std::string& cause) {
  throw DdsError("DDS setup failed at step '" + step + "': " + cause);
}

template <class PubSubType>
void register_one(fdds::DomainParticipant& participant) {
  fdds::TypeSupport type(new PubSubType());
  const std::string name = type.get_type_name();
  if (type.register_type(&participant) != ReturnCode_t::RETCODE_OK) fail("register types", "type " + name);
}

template <class... PubSubTypes>
void register_all(fdds::DomainParticipant& participant, TypeList<PubSubTypes...>) {
  (register_one<PubSubTypes>(participant), ...);
}

std::atomic<bool> any_writer_abandoned{false};

}  // namespace

// Counts (and logs, the first time) the remote participants that DDS-Security refused:
// with security on, an outsider on the domain is otherwise invisible.
class Participant::Listener : public fdds::DomainParticipantListener {
 public:
  explicit Listener(std::atomic<std::uint64_t>& refused) : refused_(refused) {}
  void onParticipantAuthentication(fdds::DomainParticipant*,
                                   eprosima::fastrtps::rtps::ParticipantAuthenticationInfo&& info) override {
    if (info.status != eprosima::fastrtps::rtps::ParticipantAuthenticationInfo::UNAUTHORIZED_PARTICIPANT) return;
    if (refused_.fetch_add(1) == 0) {
      std::ostringstream guid;
      guid << info.guid;
      fmt::print(stderr, "DDS-Security: refused participant {}: it failed authentication\n", guid.str());
    }
  }

 private:
  std::atomic<std::uint64_t>& refused_;
};

Participant::Participant(const ParticipantOptions& options)
    : options_(options), listener_(std::make_unique<Listener>(refused_participants_)) {
  if (options_.domain_id > static_cast<std::uint32_t>(kMaxDomainId))
    fail("participant", "domain id " + std::to_string(options_.domain_id) + " is not in [0, 232]");
  if (options_.security.enabled()) check_credentials(options_.security);  // before any DDS entity

  fdds::DomainParticipantFactory* factory = fdds::DomainParticipantFactory::get_instance();
  if (factory == nullptr) fail("factory", "DomainParticipantFactory::get_instance() returned null");

  // Profiles are global to the process (Fast DDS keeps them in a singleton); loading the
  // same file again is harmless.
  const std::string& file = options_.profiles_file;
  std::error_code ec;
  if (file.empty() || !std::filesystem::is_regular_file(file, ec))
    fail("load profiles", "no such file '" + file + "' (set --dds-profiles or " + kProfilesEnv + ")");
  if (factory->load_XML_profiles_file(file) != ReturnCode_t::RETCODE_OK)
    fail("load profiles", "Fast DDS could not parse '" + file + "'");

  fdds::DomainParticipantQos qos;
  if (factory->get_participant_qos_from_profile(options_.participant_profile, qos) != ReturnCode_t::RETCODE_OK)
    fail("load profiles", "participant profile '" + options_.participant_profile + "' not found in '" + file + "'");
  qos.name(options_.name);
  if (options_.infinite_lease) qos.wire_protocol().builtin.discovery_config.leaseDuration = eprosima::fastrtps::c_TimeInfinite;
  if (options_.security.enabled()) {
    for (const auto& [name, value] : security_properties(options_.security))
      qos.properties().properties().emplace_back(name, value);
  }

  participant_ = factory->create_participant(static_cast<fdds::DomainId_t>(options_.domain_id), qos, listener_.get(),
                                             fdds::StatusMask::none());
  if (participant_ == nullptr)
    fail("participant", "create_participant on domain " + std::to_string(options_.domain_id) + " with profile '" +
                            options_.participant_profile + "'");

  try {
    register_all(*participant_, WireTypes{});

    fdds::Publisher* pub = nullptr;
    fdds::Subscriber* sub = nullptr;
    try {
      pub = &publisher(options_.partition);
      sub = &subscriber(options_.partition);
    } catch (const DdsError& e) {
      fail("publisher/subscriber", e.what());
    }

    // Every endpoint profile now rather than at the first Writer: a bad file fails at start-up.
    for (const char* name : profile::kEndpointProfiles) {
      fdds::DataWriterQos wq;
      if (pub->get_datawriter_qos_from_profile(name, wq) != ReturnCode_t::RETCODE_OK)
        fail("check endpoint profiles", std::string("data_writer profile '") + name + "' not found in '" + file + "'");
      fdds::DataReaderQos rq;
      if (sub->get_datareader_qos_from_profile(name, rq) != ReturnCode_t::RETCODE_OK)
        fail("check endpoint profiles", std::string("data_reader profile '") + name + "' not found in '" + file + "'");
    }
  } catch (...) {
    teardown();
    throw;
  }
}

Participant::~Participant() {
  assert(endpoints_ == 0 && "a Writer or Reader outlived its Participant");
  teardown();
  // A participant left undeleted (abandon_writer) may still call its listener until the
  // process ends (end_process): the listener must outlive it too.
  if (abandoned_) (void)listener_.release();
}

void Participant::abandon_writer(const std::string& topic_name) {
  fmt::print(stderr,
             "DDS: the writer on {} still has samples some reader did not acknowledge; it is left to the end of "
             "the process (deleting it can hang Fast DDS 2.9.1)\n",
             topic_name);
  abandoned_ = true;
  any_writer_abandoned = true;
}

int end_process(int exit_code) {
  if (!any_writer_abandoned) return exit_code;
  std::fflush(nullptr);
  std::_Exit(exit_code);
}

void Participant::teardown() noexcept {
  if (participant_ == nullptr || abandoned_) return;
  participant_->delete_contained_entities();
  fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  participant_ = nullptr;
  publishers_.clear();
  subscribers_.clear();
  topics_.clear();
}

std::string robot_partition(std::uint32_t robot_id) { return "ddmr/robot/" + std::to_string(robot_id); }
std::string every_robot_partition() { return "ddmr/robot/*"; }

namespace {
// The publisher or subscriber of `partition` in `made`, created by `create` with `qos` in
// that partition on first use ("" is DDS's default partition).
template <class Entity, class Qos, class Create>
Entity& of_partition(std::map<std::string, Entity*>& made, const std::string& partition, Qos qos, Create create,
                     const char* what) {
  auto it = made.find(partition);
  if (it != made.end()) return *it->second;
  if (!partition.empty()) qos.partition().push_back(partition.c_str());
  Entity* entity = create(qos);
  if (entity == nullptr) throw DdsError(std::string("DDS: ") + what + " for partition '" + partition + "' failed");
  made.emplace(partition, entity);
  return *entity;
}
}  // namespace

fdds::Publisher& Participant::publisher(const std::string& partition) {
  std::lock_guard<std::mutex> lock(entities_mutex_);
  return of_partition(publishers_, partition, fdds::PUBLISHER_QOS_DEFAULT,
                      [this](const fdds::PublisherQos& qos) { return participant_->create_publisher(qos); },
                      "create_publisher");
}

fdds::Subscriber& Participant::subscriber(const std::string& partition) {
  std::lock_guard<std::mutex> lock(entities_mutex_);
  return of_partition(subscribers_, partition, fdds::SUBSCRIBER_QOS_DEFAULT,
                      [this](const fdds::SubscriberQos& qos) { return participant_->create_subscriber(qos); },
                      "create_subscriber");
}

fdds::Topic& Participant::topic(const std::string& name, const std::string& type_name) {
  std::lock_guard<std::mutex> lock(entities_mutex_);
  auto it = topics_.find(name);
  if (it != topics_.end()) return *it->second;
  if (participant_->find_type(type_name).empty())
    throw DdsError("DDS: type " + type_name + " of topic '" + name + "' is not registered (add it to WireTypes)");
  fdds::Topic* t = participant_->create_topic(name, type_name, fdds::TOPIC_QOS_DEFAULT);
  if (t == nullptr) throw DdsError("DDS: create_topic '" + name + "' of type " + type_name + " failed");
  topics_.emplace(name, t);
  return *t;
}

}  // namespace ddmr::dds
