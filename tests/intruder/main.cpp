// ddmr-intruder: a test tool that plays an outsider on the domain of a running real-time
// run and tries to steer the robot: it forges well-formed commands and headings on every
// command and heading topic of one robot, each a genuine sample's copy stamped just after
// it, with a wrong value (w1 = 1.5 m/s, w~2 + 0.5 rad; phi + 0.5 rad):
//
//   ddmr/run_start, ddmr/command/raw, ddmr/heading/raw ──► (whatever it may read) newest stamps
//   forged commands ──► ddmr/command/raw (netem) and ddmr/command/downlink (robot)
//   forged headings ──► ddmr/heading/raw (netem), ddmr/heading/loopback (robot),
//                       ddmr/heading/uplink (operator)
//
// What it cannot read (a secure run it has no permission for) it guesses: stamps from its
// own start, every sensor period. Without credentials it joins as a plain participant;
// with --security it uses the credentials given (e.g. the observer's, which grant no
// writes: DDS-Security must then refuse its writers).
//
// --duplicate-raw-commands: instead, only copies of the operator's raw commands with the
// very same stamp (and the wrong values): the netem must count each as a duplicate offer
// and relay the operator's payload, never replace it.
//
// It forges until shortly before the run's announced end (or --duration), waits for the
// run's processes to leave, then prints one line per topic: "intruder: ddmr/command/downlink:
// 1234 forged, at most 1 reader(s) matched" (or "refused by DDS" when DDS would not make
// the writer). Exit status: 0 when it ran, 2 on bad input, 130 on SIGINT/SIGTERM.
#include <fmt/format.h>
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "app/node_app.hpp"
#include "app/steady_clock.hpp"
#include "core/base/config_error.hpp"
#include "dds/node_support.hpp"
#include "dds/participant.hpp"

