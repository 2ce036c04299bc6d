#include "core/nodes/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>

#include "core/base/ring_deque.hpp"
#include "core/config/run_timing.hpp"
#include "core/nodes/netem_node.hpp"
#include "core/nodes/operator_node.hpp"
#include "core/nodes/robot_node.hpp"
#include "core/record/run_recorder.hpp"

namespace ddmr::core {

namespace {

// The in-memory transport: each port queues what it writes for its reader, and the
// scheduler below delivers the queues between steps, in order, as DDS would (the
// lockstep protocol makes the result independent of when a sample arrives). Rings, not
// std::deque: a deque allocates and frees a block every few dozen messages for ever.
struct Mail {
  RingDeque<HeadingMessage> raw_headings, uplink, loopback;
  RingDeque<CommandMessage> raw_commands, downlink;
  RingDeque<MarkerMessage> to_netem, to_robot, to_operator;
  bool empty() const {
    return raw_headings.empty() && uplink.empty() && loopback.empty() && raw_commands.empty() && downlink.empty() &&
           to_netem.empty() && to_robot.empty() && to_operator.empty();
  }
};

class SimRobotPorts final : public RobotPorts {
 public:
  SimRobotPorts(Mail& mail, RunRecorder& recorder, const SimulationHooks& hooks, std::uint32_t id)
      : mail_(mail), recorder_(recorder), hooks_(hooks), id_(id) {}
  void heading(const HeadingMessage& m) override { mail_.raw_headings.push_back(m); }
  void telemetry(const RobotReport& report, const DelayedHeading&) override {
    recorder_.on_robot(report);
    if (hooks_.on_robot_report) hooks_.on_robot_report(report, saturated_steps_ ? saturated_steps_() : 0);
  }
  // The robot node is built after its ports: it tells them its saturation count then.
  void count_saturation_with(std::function<std::uint64_t()> saturated_steps) {
    saturated_steps_ = std::move(saturated_steps);
  }
  void marker(const StepPromise& p) override { mail_.to_netem.push_back({id_, MarkerSource::kRobot, p}); }
  void event(const Event&) override {}
  void mode_changed(TimeNs t, const Watchdog::Transition& change) override {
    if (hooks_.on_mode_change) hooks_.on_mode_change(t, change);
  }

 private:
  Mail& mail_;
  RunRecorder& recorder_;
  const SimulationHooks& hooks_;
  std::uint32_t id_;
  std::function<std::uint64_t()> saturated_steps_;
};

class SimOperatorPorts final : public OperatorPorts {
 public:
  SimOperatorPorts(Mail& mail, RunRecorder& recorder, std::uint32_t id) : mail_(mail), recorder_(recorder), id_(id) {}
  void command(const CommandMessage& m) override { mail_.raw_commands.push_back(m); }
  void telemetry(TimeNs t, const OuterLayerOutput& out, const DelayedHeading&) override {
    recorder_.on_operator(OperatorReport{t, out.r, out.command.w1, out.g});
  }
  void marker(const StepPromise& p) override { mail_.to_netem.push_back({id_, MarkerSource::kOperator, p}); }
  void event(const Event&) override {}

 private:
  Mail& mail_;
  RunRecorder& recorder_;
  std::uint32_t id_;
};

class SimNetemPorts final : public NetemPorts {
 public:
  SimNetemPorts(Mail& mail, std::uint32_t id) : mail_(mail), id_(id) {}
  void uplink(const HeadingMessage& m) override { mail_.uplink.push_back(m); }
  void loopback(const HeadingMessage& m) override { mail_.loopback.push_back(m); }
  void downlink(const CommandMessage& m) override { mail_.downlink.push_back(m); }
  void marker(MarkerSource link, const StepPromise& p) override {
    (link == MarkerSource::kUplink ? mail_.to_operator : mail_.to_robot).push_back({id_, link, p});
  }
  void link_config(const LinkConfig&) override {}
  void stats(LinkId, TimeNs, const LinkStats&) override {}
  void event(const Event&) override {}

