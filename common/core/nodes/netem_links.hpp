#pragma once
// The netem's three links built from a scenario: uplink (heading
// samples to the operator, hold tau_up), loop-back (heading samples back to the robot,
// hold tau = tau_up + tau_down) and downlink (commands, hold tau_down). The netem
// process and the in-process simulator use this same object, so that their emulated
// networks make the same seeded decisions.
#include <optional>
#include <string>

#include "core/link/netem.hpp"
#include "core/config/run_timing.hpp"
#include "core/config/scenario.hpp"
#include "core/control/signals.hpp"
#include "core/nodes/messages.hpp"

namespace ddmr::core {

// In real time the netem sends a robot's due samples one write after another, and its
// three links fall due at one instant every period: the uplink sample of one period with
// the loop-back sample τ_down before it, and the command stamped at that same instant. The
// last one written then waited for the others' writes (about 10 us each on a 2-core VM).
// So in real time the uplink goes out two staggers and the loop-back one stagger before
// the release lead's instant, the downlink at it, each at an instant of its own. The
// consumers gate at stamp + hold all the same: only their margin for the transport grows.
// (In lockstep a write takes no emulated time: no stagger there.)
inline constexpr TimeNs kLinkStagger = 50'000;  // [ns]

class NetemLinks {
 public:
  explicit NetemLinks(const Scenario& scenario);  // throws ConfigError naming links.<link>
  NetemLinks(const Scenario& scenario, const RunTiming& timing);

  PlayoutBuffer<HeadingSample>& uplink() { return uplink_; }
  PlayoutBuffer<HeadingSample>& loopback() { return loopback_; }
  PlayoutBuffer<CommandMessage>& downlink() { return downlink_; }
  const PlayoutBuffer<HeadingSample>& uplink() const { return uplink_; }
  const PlayoutBuffer<HeadingSample>& loopback() const { return loopback_; }
  const PlayoutBuffer<CommandMessage>& downlink() const { return downlink_; }

  // The earliest pending release of the three links [ns run time], if any is pending.
  std::optional<TimeNs> next_release() const;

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
  PlayoutBuffer<CommandMessage> downlink_;  // the whole command travels on
};

// When the real-time netem must next wake for one served robot, on that robot's run
// clock: at its links' earliest pending release, at its next periodic statistics (every
// stats_period from stats_period on, while t < run_end; the final ones are the node's),
// or at serve_end, after which nothing of it is left to serve. The time it gives is
// never one that has passed, else the loop would not sleep at all.
class ServeSchedule {
 public:
  // run_end, serve_end [ns] run time; stats_period [ns] > 0; run_end <= serve_end.
  ServeSchedule(TimeNs run_end, TimeNs serve_end, TimeNs stats_period);  // throws ConfigError

  // nullopt once t >= serve_end: a served robot is no reason to wake.
  std::optional<TimeNs> next_wake(TimeNs t, std::optional<TimeNs> next_release) const;
  // Whether periodic statistics are due at t (and before run_end); the next ones move
  // past t either way.
  bool stats_due(TimeNs t);
  bool served(TimeNs t) const { return t >= serve_end_; }

 private:
  TimeNs run_end_, serve_end_, stats_period_;
  TimeNs next_stats_;
};

}  // namespace ddmr::core
