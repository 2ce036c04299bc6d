#pragma once
// The netem's three links built from a scenario (architecture.md): uplink (heading
// samples to the operator, hold tau_up), loop-back (heading samples back to the robot,
// hold tau = tau_up + tau_down) and downlink (commands, hold tau_down). The netem
// process and the in-process simulator use this same object, so that their emulated
// networks make the same seeded decisions.
#include <string>

#include "core/netem.hpp"
#include "core/scenario.hpp"
#include "core/signals.hpp"

namespace ddmr::core {

class NetemLinks {
 public:
  explicit NetemLinks(const Scenario& scenario);  // throws ConfigError naming links.<link>

  PlayoutBuffer<HeadingSample>& uplink() { return uplink_; }
  PlayoutBuffer<HeadingSample>& loopback() { return loopback_; }
  PlayoutBuffer<CommandSample>& downlink() { return downlink_; }

  TimeNs uplink_hold() const { return uplink_hold_; }
  TimeNs loopback_hold() const { return loopback_hold_; }
  TimeNs downlink_hold() const { return downlink_hold_; }

  // One line per link for logs and the link configuration, e.g.
  // "hold 0.3 s; delay 0.1 s +- 0.05 s uniform; loss bernoulli 1 %".
  static std::string describe(const ImpairmentParams& p, TimeNs hold);

 private:
  TimeNs uplink_hold_, loopback_hold_, downlink_hold_;
  PlayoutBuffer<HeadingSample> uplink_;
  PlayoutBuffer<HeadingSample> loopback_;
  PlayoutBuffer<CommandSample> downlink_;
};

}  // namespace ddmr::core
