#include "serve.hpp"

#include <algorithm>
#include <limits>
#include <stdexcept>
#include <string>

#include "app/node_app.hpp"
#include "app/realtime.hpp"
#include "app/steady_clock.hpp"

namespace ddmr::netem {

namespace {

bool anything_received(const Robots& robots) {
  for (const auto& [id, r] : robots) {
    if (r->io.anything_received()) return true;
  }
  return false;
}

std::string ids_where(const Robots& robots, bool (*pred)(const Served&)) {
  std::string ids;
  for (const auto& [id, r] : robots) {
    if (pred(*r)) ids += (ids.empty() ? "" : ", ") + std::to_string(id);
  }
  return ids;
}

// Each started robot sends out what is due now (real time).
void release_due(Robots& robots) {
  for (auto& [id, r] : robots) {
    if (!r->node.started()) continue;
    const core::TimeNs epoch = r->node.epoch();
    r->node.advance_realtime(app::steady_now() - epoch, [epoch] { return app::steady_now() - epoch; });
  }
}

}  // namespace

void wait_for_peers(Robots& robots, std::chrono::nanoseconds timeout, bool lockstep) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  std::string missing;
  for (auto& [id, r] : robots) {
    const auto left = std::max<std::chrono::nanoseconds>(deadline - std::chrono::steady_clock::now(), {});
    if (!r->io.wait_for_peers(left, lockstep) && !app::stop_requested()) {
      missing += (missing.empty() ? "" : ", ") + std::to_string(id);
    }
  }
  if (!missing.empty()) {
    throw std::runtime_error("the robot or operator of robot_id " + missing +
                             " did not match the netem's topics within run.discovery_timeout");
  }
}

void serve_lockstep(Robots& robots, dds::Inbox& inbox, std::chrono::nanoseconds stall) {
  for (auto& [id, r] : robots) r->ports.open_samples(r->node.scenario().output + "/netem_samples.csv");
  const auto unfinished = [&] {
    std::string waiting;
    for (const auto& [id, r] : robots) {
      if (!r->node.lockstep_finished()) waiting += (waiting.empty() ? "" : ", ") + r->node.describe_unfinished();
    }
    return waiting;
  };
  while (!app::stop_requested() && !unfinished().empty()) {
    if (!inbox.wait_for(stall, [&] { return anything_received(robots) || app::stop_requested(); })) {
      const std::string waiting = unfinished();
      throw std::runtime_error("lockstep stalled: no sample or marker from a robot or an operator within "
                               "run.discovery_timeout; still waiting for " + waiting);
    }
    for (auto& [id, r] : robots) {
      r->drain(/*lockstep=*/true);
      r->node.advance_lockstep();
    }
  }
}

void serve_realtime(Robots& robots, dds::Inbox& inbox, std::chrono::nanoseconds stall,
                    const app::RealtimeOptions& realtime) {
  const auto started_by = std::chrono::steady_clock::now() + stall;
  app::OverrunGuard guard("the netem's releases have been due before it could sleep");
  app::raise_loop_thread(realtime);
  const core::TimeNs spin = realtime.spin();
  while (!app::stop_requested()) {
    bool all_started = true, all_done = true;
    core::TimeNs wake = std::numeric_limits<core::TimeNs>::max();  // steady clock
    for (auto& [id, r] : robots) {
      r->take_run_starts();
      if (!r->node.started()) {
        all_started = all_done = false;
        continue;
      }
      if (const auto w = r->node.next_wake(app::steady_now() - r->node.epoch())) {
        all_done = false;
        wake = std::min(wake, r->node.epoch() + *w);
      }
    }
    if (all_started && all_done) return;
    if (!all_started && std::chrono::steady_clock::now() >= started_by) {
      throw std::runtime_error("no run start from robot_id " +
                               ids_where(robots, [](const Served& r) { return !r.node.started(); }) +
                               " within run.discovery_timeout");
    }
    // A release already due when the loop looks: it is behind, and will not sleep.
    const core::TimeNs now = app::steady_now();
    if (all_started && guard.check(now, wake <= now)) {
      for (auto& [id, r] : robots) r->ports.event(guard.event(now - r->node.epoch()));  // it served them all late
    }
    if (!all_started) wake = std::min(wake, now + 10'000'000);  // look for announcements
    // Asleep until `spin` before the release (or until a sample comes), then a spin to
    // it that any arrival ends: the release does not wait for the timer's wake-up latency.
    const auto ready = [&] { return anything_received(robots) || app::stop_requested(); };
    const auto sleep = std::chrono::nanoseconds(std::max<core::TimeNs>(0, wake - spin - app::steady_now()));
    if (!inbox.wait_until(dds::Inbox::Clock::now() + sleep, ready)) {
      while (app::steady_now() < wake && !ready()) {
      }
    }
    // What is due goes out before anything is taken in: a robot's release does not wait
    // for the other robots' drains (measured: about 0.7 us each, so robot 16 of 16 went
    // out 10 us later than robot 1). A sample that arrives already due goes out in the
    // second pass, right after its drain, as before.
    release_due(robots);
    for (auto& [id, r] : robots) r->drain(/*lockstep=*/false);
    release_due(robots);
  }
}

}  // namespace ddmr::netem
