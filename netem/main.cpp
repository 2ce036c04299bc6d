// ddmr-netem: the emulated network and its constant-delay playout, for one robot or
// several (--serve: one scenario file per further robot).
//
//   ddmr/heading/raw ──► [impairment, hold tau_up]            ──► ddmr/heading/uplink   (operator)
//                    └─► [impairment, hold tau_up + tau_down] ──► ddmr/heading/loopback (robot)
//   ddmr/command/raw ──► [impairment, hold tau_down]          ──► ddmr/command/downlink (robot)
//
// Per robot: its own endpoints in its DDS partition, links, statistics, run epoch and
// files. Every decision is the core's (core/nodes/netem_node.hpp); this file serves the
// cores on one clock: lockstep (on the sources' markers) or real time (each robot on its
// own epoch; the loop sleeps until the earliest release of any robot).
#include <CLI/CLI.hpp>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "app/node_app.hpp"
#include "app/steady_clock.hpp"
#include "core/base/config_error.hpp"
#include "core/config/run_timing.hpp"
#include "netem_io.hpp"

namespace ddmr {
namespace {

using Robots = std::map<std::uint32_t, std::unique_ptr<netem::Served>>;

// The robots to serve: the --scenario one, then one per --serve file, each with the same
// command-line overrides. They share the netem's domain and clock; their robot ids and
// output folders must differ.
std::vector<core::Scenario> served_scenarios(const app::NodeOptions& options, const std::vector<std::string>& more) {
  std::vector<core::Scenario> out{app::resolve_scenario(options)};
  if (!more.empty() && options.robot_id) {
    throw core::ConfigError("--robot-id", "cannot be combined with --serve: each scenario names its robot_id");
  }
  if (!more.empty() && options.output) {
    throw core::ConfigError("--output", "cannot be combined with --serve: each scenario names its output folder");
  }
  std::set<std::uint32_t> ids{out.front().run.robot_id};
  std::set<std::string> outputs{out.front().output};
  for (const std::string& path : more) {
    app::NodeOptions o = options;
    o.scenario_path = path;
    core::Scenario s = app::resolve_scenario(o);
    if (s.run.clock != out.front().run.clock) {
      throw core::ConfigError("run.clock", path + " runs on another clock than " + options.scenario_path);
    }
    if (!ids.insert(s.run.robot_id).second) {
      throw core::ConfigError("run.robot_id", path + " serves robot_id " + std::to_string(s.run.robot_id) +
                                                  ", which another scenario of this netem serves already");
    }
    if (!outputs.insert(s.output).second) {
      throw core::ConfigError("output", path + " writes to " + s.output + ", as another scenario of this netem");
    }
    out.push_back(std::move(s));
  }
  return out;
}

bool anything_received(const Robots& robots) {
  for (const auto& [id, r] : robots) {
    if (r->io.anything_received()) return true;
  }
  return false;
}

std::string ids_where(const Robots& robots, bool (*pred)(const netem::Served&)) {
  std::string ids;
  for (const auto& [id, r] : robots) {
    if (pred(*r)) ids += (ids.empty() ? "" : ", ") + std::to_string(id);
  }
  return ids;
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

void serve_realtime(Robots& robots, dds::Inbox& inbox, std::chrono::nanoseconds stall) {
  const auto started_by = std::chrono::steady_clock::now() + stall;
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
                               ids_where(robots, [](const netem::Served& r) { return !r.node.started(); }) +
                               " within run.discovery_timeout");
    }
    if (!all_started) wake = std::min(wake, app::steady_now() + 10'000'000);  // look for announcements
    const auto sleep = std::chrono::nanoseconds(std::max<core::TimeNs>(0, wake - app::steady_now()));
    inbox.wait_until(dds::Inbox::Clock::now() + sleep, [&] { return anything_received(robots) || app::stop_requested(); });
    for (auto& [id, r] : robots) {
      r->drain(/*lockstep=*/false);
      if (!r->node.started()) continue;
      const core::TimeNs epoch = r->node.epoch();
      r->node.advance_realtime(app::steady_now() - epoch, [epoch] { return app::steady_now() - epoch; });
    }
  }
}

int netem_main(int argc, char** argv) {
  app::NodeOptions options;
  std::vector<std::string> more;
  return app::run_node(
      "netem", argc, argv, "ddmr-netem: the emulated network and its constant-delay playout",
      [&](CLI::App& cli) {
        app::add_node_options(cli, options);
        cli.add_option("--serve", more, "also serve the robot of this scenario file (repeatable; one per robot)");
      },
      [&] {
        const std::vector<core::Scenario> scenarios = served_scenarios(options, more);
        const bool lockstep = scenarios.front().run.clock == core::ClockMode::kLockstep;
        for (const core::Scenario& s : scenarios) {
          if (!lockstep) core::validate_for_realtime(s);
          core::require_writable_folder(s.output, "output");
        }
        if (options.quiet) spdlog::set_level(spdlog::level::warn);
        const auto timeout = app::discovery_timeout(scenarios.front());

        dds::Participant participant(dds::node_participant(options, scenarios.front(), "netem"));
        dds::Inbox inbox;
        const app::StopWatch wake_on_stop([&inbox] { inbox.notify(); });
        Robots robots;
        for (const core::Scenario& s : scenarios) {
          robots.emplace(s.run.robot_id, std::make_unique<netem::Served>(s, participant, inbox));
        }

        // The delays first (a state topic: late joiners get them), then everyone's readers.
        for (auto& [id, r] : robots) r->node.announce();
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
        if (lockstep) {
          serve_lockstep(robots, inbox, timeout);
        } else {
          serve_realtime(robots, inbox, timeout);
        }

        // The final statistics (stamped at or after the end), the reports, then the flush.
        std::uint64_t foreign = 0;
        for (auto& [id, r] : robots) {
          r->ports.close();
          const core::TimeNs end = core::resolve_timing(r->node.scenario()).end;
          r->node.finish(lockstep || !r->node.started() ? end : app::steady_now() - r->node.epoch());
          netem::print(r->summary(), robots.size() > 1);
          foreign += r->node.foreign_samples();
        }
        if (foreign > 0) {
          fmt::print("netem: ignored {} samples whose robot_id is not their partition's robot\n", foreign);
        }
        const auto flush_by = std::chrono::steady_clock::now() + timeout;
        for (auto& [id, r] : robots) r->io.flush(flush_by);
        return app::stop_requested() ? 130 : 0;
      });
}

}  // namespace
}  // namespace ddmr

int main(int argc, char** argv) { return ddmr::dds::end_process(ddmr::netem_main(argc, argv)); }
