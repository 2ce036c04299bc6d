// ddmr-inject: a test tool that writes broken samples onto the consumer topics of a running
// real-time run, so that a test can check that the consumers' sample screens
// (common/core/sample_screen.cpp) count each one under the rule it breaks, and that the
// loop is unaffected.
//
//   ddmr/link_config (netem), ddmr/run_start (robot) ──► holds, periods, epoch
//   ddmr/heading/raw (robot)    ──► template ──► broken copies ──► ddmr/heading/loopback (robot)
//                                            └─► broken copies ──► ddmr/heading/uplink   (operator)
//   ddmr/command/raw (operator) ──► template ──► broken copies ──► ddmr/command/downlink (robot)
//
// The template S is the newest sample its source wrote (stamp s). The netem forwards it
// unchanged to the consumer, which gets it at s + hold - lead, and the next one (s + P, P
// the topic's period) one period later. Per round, topic and kind, with
// now = steady_now - epoch:
//   duplicate  S itself. The screen rejects a stamp equal to the newest it accepted; S's
//              copies (ours and the netem's) carry the same stamp and values, so whichever
//              comes first is accepted and every later one is a duplicate: the loop sees S
//              once. Written at least kMargin before s + P can arrive (s + P would turn a
//              late copy of S into an older sample, accepted as reordered).
//   nan, inf   S stamped s + P (a stamp every timing rule admits) with NaN / +-Inf in phi or
//              phi_rate (heading), w1 or w2_tilde (command): only the value rule rejects it.
//   huge       likewise with +-1e308: finite, beyond every range bound.
//   wrong-id   S stamped s + P for another robot_id: the consumer must ignore it.
//   future     S stamped at now's grid point + 1000 s (beyond now + future_tolerance).
//   past       S stamped at now's grid point - 100 s (before now - hold - stale_after).
// A restamped command keeps the age of the heading it was computed from (heading_stamp_ns,
// if the type has it, moves with stamp_ns; moved below 0 it reads as "none yet"): else the
// rule "computed from a heading taken after it" (out of range) would reject a past one first.
//
// It prints one line per topic and kind: "inject: loopback nan 5". Exit status: 0 when
// everything was injected, 1 on a failure (no run start, a refused write, no template in
// time), 2 on bad input, 130 on SIGINT/SIGTERM.
#include <fmt/format.h>
#include <CLI/CLI.hpp>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "app/node_app.hpp"
#include "app/steady_clock.hpp"
#include "core/base/config_error.hpp"
#include "dds/conversions.hpp"
#include "dds/node_support.hpp"
#include "dds/participant.hpp"