 private:
  Mail& mail_;
  std::uint32_t id_;
};

// Taken off the queue before it is handed over: a reader that writes to the same queue
// may make the ring grow, which would move the front.
template <typename T, typename F>
void deliver(RingDeque<T>& queue, F&& to) {
  while (!queue.empty()) {
    const T message = queue.front();
    queue.pop_front();
    to(message);
  }
}

}  // namespace

SimulationSummary simulate(const Scenario& given, const SimulationHooks& hooks) {
  given.validate();
  Scenario scenario = given;
  scenario.run.clock = ClockMode::kLockstep;  // the nodes run in lockstep here, whatever the file says
  const RunTiming timing = resolve_timing(scenario);
  const std::uint32_t id = scenario.run.robot_id;
  Mail mail;
  RunRecorder recorder(scenario);
  SimRobotPorts robot_ports(mail, recorder, hooks, id);
  SimOperatorPorts operator_ports(mail, recorder, id);
  SimNetemPorts netem_ports(mail, id);
  RobotNode robot(scenario, robot_ports);
  robot_ports.count_saturation_with([&robot] { return robot.robot().station().saturated_steps(); });
  OperatorNode op(scenario, operator_ports);
  NetemNode netem(scenario, netem_ports);
  LockstepStepper robot_steps(robot), operator_steps(op);
  std::vector<RecordRow> rows;

  // Everything written so far to its reader; the netem acts on what it got at once.
  const auto pump = [&] {
    while (!mail.empty()) {
      deliver(mail.raw_headings, [&](const HeadingMessage& m) { netem.on_raw_heading(m, m.stamp); });
      deliver(mail.raw_commands, [&](const CommandMessage& m) { netem.on_raw_command(m, m.stamp); });
      deliver(mail.to_netem, [&](const MarkerMessage& m) { netem.on_marker(m); });
      netem.advance_lockstep();
      deliver(mail.loopback, [&](const HeadingMessage& m) { robot.on_loopback_heading(m, std::nullopt); });
      deliver(mail.downlink, [&](const CommandMessage& m) { robot.on_command(m, std::nullopt); });
      deliver(mail.to_robot, [&](const MarkerMessage& m) { robot.on_marker(m); });
      deliver(mail.uplink, [&](const HeadingMessage& m) { op.on_uplink_heading(m, std::nullopt); });
      deliver(mail.to_operator, [&](const MarkerMessage& m) { op.on_marker(m); });
    }
    rows.clear();
    recorder.take_rows(rows);
    if (hooks.on_record) {
      for (const RecordRow& row : rows) hooks.on_record(row);
    }
  };

  const std::int64_t progress_every = std::max<TimeNs>(1, timing.end / 100);
  TimeNs next_progress = 0;
  bool robot_done = false, operator_done = false;
  while (!(robot_done && operator_done) && !robot.diverged()) {
    const TimeNs robot_at = robot_steps.next_step(), operator_at = operator_steps.next_step();
    if (!robot_done && robot_steps.advance()) {
      robot.finish();
      robot_done = true;
    }
    pump();
    if (!operator_done) operator_done = operator_steps.advance();
    pump();
    if (robot_steps.next_step() == robot_at && operator_steps.next_step() == operator_at && !robot_done) {
      // Neither could step: both send what they promised, as the processes do before
      // they wait. Then somebody can always go on (lockstep cannot deadlock).
      robot_steps.before_wait();
      operator_steps.before_wait();
      pump();
      if (!robot_steps.ready() && !operator_steps.ready()) {
        throw std::logic_error("simulate: lockstep stalled at t = " + std::to_string(to_seconds(robot_at)) +
                               " s (a bug: the promises must always let one node go on)");
      }
    }
    if (hooks.on_progress && robot_steps.next_step() >= next_progress) {
      hooks.on_progress(static_cast<double>(robot_steps.next_step()) / static_cast<double>(timing.end));
      next_progress = robot_steps.next_step() + progress_every;
    }
  }
  pump();

  SimulationSummary summary = recorder.summary();
  const RobotSummary r = robot.summary();
  summary.inner_steps = static_cast<std::int64_t>(robot.inner_steps());
  summary.duration = to_seconds(summary.inner_steps * timing.inner);
  summary.all_finite = summary.all_finite && !robot.diverged();
  summary.saturated_steps = static_cast<std::int64_t>(r.saturated_steps);
  summary.mode_changes = static_cast<std::int64_t>(r.mode_changes);
  summary.reengagements = static_cast<std::int64_t>(r.reengagements);
  summary.final_mode = r.final_mode;
  summary.max_voltage_step = robot.max_voltage_step();
  summary.max_reengage_voltage_step = robot.max_reengage_voltage_step();
  summary.stability = analyse_stability(scenario.design, scenario.links.total());
  const NetemSummary n = netem.summary();
  summary.uplink = n.uplink;
  summary.loopback = n.loopback;
  summary.downlink = n.downlink;
  summary.uplink_screen = op.summary().uplink_screen;
  summary.loopback_screen = r.loopback_screen;
  summary.downlink_screen = r.downlink_screen;
  if (hooks.on_progress) hooks.on_progress(1.0);
  return summary;
}

bool GrowthMeasurement::roots_too_close(double separation) const {
  return std::abs(rightmost_root.real() - second_root.real()) < separation * std::abs(rightmost_root.real());
}

GrowthMeasurement measure_growth(Scenario scenario, double tau, double fit_start, double floor) {
  scenario.links.tau_up = tau - scenario.links.tau_down;
  scenario.validate();
  GrowthMeasurement m;
  m.tau = tau;
  struct Instant {
    double t;
    std::uint64_t clipped;  // inner steps clipped up to t
    bool closed_loop;
  };
  std::vector<Instant> robot;
  SimulationHooks hooks;
  hooks.on_record = [&m](const RecordRow& row) {
    m.time.push_back(row.time);
    m.err_y2.push_back(row.err_y2);
  };
  hooks.on_robot_report = [&robot](const RobotReport& r, std::uint64_t clipped) {
    robot.push_back({to_seconds(r.t), clipped, r.mode == RobotMode::kClosedLoop});
  };
  const SimulationSummary s = simulate(scenario, hooks);
  m.fit = fit_growth_rate(m.time, m.err_y2, fit_start, floor);
  const LoopRoots linearised = loop_roots(linearise_loop(loop_model(scenario)), tau);
  m.velocity_root = linearised.velocity;
  if (scenario.plant_error.any()) {
    // Layer 1 no longer decouples exactly: the root is the linearised true loop's.
    m.rightmost_root = linearised.heading;
    m.second_root = linearised.heading_second;
  } else {
    m.rightmost_root = s.stability.rightmost_root;
    const std::vector<Complex> modes =
        QuasiPolynomial(characteristic_p0(scenario.design), characteristic_p1(scenario.design), tau).rightmost_modes(2);
    m.second_root = modes.size() > 1 ? modes[1] : Complex(-std::numeric_limits<double>::infinity(), 0.0);
  }
  m.tau_max = s.stability.tau_max;
  // The fit's window; without a fit, the window it was asked for.
  const double first = m.fit.ok ? m.fit.t_first : fit_start;
  const double last = m.fit.ok ? m.fit.t_last : std::numeric_limits<double>::infinity();
  // The steps of (the record instant before `first`, last]: those the first fitted
  // row's state already felt, up to the last one's.
  std::uint64_t before = 0, through = 0;
  for (const Instant& i : robot) {
    if (i.t < first) before = i.clipped;
    if (i.t <= last) through = i.clipped;
    if (i.t >= first && i.t <= last && !i.closed_loop) ++m.safe_mode_rows;
  }
  m.saturated_steps = static_cast<std::int64_t>(through - before);
  return m;
}

}  // namespace ddmr::core
