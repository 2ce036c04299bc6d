#pragma once
// Every topic of the system, defined once: its name, its wire type and its QoS profile
// (deploy/dds/profiles.xml). A Writer or Reader takes one of these, so a topic cannot be
// opened with the wrong type or the wrong QoS. Each robot's samples travel in its own
// partition (robot_partition in participant.hpp), and every sample names its robot_id.
//
//   robot    ── heading/raw ──►  netem ── heading/uplink ────► operator
//                                netem ── heading/loopback ──► robot
//   operator ── command/raw ──►  netem ── command/downlink ──► robot
#include <ddmrPubSubTypes.h>

namespace ddmr::dds {

// QoS profile names, as in deploy/dds/profiles.xml.
namespace profile {
inline constexpr const char* kParticipantDefault = "ddmr_default";  // one host: SHM + UDPv4 on loopback
inline constexpr const char* kParticipantUdpLoopback = "ddmr_udp_loopback";  // UDPv4 on loopback (tests of the UDP path)
inline constexpr const char* kParticipantUdpOnly = "ddmr_udp_only";  // UDPv4 only (containers, hosts)
// Data writer and data reader profiles (each name exists once for writers, once for readers).
inline constexpr const char* kStream = "stream";        // reliable, keep-all, volatile: loses nothing
inline constexpr const char* kState = "state";          // reliable, keep-last 1, transient-local: late joiners
inline constexpr const char* kTelemetry = "telemetry";  // reliable, keep-all, slower heartbeat: for the recorder
inline constexpr const char* kEndpointProfiles[] = {kStream, kState, kTelemetry};
}  // namespace profile

// Every wire type. Participant registers them all at start-up; a type missing here
// cannot be used for a topic (Participant::topic says so).
template <class... PubSubTypes>
struct TypeList {};
using WireTypes =
    TypeList<HeadingSamplePubSubType, CommandPubSubType, RobotTelemetryPubSubType, OperatorTelemetryPubSubType,
             LinkConfigPubSubType, DesignParametersPubSubType, RunStartPubSubType, LinkStatsPubSubType,
             EventPubSubType, StepMarkerPubSubType, LoopTimingPubSubType>;

// A topic: its name (before the participant's suffix), its type and its QoS profile.
// `one_writer`: a command or heading stream, which has one legitimate writer at a time;
// its readers watch for others (core::SingleWriterGate, Reader).
template <class PubSubType>
struct TopicSpec {
  const char* name;
  const char* profile;
  bool one_writer = false;
};

namespace topic {
// Heading samples: as taken, delayed tau_up to the operator, delayed tau_up + tau_down back to the robot.
inline constexpr TopicSpec<HeadingSamplePubSubType> kHeadingRaw{"ddmr/heading/raw", profile::kStream, true};
inline constexpr TopicSpec<HeadingSamplePubSubType> kHeadingUplink{"ddmr/heading/uplink", profile::kStream, true};
inline constexpr TopicSpec<HeadingSamplePubSubType> kHeadingLoopback{"ddmr/heading/loopback", profile::kStream, true};
// Commands: as computed, delayed tau_down to the robot.
inline constexpr TopicSpec<CommandPubSubType> kCommandRaw{"ddmr/command/raw", profile::kStream, true};
inline constexpr TopicSpec<CommandPubSubType> kCommandDownlink{"ddmr/command/downlink", profile::kStream, true};
// Recorded signals.
inline constexpr TopicSpec<RobotTelemetryPubSubType> kRobotTelemetry{"ddmr/telemetry/robot", profile::kTelemetry};
inline constexpr TopicSpec<OperatorTelemetryPubSubType> kOperatorTelemetry{"ddmr/telemetry/operator",
                                                                            profile::kTelemetry};
// State that late joiners must get.
inline constexpr TopicSpec<LinkConfigPubSubType> kLinkConfig{"ddmr/link_config", profile::kState};
inline constexpr TopicSpec<DesignParametersPubSubType> kDesign{"ddmr/design", profile::kState};
inline constexpr TopicSpec<RunStartPubSubType> kRunStart{"ddmr/run_start", profile::kState};
// Reports.
inline constexpr TopicSpec<LinkStatsPubSubType> kNetemStats{"ddmr/netem/stats", profile::kTelemetry};
inline constexpr TopicSpec<EventPubSubType> kEvents{"ddmr/events", profile::kTelemetry};
inline constexpr TopicSpec<LoopTimingPubSubType> kTiming{"ddmr/timing", profile::kTelemetry};
// Lockstep clock: end-of-step promises. Same QoS as the data they vouch for.
inline constexpr TopicSpec<StepMarkerPubSubType> kStepMarkers{"ddmr/lockstep/markers", profile::kStream};
}  // namespace topic

}  // namespace ddmr::dds
