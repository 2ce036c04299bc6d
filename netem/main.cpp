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
#include <memory>
#include <string>
#include <vector>

#include "app/node_app.hpp"
#include "app/steady_clock.hpp"
#include "app/summary_json.hpp"
#include "core/config/run_timing.hpp"
#include "netem_io.hpp"
#include "serve.hpp"

namespace ddmr {
namespace {

using netem::Robots;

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
        const std::vector<core::Scenario> scenarios = app::resolve_scenarios(options, more);
        const bool lockstep = scenarios.front().run.clock == core::ClockMode::kLockstep;
        for (const core::Scenario& s : scenarios) {
          if (!lockstep) core::validate_for_realtime(s);
          core::require_writable_folder(s.output, "output");
        }
        if (options.quiet) spdlog::set_level(spdlog::level::warn);
        if (!lockstep) app::check_spin(options.realtime, core::resolve_timing(scenarios.front()).sensor);
        app::enter_realtime(options.realtime, !lockstep, "netem");  // before DDS starts its threads
        const auto timeout = app::discovery_timeout(scenarios.front());

        dds::Participant participant(dds::node_participant(options, scenarios.front(), "netem"));
        dds::Inbox inbox;
        const app::StopWatch wake_on_stop([&inbox] { inbox.notify(); });
        Robots robots;
        netem::StatsPublisher stats;  // after the robots: it ends before their writers do
        for (const core::Scenario& s : scenarios) {
          robots.emplace(s.run.robot_id, std::make_unique<netem::Served>(s, participant, inbox, stats));
        }

        // The delays first (a state topic: late joiners get them), then everyone's readers.
        for (auto& [id, r] : robots) r->node.announce();
        netem::wait_for_peers(robots, timeout, lockstep);
        if (lockstep) {
          netem::serve_lockstep(robots, inbox, timeout);
        } else {
          netem::serve_realtime(robots, inbox, timeout, options.realtime);
        }

        // The final statistics (stamped at or after the end), the reports, then the flush.
        std::uint64_t foreign = 0;
        for (auto& [id, r] : robots) {
          r->ports.close();
          const core::TimeNs end = core::resolve_timing(r->node.scenario()).end;
          r->node.finish(lockstep || !r->node.started() ? end : app::steady_now() - r->node.epoch());
          const core::NetemSummary summary = r->summary();
          netem::print(summary, robots.size() > 1);
          app::write_json_file(app::netem_summary_path(r->node.scenario().output), summary);
          foreign += r->node.foreign_samples();
        }
        if (foreign > 0) {
          fmt::print("netem: ignored {} samples whose robot_id is not their partition's robot\n", foreign);
        }
        stats.close();  // the final statistics written before the flush
        if (stats.full_waits() > 0) {
          spdlog::warn("netem: the loop waited {} times for the statistics' writer (its queue was full)",
                       stats.full_waits());
        }
        const auto flush_by = std::chrono::steady_clock::now() + timeout;
        for (auto& [id, r] : robots) r->io.flush(flush_by);
        return app::stop_requested() ? 130 : 0;
      });
}

}  // namespace
}  // namespace ddmr

int main(int argc, char** argv) { return ddmr::dds::end_process(ddmr::netem_main(argc, argv)); }
