#pragma once
// Fast DDS's intra-process shortcut off, so that samples between two participants of one
// test process take the transports (SHM, UDP) as they do between the robot, netem and
// operator processes. Library settings are process-wide: loaded once, before the first
// participant. Returns whether Fast DDS took them.
#include <cstring>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>

namespace ddmr::dds::testing {

inline bool deliver_through_transports() {
  static const bool done = [] {
    const char* xml =
        "<?xml version=\"1.0\" encoding=\"UTF-8\" ?>"
        "<dds xmlns=\"http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles\">"
        "<library_settings><intraprocess_delivery>OFF</intraprocess_delivery></library_settings></dds>";
    auto* factory = eprosima::fastdds::dds::DomainParticipantFactory::get_instance();
    return factory->load_XML_profiles_string(xml, std::strlen(xml)) ==
           eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK;
  }();
  return done;
}

}  // namespace ddmr::dds::testing