namespace ddmr {
namespace {

using core::TimeNs;

constexpr TimeNs kStopBeforeEnd = 300'000'000;                    // [ns] forging ends before the run's end
constexpr std::chrono::seconds kWaitForPeersToLeave{30};          // then it waits for the run's processes to go

// A writer DDS may refuse to make (DDS-Security: no permission); then it stays empty.
template <class PubSubType>
struct ForgedTopic {
  ForgedTopic(dds::Participant& p, const dds::TopicSpec<PubSubType>& spec) : name(p.topic_name(spec)) {
    try {
      writer = std::make_unique<dds::Writer<PubSubType>>(p, spec);
    } catch (const dds::DdsError&) {
      writer.reset();
    }
  }
  void write(const typename PubSubType::type& sample) {
    if (!writer) return;
    peak_matched = std::max(peak_matched, writer->matched());
    if (writer->write(sample)) ++forged;
  }
  std::size_t matched() const { return writer ? writer->matched() : 0; }
  void print() const {
    if (!writer) {
      fmt::print("intruder: {}: refused by DDS\n", name);
      return;
    }
    fmt::print("intruder: {}: {} forged, at most {} reader(s) matched\n", name, forged, peak_matched);
  }
  std::string name;
  std::unique_ptr<dds::Writer<PubSubType>> writer;
  std::uint64_t forged = 0;
  std::size_t peak_matched = 0;  // readers of other participants, the most seen at a write
};

// A reader DDS may refuse to make; an empty one reads nothing.
template <class PubSubType>
std::unique_ptr<dds::Reader<PubSubType>> try_reader(dds::Participant& p, const dds::TopicSpec<PubSubType>& spec,
                                                     dds::Inbox& inbox) {
  try {
    return std::make_unique<dds::Reader<PubSubType>>(p, spec, inbox);
  } catch (const dds::DdsError&) {
    return nullptr;
  }
}

template <class PubSubType>
void take(const std::unique_ptr<dds::Reader<PubSubType>>& reader, std::vector<typename PubSubType::type>& out) {
  out.clear();
  if (reader) reader->take(out);
}

template <class PubSubType>
std::size_t matched(const std::unique_ptr<dds::Reader<PubSubType>>& reader) {
  return reader ? reader->matched() : 0;
}

int run(int argc, char** argv) {
  app::NodeOptions options;
  bool duplicates_only = false;
  return app::run_node(
      "intruder", argc, argv,
      "ddmr-intruder: forges commands and headings on every command and heading topic of a running real-time run "
      "(a test tool)",
      [&](CLI::App& cli) {
        app::add_node_options(cli, options);
        cli.add_flag("--duplicate-raw-commands", duplicates_only,
                     "only same-stamp copies of the operator's raw commands, with wrong values");
      },
      [&]() -> int {
        const core::Scenario scenario = app::resolve_scenario(options);
        if (scenario.run.clock != core::ClockMode::kRealTime)
          throw core::ConfigError("run.clock", "ddmr-intruder needs the real-time clock");
        const std::uint32_t id = scenario.run.robot_id;
        const TimeNs period = core::period_from_rate(scenario.rates.sensor, "rates.sensor");
        const TimeNs end = core::seconds_to_ns(scenario.duration, "duration");

        dds::Participant participant(dds::node_participant(options, scenario, "intruder"));
        dds::Inbox inbox;
        auto run_start = try_reader(participant, dds::topic::kRunStart, inbox);
        auto raw_commands = try_reader(participant, dds::topic::kCommandRaw, inbox);
        auto raw_headings = try_reader(participant, dds::topic::kHeadingRaw, inbox);
        ForgedTopic<CommandPubSubType> command_raw(participant, dds::topic::kCommandRaw);
        ForgedTopic<CommandPubSubType> command_downlink(participant, dds::topic::kCommandDownlink);
        ForgedTopic<HeadingSamplePubSubType> heading_raw(participant, dds::topic::kHeadingRaw);
        ForgedTopic<HeadingSamplePubSubType> heading_loopback(participant, dds::topic::kHeadingLoopback);
        ForgedTopic<HeadingSamplePubSubType> heading_uplink(participant, dds::topic::kHeadingUplink);

        const auto forge_command = [&](::ddmr::Command c) {
          if (!duplicates_only) c.stamp_ns(c.stamp_ns() + 1000);  // just after: the newest the hold finds
          c.w1(1.5);
          c.w2_tilde(c.w2_tilde() + 0.5);
          command_raw.write(c);
          if (!duplicates_only) command_downlink.write(c);
        };
        const auto forge_heading = [&](::ddmr::HeadingSample h) {
          if (duplicates_only) return;
          h.stamp_ns(h.stamp_ns() + 1000);
          h.phi(h.phi() + 0.5);
          heading_raw.write(h);
          heading_loopback.write(h);
          heading_uplink.write(h);
        };

        // The run's epoch if it can be read; else its own start. Forging stops a little
        // before the run's announced end (or at --duration): then the processes leave
        // while the intruder writes nothing. Fast DDS 2.9.1 can deadlock a writer whose
        // reader leaves while it sends (deploy/dds/profiles.xml, telemetry), and this
        // tool must not be what hangs a test.
        TimeNs epoch = app::steady_now();
        TimeNs stop_at = app::steady_now() + end;
        std::vector<::ddmr::RunStart> starts;
        std::vector<::ddmr::Command> commands;
        std::vector<::ddmr::HeadingSample> headings;
        std::vector<::ddmr::Command> held_back;  // --duplicate-raw-commands: copies due next period
        for (TimeNs next = app::steady_now(); next < stop_at && !app::stop_requested(); next += period) {
          app::sleep_until(next);
          take(run_start, starts);
          for (const auto& s : starts) {
            if (s.robot_id() != id) continue;
            epoch = s.epoch_ns();
            stop_at = std::min(stop_at, epoch + s.duration_ns() - kStopBeforeEnd);
          }
          take(raw_commands, commands);
          take(raw_headings, headings);
          // Genuine stamps lie on the period's grid; off-grid ones are our own forgeries,
          // which our readers get back too (as are our same-stamp ones: w1 = 1.5 m/s).
          // Same-stamp copies go out one period after the genuine command was read, so that
          // the netem surely has the genuine one first (the rule under test is "the first
          // offer of a stamp stands").
          for (const auto& c : held_back) forge_command(c);
          held_back.clear();
          for (const auto& c : commands) {
            if (c.stamp_ns() % period != 0 || c.w1() == 1.5) continue;
            if (duplicates_only) {
              held_back.push_back(c);
            } else {
              forge_command(c);
            }
          }
          for (const auto& h : headings) {
            if (h.stamp_ns() % period == 0) forge_heading(h);
          }
          if (commands.empty() && headings.empty() && !duplicates_only) {  // nothing genuine to copy: guess
            const TimeNs t = (app::steady_now() - epoch) / period * period;
            ::ddmr::Command c;
            c.robot_id(id);
            c.stamp_ns(t);
            c.heading_stamp_ns(-1);
            forge_command(c);
            ::ddmr::HeadingSample h;
            h.robot_id(id);
            h.stamp_ns(t);
            forge_heading(h);
          }
        }
        // Outlive the run's processes, so that none of them sees our endpoints leave.
        dds::detail::poll_until(kWaitForPeersToLeave, [&] {
          return app::stop_requested() ||
                 command_raw.matched() + command_downlink.matched() + heading_raw.matched() +
                         heading_loopback.matched() + heading_uplink.matched() + matched(run_start) +
                         matched(raw_commands) + matched(raw_headings) ==
                     0;
        });
        command_raw.print();
        command_downlink.print();
        heading_raw.print();
        heading_loopback.print();
        heading_uplink.print();
        // Ends without Fast DDS's teardown: deleting endpoints can hang Fast DDS 2.9.1
        // (participant.hpp, abandon_writer), and a test tool has nothing left to deliver.
        std::fflush(nullptr);
        std::_Exit(app::stop_requested() ? 130 : 0);
      });
}

}  // namespace
}  // namespace ddmr

int main(int argc, char** argv) { return ddmr::run(argc, argv); }
