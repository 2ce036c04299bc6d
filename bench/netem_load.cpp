// bench_netem_load: stands in for N robots and their operators in one process, so that a
// benchmark measures the netem alone (bench/netem_robots.sh). For robot ids 1..N it waits
// for the netem's link configuration, announces one run for all, and then every sensor
// period writes each robot's heading sample and command, stamped on the run clock, while
// reading what the netem releases. Each robot's endpoints are in its partition, as the
// robot's and operator's would be. The netem reports the release error per robot and link.
// --phases: `aligned` (the default) starts every robot's run at one instant, so that all
// sample at once: the worst case for the netem, whose releases of one instant go out one
// after another. `spread` starts robot k (of N) k/N of a sensor period later, as robots
// started independently would be spread over the period.
//   bench_netem_load --scenario S --robots N [--phases aligned|spread] [--domain D] [--duration SECONDS]
#include <fmt/format.h>
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "app/node_app.hpp"
#include "core/config/run_timing.hpp"
#include "app/steady_clock.hpp"
#include "dds/conversions.hpp"
#include "dds/node_support.hpp"
#include "dds/participant.hpp"

namespace ddmr {
namespace {

using core::TimeNs;

// One synthetic robot and its operator: their endpoints, in the robot's partition.
struct SyntheticRobot {
  SyntheticRobot(dds::Participant& p, std::uint32_t robot_id, dds::Inbox& inbox)
      : id(robot_id),
        configs(p, dds::robot_partition(id), dds::topic::kLinkConfig, inbox),
        uplink(p, dds::robot_partition(id), dds::topic::kHeadingUplink, inbox),
        loopback(p, dds::robot_partition(id), dds::topic::kHeadingLoopback, inbox),
        downlink(p, dds::robot_partition(id), dds::topic::kCommandDownlink, inbox),
        heading(p, dds::robot_partition(id), dds::topic::kHeadingRaw),
        command(p, dds::robot_partition(id), dds::topic::kCommandRaw),
        run_start(p, dds::robot_partition(id), dds::topic::kRunStart) {}
  std::uint32_t id;
  dds::Reader<::ddmr::LinkConfigPubSubType> configs;
  dds::Reader<::ddmr::HeadingSamplePubSubType> uplink;
  dds::Reader<::ddmr::HeadingSamplePubSubType> loopback;
  dds::Reader<::ddmr::CommandPubSubType> downlink;
  dds::Writer<::ddmr::HeadingSamplePubSubType> heading;
  dds::Writer<::ddmr::CommandPubSubType> command;
  dds::Writer<::ddmr::RunStartPubSubType> run_start;
};

int load_main(int argc, char** argv) {
  app::NodeOptions options;
  // Not SCHED_FIFO by default: 16 synthetic robots overload their core, and a FIFO load
  // that never sleeps starved that core, and with the netem on the other, the whole
  // 2-core host (measured: bench/run.sh hung for 15 min, `ps` with it).
  options.realtime.priority = 0;
  std::uint32_t robots = 1;
  std::string phases = "aligned";
  return app::run_node(
      "bench_netem_load", argc, argv, "bench_netem_load: N synthetic robots and operators for one netem",
      [&](CLI::App& cli) {
        app::add_node_options(cli, options);
        cli.add_option("--robots", robots, "robot ids 1..N")->check(CLI::Range(1u, 32u));
        cli.add_option("--phases", phases, "aligned: every robot samples at the same instants; spread: robot k of N "
                                           "k/N of a period later")
            ->check(CLI::IsMember({"aligned", "spread"}));
      },
      [&] {
        const core::Scenario s = app::resolve_scenario(options);
        const auto timeout = app::discovery_timeout(s);
        // --cpu and the memory lock as for a node (before DDS starts its threads, which
        // inherit them); the scheduler stays the normal one unless --rt-priority asks.
        app::enter_realtime(options.realtime, true, "bench_netem_load");
        dds::Participant participant(dds::node_participant(options, s, "bench-load"));
        dds::Inbox inbox;
        std::vector<std::unique_ptr<SyntheticRobot>> fleet;
        for (std::uint32_t id = 1; id <= robots; ++id) {
          fleet.push_back(std::make_unique<SyntheticRobot>(participant, id, inbox));
        }
        const app::StopWatch wake_on_stop([&inbox] { inbox.notify(); });

        // Every robot's link configuration, i.e. a netem serving all of them.
        std::set<std::uint32_t> configured;
        std::vector<::ddmr::LinkConfig> batch;
        const auto deadline = dds::Inbox::Clock::now() + timeout;
        const auto any_config = [&] {
          for (const auto& r : fleet) {
            if (r->configs.available() > 0) return true;
          }
          return false;
        };
        while (configured.size() < robots && !app::stop_requested()) {
          if (!inbox.wait_until(deadline, [&] { return any_config() || app::stop_requested(); })) {
            throw std::runtime_error("the netem did not announce all " + std::to_string(robots) +
                                     " robots within run.discovery_timeout");
          }
          for (const auto& r : fleet) {
            r->configs.take(batch);
            for (const auto& c : batch) {
              if (c.robot_id() == r->id) configured.insert(c.robot_id());
            }
          }
        }
        for (const auto& r : fleet) {
          if (!dds::wait_for_peers(timeout, app::stop_flag(), 1, r->heading, r->command, r->uplink, r->loopback,
                                   r->downlink)) {
            throw std::runtime_error("the netem did not match robot " + std::to_string(r->id) +
                                     "'s topics within run.discovery_timeout");
          }
        }
        const core::RunTiming timing = core::resolve_timing(s);
        const TimeNs period = timing.sensor;
        const TimeNs duration = timing.end;
        // Robot k's run clock starts at epochs[k]; in order of k, so that one pass over
        // the fleet per period writes in time order.
        const TimeNs first_epoch = app::steady_now() + timing.start_delay;
        std::vector<TimeNs> epochs;
        for (std::uint32_t k = 0; k < robots; ++k) {
          epochs.push_back(first_epoch + (phases == "spread" ? period * k / robots : 0));
          fleet[k]->run_start.write(dds::to_wire(core::RunStart{fleet[k]->id, epochs[k], duration, 0, 0}));
        }
        const core::HeadingSample rest = core::resting_heading(s);
        std::vector<::ddmr::HeadingSample> h;
        std::vector<::ddmr::Command> c;
        std::uint64_t seq = 0, received = 0;
        for (TimeNs t = 0; t < duration && !app::stop_requested(); t += period) {
          ++seq;
          for (std::uint32_t k = 0; k < robots; ++k) {
            SyntheticRobot& r = *fleet[k];
            app::sleep_until(epochs[k] + t);  // returns at once for the robots of one instant
            r.heading.write(dds::to_wire(core::HeadingMessage{r.id, seq, t, rest}));
            core::CommandMessage command{r.id, seq, t, {}, 0.0, 0.0, 0.0};
            command.command.w1 = s.operating_point.linear_velocity;
            r.command.write(dds::to_wire(command));
            received += r.uplink.take(h) + r.loopback.take(h) + r.downlink.take(c);
          }
        }
        fmt::print("bench_netem_load: {} robots, {} periods, {} samples back\n", robots, seq, received);
        return app::stop_requested() ? 130 : 0;
      });
}

}  // namespace
}  // namespace ddmr

int main(int argc, char** argv) { return ddmr::dds::end_process(ddmr::load_main(argc, argv)); }
