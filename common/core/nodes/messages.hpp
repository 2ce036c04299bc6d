#pragma once
// What the three processes say to each other, as the node cores see it: plain structs,
// one per topic. The DDS layer (dds/conversions.hpp) is the only code that turns them
// into wire types and back; the in-process simulator passes them as they are.
#include <cstdint>
#include <string>
#include <vector>

#include "core/base/time.hpp"
#include "core/control/signals.hpp"
#include "core/link/lockstep.hpp"

namespace ddmr::core {

// A heading sample of the remote sensor (raw, uplink or loop-back).
struct HeadingMessage {
  std::uint32_t robot_id = 0;
  std::uint64_t seq = 0;  // per writer, the first is 1
  TimeNs stamp = 0;       // when it was sensed [ns run time]
  HeadingSample sample;
};

// A command of the operator (raw or downlink), with the references it was computed for.
struct CommandMessage {
  std::uint32_t robot_id = 0;
  std::uint64_t seq = 0;
  TimeNs stamp = 0;  // the operator tick that computed it
  CommandSample command;
  double r = 0.0;    // [rad] reference input of the model
  double y_m = 0.0;  // [rad] model output
  double g = 0.0;    // [rad] precompensator output
};

// Who promises, in a lockstep marker: the two sources, and the netem's three links.
enum class MarkerSource : std::uint8_t { kRobot = 0, kOperator = 1, kUplink = 2, kLoopback = 3, kDownlink = 4 };

struct MarkerMessage {
  std::uint32_t robot_id = 0;
  MarkerSource source = MarkerSource::kRobot;
  StepPromise promise;
};

enum class LinkId : std::uint8_t { kUplink = 0, kLoopback = 1, kDownlink = 2 };

// The netem's announcement of a robot's links: the source of truth for the delays.
struct LinkConfig {
  std::uint32_t robot_id = 0;
  TimeNs tau_up = 0, tau_down = 0, release_lead = 0;
  TimeNs sensor_period = 0, operator_period = 0;  // what the netem expects of its sources
  std::string impairment_up, impairment_loopback, impairment_down;  // one line each, for people
  std::uint32_t version = 1;    // 2 once a run is announced
  TimeNs run_epoch = -1;        // real time: the run's t = 0 on the steady clock; -1 before
  TimeNs run_duration = 0;
};

// The operator's design: the robot engages only if it derives the same gains.
struct DesignAnnouncement {
  std::uint32_t robot_id = 0;
  double chi1 = 0, chi2 = 0, chi3 = 0, k2 = 0;
  double lambda02 = 0, lambda12 = 0, rho0 = 0, rho1 = 0, kappa = 0, k1 = 0;
  double tau_max = 0;                                   // [s]
  std::vector<double> model_numerator, model_denominator;  // H_m, highest power first
};

// The robot's announcement of a real-time run: its epoch and the delays it runs with.
struct RunStart {
  std::uint32_t robot_id = 0;
  TimeNs epoch = 0;     // steady clock
  TimeNs duration = 0;
  TimeNs tau_up = 0, tau_down = 0;
};

enum class Severity : std::uint8_t { kInfo = 0, kWarning = 1, kError = 2 };

// Something a node decided that people and the records must know of (ddmr/events).
struct Event {
  TimeNs t = 0;  // [ns run time]
  Severity severity = Severity::kInfo;
  std::string kind;     // e.g. "mode_change", "config_mismatch"
  std::string message;  // one line
};

}  // namespace ddmr::core
