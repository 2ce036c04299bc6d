// ddmr-robot: the simulated robot with its on-board two-layer controller.
//
//   ddmr/heading/loopback ──► [hold tau = tau_up + tau_down] ──┐
//   ddmr/command/downlink ──► [hold tau_down] ─────────────────┴─► layers 1+2 ─► plant
//                                                     plant ─► sensor ─► ddmr/heading/raw
//                                                     plant ─► ddmr/telemetry/robot
// Before it engages: tau from the netem's ddmr/link_config; the operator's ddmr/design
// must equal the design the robot derives itself, or it refuses. Every decision is the
// core's (core/nodes/robot_node.hpp); this file wires it to DDS and to the clock.
#include <CLI/CLI.hpp>

#include "app/clock_driver.hpp"
#include "app/node_app.hpp"
#include "app/steady_clock.hpp"
#include "app/summary_json.hpp"
#include "core/nodes/agreement.hpp"
#include "robot_io.hpp"

namespace ddmr {
namespace {

int robot_main(int argc, char** argv) {
  app::NodeOptions options;
  return app::run_node(
      "robot", argc, argv, "ddmr-robot: the simulated robot and its on-board controller",
      [&](CLI::App& cli) { app::add_node_options(cli, options); },
      [&] {
        // Configuration (the real-time rules on our own delays now, again once adopted).
        core::Scenario scenario = app::resolve_scenario(options);
        const bool realtime = scenario.run.clock == core::ClockMode::kRealTime;
        if (realtime) core::validate_for_realtime(scenario);
        if (options.quiet) spdlog::set_level(spdlog::level::warn);
        if (realtime) app::check_spin(options.realtime, core::resolve_timing(scenario).sensor);
        app::enter_realtime(options.realtime, realtime, "robot");  // before DDS starts its threads
        const std::uint32_t id = scenario.run.robot_id;
        const auto timeout = app::discovery_timeout(scenario);
        core::require_writable_folder(scenario.output, "output");

        // DDS. Deadlines only mean something on the steady clock.
        dds::Participant participant(dds::node_participant(options, scenario, "robot"));
        robot::Endpoints io(participant, realtime ? std::optional<std::chrono::nanoseconds>(core::seconds_to_ns(
                                                        scenario.safety.watchdog.overdue_after, "overdue_after"))
                                                  : std::nullopt);
        const app::StopWatch wake_on_stop([&io] { io.inbox.notify(); });

        // Peers: the netem's delays, then the operator's design, then everyone's readers.
        const auto link = dds::await_state(participant, dds::topic::kLinkConfig, io.link_config, io.inbox, id, timeout,
                                           "link configuration", "netem");
        if (!link) return 130;
        const core::LinkConfig config = dds::from_wire(*link);
        core::adopt_links_as_robot(scenario, config);
        if (realtime) core::validate_for_realtime(scenario);
        const auto design = dds::await_state(participant, dds::topic::kDesign, io.design, io.inbox, id, timeout,
                                             "design parameters", "operator");
        if (!design) return 130;
        if (const auto mismatch = core::design_mismatch(scenario, dds::from_wire(*design))) throw *mismatch;
        // In lockstep the netem must read our markers from the first one on (the operator
        // reads them too): a marker sent before its reader matched is lost, and the run stalls.
        if (!dds::wait_for_peers(timeout, app::stop_flag(), 1, io.heading, io.step_markers, io.telemetry, io.loopback,
                                 io.downlink) ||
            (!realtime && !dds::wait_for_peers(timeout, app::stop_flag(), 2, io.step_markers))) {
          throw std::runtime_error("netem and operator did not match the robot's topics within run.discovery_timeout");
        }

        // A real-time run in progress (the netem announces it) is joined, not restarted.
        const core::RobotStart start = realtime ? core::robot_start(scenario, config, app::steady_now())
                                                : core::RobotStart{};
        robot::Ports ports(io, id, robot::log_path(scenario.output, start.join), core::resolve_timing(scenario).record);
        core::RobotNode node(scenario, ports, start.join);
        robot::Drain drain(io, node, id);
        const app::NodeTransport transport{
            [&](std::optional<core::TimeNs> now) { drain(now); },
            [&](std::chrono::nanoseconds t) {
              return io.inbox.wait_for(t, [&] { return io.anything_received() || app::stop_requested(); });
            },
            [&] {
              return "the netem's markers did not come within run.discovery_timeout (loop-back: " +
                     core::describe(node.loopback()) + "; commands: " + core::describe(node.downlink()) + ")";
            }};

        node.announce_engagement();
        std::uint64_t waits = 0;
        std::optional<core::LoopTiming::Report> timing;
        if (realtime) {
          io.run_start.write(dds::to_wire(core::RunStart{id, start.epoch, node.end(), config.tau_up, config.tau_down}));
          timing = app::run_realtime(node, start.epoch, transport, options.realtime,
                                     [&](const core::Event& e) { ports.event(e); });
          if (timing->samples > 0) io.timing.write(dds::to_wire(id, dds::TimingNode::kRobot, *timing));
        } else {
          waits = app::run_lockstep(node, transport, timeout);
        }
        node.finish();
        ports.close();
        const core::RobotSummary summary = robot::summary(node, io, ports, waits, timing);
        robot::print(summary);
        app::write_json_file(app::robot_summary_path(scenario.output, start.join), summary);
        io.flush("robot", timeout);
        return app::stop_requested() ? 130 : 0;
      });
}

}  // namespace
}  // namespace ddmr

int main(int argc, char** argv) { return ddmr::dds::end_process(ddmr::robot_main(argc, argv)); }
