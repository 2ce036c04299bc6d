#include "core/nodes/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "core/nodes/netem_links.hpp"
#include "core/record/run_recorder.hpp"
#include "core/nodes/stations.hpp"

namespace ddmr::core {

namespace {

bool finite(const PlantState& x, const Voltages& u) {
  return x.allFinite() && std::isfinite(u.left) && std::isfinite(u.right);
}

}  // namespace

SimulationSummary simulate(const Scenario& scenario, const SimulationHooks& hooks) {
  scenario.validate();
  SimulatedRobot robot(scenario);
  OperatorStation op(scenario);
  RunRecorder recorder(scenario);
  NetemLinks links(scenario);
  // Every delivered sample meets the screen its consumer process applies (without a
  // clock, as in lockstep): what the robot would reject never reaches the law here either.
  SampleScreen uplink_screen = core::uplink_screen(scenario);
  SampleScreen loopback_screen = core::loopback_screen(scenario);
  SampleScreen downlink_screen = core::downlink_screen(scenario);
  std::vector<PlayoutBuffer<HeadingSample>::Released> released_headings;
  std::vector<PlayoutBuffer<CommandSample>::Released> released_commands;
  const Plant& plant = robot.plant();

  const TimeNs h = robot.inner_period();
  const TimeNs sensor_period = period_from_rate(scenario.rates.sensor, "rates.sensor");
  const TimeNs record_period = period_from_rate(scenario.rates.record, "rates.record");
  const TimeNs end = seconds_to_ns(scenario.duration, "duration");
  const std::int64_t total_steps = end / h;
  const std::int64_t progress_every = std::max<std::int64_t>(1, total_steps / 100);
  std::vector<RecordRow> rows;
  std::int64_t inner_steps = 0;
  bool all_finite = true;
  SimulationSummary safety;  // the safe-mode fields only
  Voltages previous_voltages = robot.station().control_voltages();
  // The bumpless transfer is over, to 0.7 %, after 5 of its time constants.
  constexpr std::int64_t kTransferSpan = 5;
  const TimeNs reengage_time = seconds_to_ns(scenario.safety.reengage_time, "safety.reengage_time");
  TimeNs transfer_end = std::numeric_limits<TimeNs>::min();

  for (std::int64_t k = 0; k * h < end; ++k) {
    const TimeNs t = k * h;

    // Within one instant, data flows sensor -> operator -> robot (a zero downlink
    // delay delivers the command computed at t to the robot at t).
    // The emulated network decides each sample's fate when it is offered; whatever it
    // delivers is handed over at once, and the consumers' holds gate it to stamp + tau.
    if (t % sensor_period == 0) {
      const HeadingSample sample = robot.sense();
      links.uplink().offer(t, sample, t);
      links.loopback().offer(t, sample, t);
      released_headings.clear();
      links.uplink().release_due(t + links.uplink_hold(), released_headings);
      for (const auto& r : released_headings) {
        if (uplink_screen.check(r.stamp, r.payload, std::nullopt) == Rejection::kNone) {
          op.receive_heading(r.stamp, r.payload);
        }
      }
      released_headings.clear();
      links.loopback().release_due(t + links.loopback_hold(), released_headings);
      for (const auto& r : released_headings) {
        if (loopback_screen.check(r.stamp, r.payload, std::nullopt) == Rejection::kNone) {
          robot.station().receive_heading(r.stamp, r.payload);
        }
      }
    }
    if (t % op.period() == 0) {
      const OuterLayerOutput out = op.tick(t);
      links.downlink().offer(t, out.command, t);
      released_commands.clear();
      links.downlink().release_due(t + links.downlink_hold(), released_commands);
      for (const auto& r : released_commands) {
        if (downlink_screen.check(r.stamp, r.payload, std::nullopt) == Rejection::kNone) {
          robot.station().receive_command(r.stamp, r.payload);
        }
      }
      recorder.on_operator(OperatorReport{t, out.r, out.command.w1, out.g});
    }
    const SimulatedRobot::Step step = robot.step(t);
    ++inner_steps;
    const double voltage_step = std::max(std::abs(step.control.voltages.left - previous_voltages.left),
                                         std::abs(step.control.voltages.right - previous_voltages.right));
    previous_voltages = step.control.voltages;
    safety.max_voltage_step = std::max(safety.max_voltage_step, voltage_step);
    if (const auto& change = step.control.transition) {
      ++safety.mode_changes;
      if (change->to == RobotMode::kClosedLoop && change->from != RobotMode::kGrace) {
        ++safety.reengagements;
        transfer_end = t + kTransferSpan * reengage_time;
      }
      if (hooks.on_mode_change) hooks.on_mode_change(t, *change);
    }
    if (t < transfer_end) {
      safety.max_reengage_voltage_step = std::max(safety.max_reengage_voltage_step, voltage_step);
    }
    if (t % record_period == 0) recorder.on_robot(robot_report(t, plant, step.state, step.control));

    rows.clear();
    recorder.take_rows(rows);
    if (hooks.on_record) {
      for (const RecordRow& row : rows) hooks.on_record(row);
    }
    if (!finite(robot.state(), step.control.voltages)) {
      all_finite = false;
      break;  // a diverged run has nothing more to tell
    }
    if (hooks.on_progress && k % progress_every == 0) {
      hooks.on_progress(static_cast<double>(k) / static_cast<double>(total_steps));
    }
  }
  SimulationSummary summary = recorder.summary();
  summary.inner_steps = inner_steps;
  summary.duration = to_seconds(inner_steps * h);
  summary.all_finite = summary.all_finite && all_finite;
  summary.saturated_steps = static_cast<std::int64_t>(robot.station().saturated_steps());
  summary.mode_changes = safety.mode_changes;
  summary.reengagements = safety.reengagements;
  summary.final_mode = robot.station().mode();
  summary.max_voltage_step = safety.max_voltage_step;
  summary.max_reengage_voltage_step = safety.max_reengage_voltage_step;
  summary.stability = analyse_stability(scenario.design, scenario.links.total());
  summary.uplink = links.uplink().stats();
  summary.loopback = links.loopback().stats();
  summary.downlink = links.downlink().stats();
  summary.uplink_screen = uplink_screen.counts();
  summary.loopback_screen = loopback_screen.counts();
  summary.downlink_screen = downlink_screen.counts();
  if (hooks.on_progress) hooks.on_progress(1.0);
  return summary;
}

GrowthMeasurement measure_growth(Scenario scenario, double tau, double fit_start, double floor) {
  scenario.links.tau_up = tau - scenario.links.tau_down;
  scenario.validate();
  GrowthMeasurement m;
  m.tau = tau;
  SimulationHooks hooks;
  hooks.on_record = [&m](const RecordRow& row) {
    m.time.push_back(row.time);
    m.err_y2.push_back(row.err_y2);
  };
  const SimulationSummary s = simulate(scenario, hooks);
  m.fit = fit_growth_rate(m.time, m.err_y2, fit_start, floor);
  m.rightmost_root = s.stability.rightmost_root;
  m.tau_max = s.stability.tau_max;
  return m;
}

}  // namespace ddmr::core