namespace ddmr {
namespace {

using core::TimeNs;

enum class Kind : std::size_t { kDuplicate, kNan, kInf, kHuge, kWrongId, kFuture, kPast };
constexpr std::size_t kKinds = 7;
// In injection order: the duplicates first, as they race the next legit sample.
constexpr std::array<const char*, kKinds> kKindNames = {"duplicate", "nan", "inf", "huge", "wrong-id", "future",
                                                        "past"};
// The order of the printed lines (the command line's order).
constexpr std::array<Kind, kKinds> kPrintOrder = {Kind::kNan,    Kind::kInf,       Kind::kHuge,   Kind::kFuture,
                                                  Kind::kPast,   Kind::kDuplicate, Kind::kWrongId};

constexpr TimeNs kFutureOffset = 1000 * core::kNsPerSecond;  // [ns] "from the future"
constexpr TimeNs kPastOffset = 100 * core::kNsPerSecond;     // [ns] "stale"
constexpr TimeNs kMargin = 2'000'000;                        // [ns] left for the duplicates before s + P arrives
constexpr TimeNs kOpenAhead = 100'000'000;                   // [ns] the raw readers open this long before a round
constexpr auto kFreshWait = std::chrono::milliseconds(500);  // how long to wait for a fresh template
constexpr std::uint32_t kMaxCount = 10000;                   // per kind and round

constexpr double kHuge = 1e308;  // finite, and beyond every bound of the screen
const double kNaN = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();

// The i-th broken value of a kind: NaN alternates between the two fields; Inf cycles
// +Inf, -Inf over both; huge alternates +1e308 / -1e308 over both.
struct Broken {
  bool first_field;  // phi (heading), w1 (command); else phi_rate, w2_tilde
  double value;
};
Broken broken_value(Kind kind, std::uint32_t i) {
  switch (kind) {
    case Kind::kNan:
      return {i % 2 == 0, kNaN};
    case Kind::kInf:
      return {i % 2 == 0, (i / 2) % 2 == 0 ? kInf : -kInf};
    case Kind::kHuge:
      return {i % 2 == 0, (i / 2) % 2 == 0 ? kHuge : -kHuge};
    default:
      return {true, 0.0};
  }
}
void set_broken(::ddmr::HeadingSample& s, Broken b) { b.first_field ? s.phi(b.value) : s.phi_rate(b.value); }
void set_broken(::ddmr::Command& c, Broken b) { b.first_field ? c.w1(b.value) : c.w2_tilde(b.value); }

// heading_stamp_ns(), if the wire type has it (Command may carry the stamp of the heading
// it was computed from).
template <class T, class = void>
struct HasHeadingStamp : std::false_type {};
template <class T>
struct HasHeadingStamp<T, std::void_t<decltype(std::declval<const T&>().heading_stamp_ns())>> : std::true_type {};

// Moves a sample to `stamp`, with the heading it was computed from (if any) as old as before.
template <class Sample>
void restamp(Sample& w, TimeNs stamp) {
  if constexpr (HasHeadingStamp<Sample>::value) {
    if (w.heading_stamp_ns() >= 0) w.heading_stamp_ns(w.heading_stamp_ns() + (stamp - w.stamp_ns()));
  }
  w.stamp_ns(stamp);
}

// One consumer topic: a writer on the topic the netem delivers to the consumer, and, during
// a round only (so that the sources' synchronous writers do not serve us all run long), a
// reader on the source's raw topic, whose newest sample is the template.
template <class PubSubType>
class Channel {
 public:
  using Sample = typename PubSubType::type;

  Channel(dds::Participant& p, const dds::TopicSpec<PubSubType>& source, const dds::TopicSpec<PubSubType>& target,
          dds::Inbox& inbox, const char* name, TimeNs hold, TimeNs period, TimeNs lead)
      : participant_(p), source_spec_(source), inbox_(inbox), name_(name), target_(p, target), hold_(hold),
        period_(period), lead_(lead) {}

  void open() {
    newest_.reset();
    source_ = std::make_unique<dds::Reader<PubSubType>>(participant_, source_spec_, inbox_);
  }
  void close() { source_.reset(); }

  const char* name() const { return name_; }
  std::uint64_t injected(Kind k) const { return injected_[static_cast<std::size_t>(k)]; }
  std::uint64_t failed() const { return failed_; }
  bool has_data() const { return source_ && source_->available() > 0; }
  bool consumer_matched() const { return target_.matched() >= 1; }

  void drain(std::uint32_t id) {
    if (!source_) return;
    source_->take(batch_);
    for (const Sample& s : batch_) {
      if (s.robot_id() == id && (!newest_ || s.stamp_ns() > newest_->stamp_ns())) newest_ = s;
    }
  }

  // Time left [ns] before the sample after the template can reach the consumer.
  std::optional<TimeNs> window(TimeNs now) const {
    if (!newest_) return std::nullopt;
    return newest_->stamp_ns() + period_ + hold_ - lead_ - now;
  }

