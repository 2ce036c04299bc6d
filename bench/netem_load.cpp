// bench_netem_load: stands in for N robots and their operators in one process, so that a
// benchmark measures the netem alone (bench/netem_robots.sh). For robot ids 1..N it waits
// for the netem's link configuration, announces one run for all, and then every sensor
// period writes each robot's heading sample and command, stamped on the run clock, while
// reading what the netem releases. The netem reports the release error per robot and link.
//   bench_netem_load --scenario S --robots N [--domain D] [--duration SECONDS]
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <set>
#include <vector>

#include "app/node_app.hpp"
#include "app/steady_clock.hpp"
#include "dds/conversions.hpp"
#include "dds/node_support.hpp"
#include "dds/participant.hpp"

namespace ddmr {
namespace {

using core::TimeNs;

int load_main(int argc, char** argv) {
  app::NodeOptions options;
  std::uint32_t robots = 1;
  return app::run_node(
      "bench_netem_load", argc, argv, "bench_netem_load: N synthetic robots and operators for one netem",
      [&](CLI::App& cli) {
        app::add_node_options(cli, options);
        cli.add_option("--robots", robots, "robot ids 1..N")->check(CLI::Range(1u, 32u));
      },
      [&] {
        const core::Scenario s = app::resolve_scenario(options);
        const auto timeout = app::discovery_timeout(s);
        dds::Participant participant(dds::node_participant(options, s, "bench-load"));
        dds::Inbox inbox;
        dds::Reader<::ddmr::LinkConfigPubSubType> configs(participant, dds::topic::kLinkConfig, inbox);
        dds::Reader<::ddmr::HeadingSamplePubSubType> uplink(participant, dds::topic::kHeadingUplink, inbox);
        dds::Reader<::ddmr::HeadingSamplePubSubType> loopback(participant, dds::topic::kHeadingLoopback, inbox);
        dds::Reader<::ddmr::CommandPubSubType> downlink(participant, dds::topic::kCommandDownlink, inbox);
        dds::Writer<::ddmr::HeadingSamplePubSubType> heading(participant, dds::topic::kHeadingRaw);
        dds::Writer<::ddmr::CommandPubSubType> command(participant, dds::topic::kCommandRaw);
        dds::Writer<::ddmr::RunStartPubSubType> run_start(participant, dds::topic::kRunStart);
        const app::StopWatch wake_on_stop([&inbox] { inbox.notify(); });

        // Every robot's link configuration, i.e. a netem serving all of them.
        std::set<std::uint32_t> configured;
        std::vector<::ddmr::LinkConfig> batch;
        const auto deadline = dds::Inbox::Clock::now() + timeout;
        while (configured.size() < robots && !app::stop_requested()) {
          if (!inbox.wait_until(deadline, [&] { return configs.available() > 0 || app::stop_requested(); })) {
            throw std::runtime_error("the netem did not announce all " + std::to_string(robots) +
                                     " robots within run.discovery_timeout");
          }
          configs.take(batch);
          for (const auto& c : batch) {
            if (c.robot_id() >= 1 && c.robot_id() <= robots) configured.insert(c.robot_id());
          }
        }
        if (!dds::wait_for_peers(timeout, app::stop_flag(), 1, heading, command, uplink, loopback, downlink)) {
          throw std::runtime_error("the netem did not match within run.discovery_timeout");
        }
        const TimeNs period = core::period_from_rate(s.rates.sensor, "rates.sensor");
        const TimeNs duration = core::seconds_to_ns(s.duration, "duration");
        const TimeNs epoch = app::steady_now() + core::seconds_to_ns(s.run.start_delay, "run.start_delay");
        for (std::uint32_t id = 1; id <= robots; ++id) {
          ::ddmr::RunStart start;
          start.robot_id(id);
          start.epoch_ns(epoch);
          start.duration_ns(duration);
          run_start.write(start);
        }
        const core::HeadingSample rest = core::resting_heading(s);
        std::vector<::ddmr::HeadingSample> h;
        std::vector<::ddmr::Command> c;
        std::uint64_t seq = 0, received = 0;
        for (TimeNs t = 0; t < duration && !app::stop_requested(); t += period) {
          app::sleep_until(epoch + t);
          ++seq;
          for (std::uint32_t id = 1; id <= robots; ++id) {
            heading.write(dds::to_wire(id, seq, t, rest));
            ::ddmr::Command w;
            w.robot_id(id);
            w.seq(seq);
            w.stamp_ns(t);
            w.w1(s.operating_point.linear_velocity);
            w.heading_stamp_ns(-1);
            command.write(w);
          }
          received += uplink.take(h) + loopback.take(h) + downlink.take(c);
        }
        std::printf("bench_netem_load: %u robots, %llu periods, %llu samples back\n", robots,
                    static_cast<unsigned long long>(seq), static_cast<unsigned long long>(received));
        return app::stop_requested() ? 130 : 0;
      });
}

}  // namespace
}  // namespace ddmr

int main(int argc, char** argv) { return ddmr::dds::end_process(ddmr::load_main(argc, argv)); }
