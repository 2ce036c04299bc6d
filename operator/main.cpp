// ddmr-operator: the outer model-matching layer, its precompensator and the recorder.
//
//   ddmr/heading/uplink ──► [hold tau_up] ──► outer layer + precompensator ──► ddmr/command/raw
//   command schedule (w1, r) of the scenario ─┘                           └──► ddmr/telemetry/operator
//   ddmr/link_config (netem) ──► tau adopted; tau >= tau_max refused unless --force ──► ddmr/design
//   recorder: ddmr/telemetry/*, ddmr/netem/stats, ddmr/events, ddmr/timing ──► CSV files, run.csv, summary
// Every decision is the core's (core/nodes/operator_node.hpp, core/nodes/agreement.hpp);
// this file wires it to DDS, the recorder and the clock.
#include <CLI/CLI.hpp>
#include <filesystem>
#include <fstream>
#include <memory>

#include "app/clock_driver.hpp"
#include "app/node_app.hpp"
#include "app/steady_clock.hpp"
#include "core/config/scenario_yaml.hpp"
#include "core/nodes/agreement.hpp"
#include "operator_io.hpp"
#include "run_summary.hpp"

namespace ddmr {
namespace {

int operator_main(int argc, char** argv) {
  app::NodeOptions options;
  bool force = false;
  bool record_all = false;
  return app::run_node(
      "operator", argc, argv, "ddmr-operator: the outer model-matching layer, its precompensator and the recorder",
      [&](CLI::App& cli) {
        app::add_node_options(cli, options);
        cli.add_flag("--force", force, "engage even when tau >= tau_max (the loop is then unstable)");
        cli.add_flag("--record-all", record_all,
                     "also record every heading and command sample, link configuration, design and marker");
      },
      [&] {
        core::Scenario scenario = app::resolve_scenario(options);
        const bool realtime = scenario.run.clock == core::ClockMode::kRealTime;
        if (realtime) core::validate_for_realtime(scenario);  // our own delays now, the adopted ones below
        // Our own tau and output at once, not only after a netem answered or the run engaged.
        if (!force) core::refuse_tau_beyond_tau_max(scenario, "the scenario's", "use --force to engage anyway");
        core::require_writable_folder(scenario.output, "output");
        if (options.quiet) spdlog::set_level(spdlog::level::warn);
        if (realtime) app::check_spin(options.realtime, core::resolve_timing(scenario).outer);
        app::enter_realtime(options.realtime, realtime, "operator");  // before DDS starts its threads
        const std::uint32_t id = scenario.run.robot_id;
        const auto timeout = app::discovery_timeout(scenario);

        dds::Participant participant(dds::node_participant(options, scenario, "operator"));
        op::Endpoints io(participant);
        const app::StopWatch wake_on_stop([&io] { io.inbox.notify(); });

        // The netem's delays, then our design for the robot to check, then everyone's readers.
        const auto link = dds::await_state(participant, dds::topic::kLinkConfig, io.link_config, io.inbox, id, timeout,
                                           "link configuration", "netem");
        if (!link) return 130;
        core::adopt_links_as_operator(scenario, dds::from_wire(*link), force);
        if (realtime) core::validate_for_realtime(scenario);
        const core::RunTiming timing = core::resolve_timing(scenario);  // with the adopted delays
        io.design.write(dds::to_wire(core::announce_design(scenario)));
        // In lockstep the netem must read our markers from the first one on (the robot reads
        // them too): a marker sent before its reader matched is lost, and the run stalls.
        if (!dds::wait_for_peers(timeout, app::stop_flag(), 1, io.command, io.step_markers, io.uplink) ||
            (!realtime && !dds::wait_for_peers(timeout, app::stop_flag(), 2, io.step_markers))) {
          throw std::runtime_error("the netem (in lockstep, and the robot) did not match the operator's topics within "
                                   "run.discovery_timeout");
        }
        // Real time: the robot's announcement of the run, checked against what we adopted;
        // a run already under way is joined at the next tick, with records of its own.
        std::optional<core::RunStart> start;
        core::TimeNs join = 0;
        if (realtime) {
          const auto wire = dds::await_state(participant, dds::topic::kRunStart, io.run_start, io.inbox, id, timeout,
                                             "run start", "robot");
          if (!wire) return 130;
          start = dds::from_wire(*wire);
          core::check_run_start(scenario, *start);
          join = core::operator_join(*start, app::steady_now(), timing.outer);
          if (join > 0) scenario.output += "/joined-" + std::to_string(join / 1'000'000) + "ms";
        }
        std::filesystem::create_directories(scenario.output);
        { std::ofstream(scenario.output + "/scenario.yaml") << core::to_yaml(scenario); }
        op::Recorder recorder(scenario, scenario.output);
        std::unique_ptr<op::SampleTap> tap;
        if (record_all) {
          tap = std::make_unique<op::SampleTap>(participant, scenario.output, id);
          tap->record(*link);
          if (start) tap->record(dds::to_wire(*start));
        }

        op::Ports ports(io, recorder, id);
        core::OperatorNode node(scenario, ports, join);
        op::Drain drain(io, node, recorder, tap.get(), id);
        const auto run_now = [&]() -> std::optional<core::TimeNs> {
          return start ? std::optional<core::TimeNs>(app::steady_now() - start->epoch) : std::nullopt;
        };
        const app::NodeTransport transport{
            [&](std::optional<core::TimeNs> now) { drain(now); },
            [&](std::chrono::nanoseconds t) {
              return io.inbox.wait_for(t, [&] { return io.anything_received() || app::stop_requested(); });
            },
            [&] {
              return "the netem's uplink markers did not come within run.discovery_timeout (" +
                     core::describe(node.uplink()) + ")";
            }};

        node.announce_forced_engagement();
        if (join > 0) {
          ports.event(core::Event{join, core::Severity::kWarning, "joined",
                                  "operator joined the run in progress at t = " +
                                      std::to_string(core::to_seconds(join)) + " s; its records are in " +
                                      scenario.output});
        }
        const auto wall_start = std::chrono::steady_clock::now();
        std::optional<core::LoopTiming::Report> loop_timing;
        if (realtime) {
          node.catch_up();
          op::RecordThread records(recorder, tap.get(), [&] { drain.records(); });
          ports.record_through(&records);
          drain.record_through(&records);
          loop_timing = app::run_realtime(node, start->epoch, transport, options.realtime,
                                          [&](const core::Event& e) { ports.event(e); });
          ports.record_through(nullptr);
          drain.record_through(nullptr);
          records.stop();  // the recorder is this thread's again
        } else {
          app::run_lockstep(node, transport, timeout);
        }

        // The records: until the robot's telemetry is complete, then the netem's final statistics.
        const std::uint64_t expected = static_cast<std::uint64_t>((timing.end + timing.record - 1) / timing.record -
                                                                  (join + timing.record - 1) / timing.record);
        const auto drain_all = [&] { drain(run_now()); };
        if (!op::record_until(io, drain_all, timeout, [&] { return recorder.robot_rows() >= expected; })) {
          spdlog::warn("operator: recorded {} of {} robot telemetry rows", recorder.robot_rows(), expected);
        }
        const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
        op::record_until(io, drain_all, timeout, [&] { return recorder.has_final_stats(timing.end); });
        recorder.close();
        if (tap) tap->close();
        op::write_summary(scenario, recorder, op::summary(node, io, loop_timing), wall);
        io.flush(timeout);
        return app::stop_requested() ? 130 : 0;
      });
}

}  // namespace
}  // namespace ddmr

int main(int argc, char** argv) { return ddmr::dds::end_process(ddmr::operator_main(argc, argv)); }