  // One round: counts[k] samples of each kind from the current template. Call once
  // window() >= kMargin.
  void inject(const std::array<std::uint32_t, kKinds>& counts, std::uint32_t id, TimeNs epoch) {
    const Sample base = *newest_;
    const TimeNs s = base.stamp_ns();
    const std::uint32_t other_id = id == std::numeric_limits<std::uint32_t>::max() ? id - 1 : id + 1;
    TimeNs duplicates_done = 0;
    for (std::size_t k = 0; k < kKinds; ++k) {
      const Kind kind = static_cast<Kind>(k);
      for (std::uint32_t i = 0; i < counts[k]; ++i) {
        Sample w = base;
        const TimeNs now = app::steady_now() - epoch;
        const TimeNs grid = now - now % period_;
        switch (kind) {
          case Kind::kDuplicate:
            break;  // the very sample: same stamp, same values
          case Kind::kNan:
          case Kind::kInf:
          case Kind::kHuge:
            restamp(w, s + period_);
            set_broken(w, broken_value(kind, i));
            break;
          case Kind::kWrongId:
            restamp(w, s + period_);
            w.robot_id(other_id);
            break;
          case Kind::kFuture:
            restamp(w, grid + kFutureOffset + static_cast<TimeNs>(i) * period_);
            break;
          case Kind::kPast:
            restamp(w, grid - kPastOffset - static_cast<TimeNs>(i) * period_);
            break;
        }
        if (target_.write(w)) {
          ++injected_[k];
        } else {
          ++failed_;
        }
      }
      if (kind == Kind::kDuplicate) duplicates_done = app::steady_now() - epoch;
    }
    const TimeNs left = s + period_ + hold_ - lead_ - duplicates_done;
    spdlog::info("{}: template stamped {:.6f} s; duplicates written {:.3f} ms before the next sample can arrive",
                 name_, core::to_seconds(s), static_cast<double>(left) / 1e6);
    if (counts[static_cast<std::size_t>(Kind::kDuplicate)] > 0 && left < 0) {
      spdlog::warn("{}: the duplicates were written after the next sample was due: they may count as accepted "
                   "(reordered) instead of duplicate",
                   name_);
    }
  }

  bool wait_for_acknowledgments(std::chrono::nanoseconds timeout) { return target_.wait_for_acknowledgments(timeout); }

