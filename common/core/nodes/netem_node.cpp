#include "core/nodes/netem_node.hpp"

#include <algorithm>
#include <limits>

#include "core/config/run_timing.hpp"
#include "core/nodes/agreement.hpp"

namespace ddmr::core {

namespace {
// A served robot's samples taken just before the end are still held: serve them, with
// a margin, before the netem is done with it.
constexpr TimeNs kServeMargin = 200'000'000;
}  // namespace

NetemNode::NetemNode(const Scenario& scenario, NetemPorts& ports)
    : scenario_(scenario),
      ports_(ports),
      links_(scenario_),
      id_(scenario.run.robot_id),
      config_(announce_links(scenario_, links_)),
      robot_done_(std::numeric_limits<TimeNs>::min()),
      operator_done_(std::numeric_limits<TimeNs>::min()) {}

template <typename Message>
bool NetemNode::ours(const Message& m) {
  if (m.robot_id == id_) return true;
  ++foreign_;
  return false;
}

template <typename Offered>
void NetemNode::log(LinkId link, TimeNs stamp, const Offered& o) {
  ports_.offered(stamp, link, static_cast<int>(o.fate), o.network_delay);
}

void NetemNode::on_raw_heading(const HeadingMessage& m, TimeNs received) {
  if (!ours(m)) return;
  const bool realtime = scenario_.run.clock == ClockMode::kRealTime;
  if (realtime && !epoch_) return;
  if (realtime) offset_.add(received - m.stamp);
  log(LinkId::kUplink, m.stamp, links_.uplink().offer(m.stamp, m.sample, received));
  log(LinkId::kLoopback, m.stamp, links_.loopback().offer(m.stamp, m.sample, received));
  robot_.on_samples(1);
}

void NetemNode::on_raw_command(const CommandMessage& m, TimeNs received) {
  if (!ours(m)) return;
  if (scenario_.run.clock == ClockMode::kRealTime && !epoch_) return;
  // A second sample with a stamp already offered is a duplicate (the link counts it)
  // and never replaces the first.
  log(LinkId::kDownlink, m.stamp, links_.downlink().offer(m.stamp, m, received));
  operator_.on_samples(1);
}

void NetemNode::on_marker(const MarkerMessage& m) {
  if (!ours(m)) return;
  if (m.source == MarkerSource::kRobot) robot_.on_promise(m.promise);
  if (m.source == MarkerSource::kOperator) operator_.on_promise(m.promise);
}

void NetemNode::advance_lockstep() {
  // A source's promise covers its samples: they are all offered, so everything due up to
  // promise + hold is decided.
  if (robot_.promise().time > robot_done_ && robot_.covers(robot_.promise().time)) {
    const StepPromise p = robot_.promise();
    release_headings(links_.uplink(), true, p.time + links_.uplink_hold(), nullptr);
    release_headings(links_.loopback(), false, p.time + links_.loopback_hold(), nullptr);
    ports_.marker(MarkerSource::kUplink, StepPromise{p.time + links_.uplink_hold(), uplink_sent_, p.final});
    ports_.marker(MarkerSource::kLoopback, StepPromise{p.time + links_.loopback_hold(), loopback_sent_, p.final});
    robot_done_ = p.final ? std::numeric_limits<TimeNs>::max() : p.time;
  }
  if (operator_.promise().time > operator_done_ && operator_.covers(operator_.promise().time)) {
    const StepPromise p = operator_.promise();
    release_commands(p.time + links_.downlink_hold(), nullptr);
    ports_.marker(MarkerSource::kDownlink, StepPromise{p.time + links_.downlink_hold(), downlink_sent_, p.final});
    operator_done_ = p.final ? std::numeric_limits<TimeNs>::max() : p.time;
  }
}

std::string NetemNode::describe_unfinished() const {
  std::string out;
  if (!robot_.finished()) out += "robot " + std::to_string(id_) + " (" + describe(robot_) + ")";
  if (!operator_.finished()) {
    out += (out.empty() ? "" : ", ") + ("operator " + std::to_string(id_)) + " (" + describe(operator_) + ")";
  }
  return out;
}

bool NetemNode::on_run_start(const RunStart& start, TimeNs now) {
  if (!ours(start) || epoch_) return false;
  epoch_ = start.epoch;
  config_.run_epoch = start.epoch;
  config_.run_duration = start.duration;
  config_.version = 2;
  ports_.link_config(config_);
  // Memory for the run, now rather than on the release path: each link holds at most
  // hold / period + 1 samples (each is released by stamp + hold), and a release hands
  // over at most that many at once.
  const RunTiming timing = resolve_timing(scenario_);
  const auto most = [](TimeNs hold, TimeNs period) { return static_cast<std::size_t>(hold / period) + 2; };
  const std::size_t headings = most(links_.loopback_hold(), timing.sensor);
  const std::size_t commands = most(links_.downlink_hold(), timing.outer);
  links_.uplink().prepare_realtime(most(links_.uplink_hold(), timing.sensor));
  links_.loopback().prepare_realtime(headings);
  links_.downlink().prepare_realtime(commands);
  released_headings_.reserve(headings);
  released_commands_.reserve(commands);
  schedule_.emplace(start.duration,
                    start.duration + std::max(links_.loopback_hold(), links_.downlink_hold()) + kServeMargin,
                    kNsPerSecond);
  if (now > 0) {  // t = 0 is start_delay after the robot's announcement: we are late
    joined_at_ = to_seconds(now);
    ports_.event(Event{now, Severity::kWarning, "joined",
                       "netem joined the run in progress at t = " + std::to_string(to_seconds(now)) + " s"});
  }
  return true;
}

std::optional<TimeNs> NetemNode::next_wake(TimeNs now) const {
  if (!schedule_) return std::nullopt;
  return schedule_->next_wake(now, links_.next_release());
}

void NetemNode::advance_realtime(TimeNs now, const std::function<TimeNs()>& clock) {
  if (!epoch_) return;
  release_headings(links_.uplink(), true, now, &clock);
  release_headings(links_.loopback(), false, now, &clock);
  release_commands(now, &clock);
  // Periodic statistics during the run; the final ones (stamped after the end) only
  // from finish(), so that a reader can tell them apart.
  if (schedule_->stats_due(now)) publish_stats(now);
}

void NetemNode::release_headings(PlayoutBuffer<HeadingSample>& link, bool to_uplink, TimeNs now,
                                 const std::function<TimeNs()>* clock) {
  released_headings_.clear();
  link.release_due(now, released_headings_);
  std::uint64_t& sent = to_uplink ? uplink_sent_ : loopback_sent_;
  for (const auto& x : released_headings_) {
    const HeadingMessage m{id_, ++sent, x.stamp, x.payload};
    if (to_uplink) {
      ports_.uplink(m);
    } else {
      ports_.loopback(m);
    }
    if (clock != nullptr) link.record_release(x, (*clock)());
  }
}

void NetemNode::release_commands(TimeNs now, const std::function<TimeNs()>* clock) {
  released_commands_.clear();
  links_.downlink().release_due(now, released_commands_);
  for (const auto& x : released_commands_) {
    CommandMessage m = x.payload;
    m.seq = ++downlink_sent_;
    ports_.downlink(m);
    if (clock != nullptr) links_.downlink().record_release(x, (*clock)());
  }
}

void NetemNode::publish_stats(TimeNs t) {
  ports_.stats(LinkId::kUplink, t, links_.uplink().stats());
  ports_.stats(LinkId::kLoopback, t, links_.loopback().stats());
  ports_.stats(LinkId::kDownlink, t, links_.downlink().stats());
}

void NetemNode::finish(TimeNs t) { publish_stats(t); }

NetemSummary NetemNode::summary() const {
  NetemSummary s;
  s.robot_id = id_;
  s.clock = scenario_.run.clock == ClockMode::kLockstep ? "lockstep" : "realtime";
  s.uplink = links_.uplink().stats();
  s.loopback = links_.loopback().stats();
  s.downlink = links_.downlink().stats();
  s.uplink_past_gate = links_.uplink().past_gate();
  s.loopback_past_gate = links_.loopback().past_gate();
  s.downlink_past_gate = links_.downlink().past_gate();
  s.uplink_slowest = links_.uplink().slowest_releases();
  s.loopback_slowest = links_.loopback().slowest_releases();
  s.downlink_slowest = links_.downlink().slowest_releases();
  if (epoch_ && scenario_.run.clock == ClockMode::kRealTime) s.epoch = *epoch_;
  s.clock_offset = offset_;
  s.joined_at = joined_at_;
  s.foreign_samples = foreign_;
  return s;
}

}  // namespace ddmr::core