 private:
  dds::Participant& participant_;
  dds::TopicSpec<PubSubType> source_spec_;
  dds::Inbox& inbox_;
  const char* name_;
  std::unique_ptr<dds::Reader<PubSubType>> source_;  // during a round
  dds::Writer<PubSubType> target_;
  TimeNs hold_, period_, lead_;
  std::optional<Sample> newest_;
  std::vector<Sample> batch_;
  std::array<std::uint64_t, kKinds> injected_{};
  std::uint64_t failed_ = 0;
};

using HeadingChannel = Channel<::ddmr::HeadingSamplePubSubType>;
using CommandChannel = Channel<::ddmr::CommandPubSubType>;

struct Options {
  std::array<std::uint32_t, kKinds> counts{};
  std::vector<double> at{1.0};
  std::vector<std::string> topics{"all"};
};

// Runs one round on an open channel: waits for a template fresh enough (window() >=
// kMargin), then injects. False when none came within kFreshWait (or on stop).
template <class C>
bool round_on(C& channel, dds::Inbox& inbox, const Options& o, std::uint32_t id, TimeNs epoch) {
  const auto deadline = dds::Inbox::Clock::now() + kFreshWait;
  channel.drain(id);  // what came before the round: a template only if still fresh enough
  if (const auto left = channel.window(app::steady_now() - epoch); left && *left >= kMargin) {
    channel.inject(o.counts, id, epoch);
    return true;
  }
  while (!app::stop_requested() && dds::Inbox::Clock::now() < deadline) {
    inbox.wait_until(deadline, [&] { return channel.has_data() || app::stop_requested(); });
    channel.drain(id);
    const auto left = channel.window(app::steady_now() - epoch);
    if (left && *left >= kMargin) {
      channel.inject(o.counts, id, epoch);
      return true;
    }
  }
  return false;
}

int inject_main(int argc, char** argv) {
  app::NodeOptions options;
  Options o;
  return app::run_node(
      "inject", argc, argv,
      "ddmr-inject: writes broken samples onto ddmr/heading/loopback, ddmr/command/downlink and "
      "ddmr/heading/uplink of a running real-time run (a test tool)",
      [&](CLI::App& cli) {
        app::add_node_options(cli, options);
        // Indexed like kKindNames; offered in the order of the printed lines.
        const std::array<const char*, kKinds> help = {
            "exact copies of the newest legit sample (rule: duplicate)",
            "samples with NaN in phi / phi_rate or w1 / w2_tilde (rule: non-finite)",
            "samples with +Inf / -Inf in phi / phi_rate or w1 / w2_tilde (rule: non-finite)",
            "samples with +-1e308 in phi / phi_rate or w1 / w2_tilde (rule: out of range)",
            "valid-looking samples for another robot_id (ignored by the consumer)",
            "samples stamped now + 1000 s (rule: future)",
            "samples stamped now - 100 s (rule: stale)"};
        for (const Kind kind : kPrintOrder) {
          const auto k = static_cast<std::size_t>(kind);
          cli.add_option("--" + std::string(kKindNames[k]), o.counts[k],
                         std::string("how many ") + help[k] + " per round and topic")
              ->check(CLI::Range(0u, kMaxCount));
        }
        cli.add_option("--at", o.at, "run time(s) [s] of the rounds (repeat or comma-separate)")
            ->delimiter(',')
            ->capture_default_str();
        cli.add_option("--topic", o.topics, "loopback | downlink | uplink | all (repeat or comma-separate)")
            ->delimiter(',')
            ->check(CLI::IsMember({"loopback", "downlink", "uplink", "all"}))
            ->capture_default_str();
      },
      [&] {
        // Configuration.
        const core::Scenario scenario = app::resolve_scenario(options);
        if (options.quiet) spdlog::set_level(spdlog::level::warn);
        if (scenario.run.clock != core::ClockMode::kRealTime) {
          throw core::ConfigError("run.clock", "ddmr-inject needs the real-time clock (a stamp is only from the "
                                               "future or stale against a clock)");
        }
        for (const double t : o.at) {
          if (!(std::isfinite(t) && t >= 0.0 && t < scenario.duration)) {
            throw core::ConfigError("--at", "every round must be at a run time in [0, duration = " +
                                                std::to_string(scenario.duration) + " s) (got " +
                                                std::to_string(t) + ")");
          }
        }
        bool want[3] = {false, false, false};  // loopback, downlink, uplink
        for (const std::string& t : o.topics) {
          want[0] = want[0] || t == "loopback" || t == "all";
          want[1] = want[1] || t == "downlink" || t == "all";
          want[2] = want[2] || t == "uplink" || t == "all";
        }
        std::vector<double> at = o.at;
        std::sort(at.begin(), at.end());
        const std::uint32_t id = scenario.run.robot_id;
        const auto timeout = app::discovery_timeout(scenario);

        // DDS: the state topics first; the data topics only once the run has started, so
        // that none of the processes' waits for their peers is met by us.
        dds::Participant participant(dds::node_participant(options, scenario, "inject"));
        dds::Inbox inbox;
        dds::Reader<::ddmr::LinkConfigPubSubType> link_config(participant, dds::topic::kLinkConfig, inbox);
        dds::Reader<::ddmr::RunStartPubSubType> run_start(participant, dds::topic::kRunStart, inbox);
        const app::StopWatch wake_on_stop([&inbox] { inbox.notify(); });

        const auto link = dds::wait_for_state(link_config, inbox, id, timeout, app::stop_flag());
        if (!link) throw std::runtime_error("no link configuration from the netem within run.discovery_timeout");
        const auto start = dds::wait_for_state(run_start, inbox, id, timeout, app::stop_flag());
        if (!start) throw std::runtime_error("no run start from the robot within run.discovery_timeout");
        const TimeNs epoch = start->epoch_ns();
        const TimeNs end = start->duration_ns();
        for (const double t : at) {
          if (core::seconds_to_ns(t, "--at") >= end) {
            throw core::ConfigError("--at", "the robot announced a run of " + std::to_string(core::to_seconds(end)) +
                                                " s: a round at " + std::to_string(t) + " s is after its end");
          }
        }
        const TimeNs lead = link->release_lead_ns();
        const TimeNs sensor = link->sensor_period_ns(), command = link->operator_period_ns();
        std::unique_ptr<HeadingChannel> loopback, uplink;
        std::unique_ptr<CommandChannel> downlink;
        if (want[0]) {
          loopback = std::make_unique<HeadingChannel>(participant, dds::topic::kHeadingRaw, dds::topic::kHeadingLoopback,
                                                      inbox, "loopback", link->tau_up_ns() + link->tau_down_ns(),
                                                      sensor, lead);
        }
        if (want[1]) {
          downlink = std::make_unique<CommandChannel>(participant, dds::topic::kCommandRaw, dds::topic::kCommandDownlink,
                                                      inbox, "downlink", link->tau_down_ns(), command, lead);
        }
        if (want[2]) {
          uplink = std::make_unique<HeadingChannel>(participant, dds::topic::kHeadingRaw, dds::topic::kHeadingUplink,
                                                    inbox, "uplink", link->tau_up_ns(), sensor, lead);
        }
        const auto consumers_matched = [&] {
          return (!loopback || loopback->consumer_matched()) && (!downlink || downlink->consumer_matched()) &&
                 (!uplink || uplink->consumer_matched());
        };
        spdlog::info("run start: epoch {} ns, duration {:.3f} s; holds up {:.4f} s, down {:.4f} s, lead {:.4f} s",
                     epoch, core::to_seconds(end), core::to_seconds(link->tau_up_ns()),
                     core::to_seconds(link->tau_down_ns()), core::to_seconds(lead));

        // Rounds.
        bool ok = true;
        for (const double t : at) {
          const TimeNs when = core::seconds_to_ns(t, "--at");
          const auto until = [&](TimeNs run_time) {  // false on stop
            const auto deadline = dds::Inbox::Clock::now() + std::chrono::nanoseconds(std::max<TimeNs>(
                                                                 0, epoch + run_time - app::steady_now()));
            inbox.wait_until(deadline, [] { return app::stop_requested(); });
            return !app::stop_requested();
          };
          const auto open = [](auto& channel) {
            if (channel) channel->open();
          };
          // The raw readers a little ahead, so that they are matched when the round starts.
          if (!until(when - kOpenAhead)) break;
          open(downlink);
          open(loopback);
          open(uplink);
          if (!until(when)) break;
          if (!consumers_matched()) {
            throw std::runtime_error("at run time " + std::to_string(t) +
                                     " s the consumers (robot, operator) had not matched our writers");
          }
          const TimeNs late = app::steady_now() - epoch - when;
          if (late > 100'000'000) spdlog::warn("round at {:.3f} s starts {:.3f} s late", t, core::to_seconds(late));
          const auto one = [&](auto& channel) {
            if (!channel) return;
            if (!round_on(*channel, inbox, o, id, epoch) && !app::stop_requested()) {
              fmt::print(stderr, "inject: {}: no fresh sample from its source within {} ms at run time {:.3f} s\n",
                         channel->name(), kFreshWait.count(), t);
              ok = false;
            }
            channel->close();
          };
          one(downlink);  // the shortest window first
          one(loopback);
          one(uplink);
        }

        // Teardown: let the consumers acknowledge everything, then report.
        const auto report = [&](const auto& channel) {
          if (!channel) return;
          for (const Kind k : kPrintOrder) {
            fmt::print("inject: {} {} {}\n", channel->name(), kKindNames[static_cast<std::size_t>(k)], channel->injected(k));
          }
          if (channel->failed() > 0) {
            fmt::print(stderr, "inject: {}: {} writes refused by the middleware\n", channel->name(), channel->failed());
            ok = false;
          }
        };
        if (loopback && !loopback->wait_for_acknowledgments(timeout)) ok = false;
        if (downlink && !downlink->wait_for_acknowledgments(timeout)) ok = false;
        if (uplink && !uplink->wait_for_acknowledgments(timeout)) ok = false;
        report(loopback);
        report(downlink);
        report(uplink);
        std::fflush(stdout);
        if (app::stop_requested()) return 130;
        return ok ? 0 : 1;
      });
}

}  // namespace
}  // namespace ddmr

int main(int argc, char** argv) { return ddmr::dds::end_process(ddmr::inject_main(argc, argv)); }
