// The sampled closed loop in one process on the paper scenario: exact model matching
// up to the discretisation floor, for every tau below tau_max; growth beyond it.
#include <gtest/gtest.h>

#include <cmath>

#include "core/record/run_recorder.hpp"
#include "core/config/scenario_yaml.hpp"
#include "core/nodes/simulation.hpp"
#include "closed_loop_runs.hpp"

namespace ddmr::core {
namespace {

using testing_runs::paper;
using testing_runs::run;

TEST(ClosedLoop, paper_scenario_matches_both_models_to_1e4) {
  SimulationSummary s;
  const std::vector<RecordRow> rows = run(paper(), &s);
  EXPECT_TRUE(s.all_finite);
  EXPECT_LE(s.max_abs_err_y2, 1e-4);
  EXPECT_LE(s.max_abs_err_y1, 1e-4);
  // The steps really happened and were followed: 0.2 rad and 0.05 m/s.
  EXPECT_NEAR(rows.back().y2, 1.2, 1e-3);
  EXPECT_NEAR(rows.back().y1, 0.55, 1e-3);
  // Bounded internal signals (an independent simulation peaks at about 4.8 V and 3.0 A).
  EXPECT_LT(s.peak_voltage, 6.0);
  EXPECT_LT(s.peak_current, 4.0);
}

TEST(ClosedLoop, naive_schemes_are_measurably_worse_than_the_default) {
  // The default's accuracy comes from its schemes, not from an easy scenario.
  SimulationSummary best, naive_inner, naive_hold;
  run(paper(), &best);
  Scenario s = paper();
  s.schemes.inner_loop = InnerLoopScheme::kSampleInstant;
  run(s, &naive_inner);
  s = paper();
  s.schemes.command_hold = HoldOrder::kZero;
  run(s, &naive_hold);
  EXPECT_GT(naive_inner.max_abs_err_y2, 20.0 * best.max_abs_err_y2);
  EXPECT_GT(naive_inner.max_abs_err_y1, 20.0 * best.max_abs_err_y1);
  EXPECT_GT(naive_hold.max_abs_err_y2, 20.0 * best.max_abs_err_y2);
}

TEST(ClosedLoop, the_plant_integrator_is_not_what_limits_the_accuracy) {
  SimulationSummary by_default, fine;
  run(paper(), &by_default);
  Scenario s = paper();
  s.rates.plant_substeps = 16;
  run(s, &fine);
  EXPECT_NEAR(by_default.max_abs_err_y2, fine.max_abs_err_y2, 0.01 * fine.max_abs_err_y2);
  EXPECT_NEAR(by_default.max_abs_err_y1, fine.max_abs_err_y1, 0.01 * fine.max_abs_err_y1);
}

TEST(ClosedLoop, the_response_is_the_same_for_every_delay_below_tau_max) {
  std::vector<std::vector<RecordRow>> runs;
  for (double tau : {0.1, 0.3, 0.45}) {
    Scenario s = paper();
    s.links.tau_up = tau;
    SimulationSummary summary;
    runs.push_back(run(s, &summary));
    EXPECT_LE(summary.max_abs_err_y2, 1e-4) << "tau " << tau;
    EXPECT_LE(summary.max_abs_err_y1, 1e-4) << "tau " << tau;
  }
  double max_difference = 0.0;
  for (std::size_t i = 0; i < runs[0].size(); ++i) {
    for (std::size_t k = 1; k < runs.size(); ++k) {
      max_difference = std::max(max_difference, std::abs(runs[k][i].y2 - runs[0][i].y2));
      max_difference = std::max(max_difference, std::abs(runs[k][i].y1 - runs[0][i].y1));
    }
  }
  EXPECT_LE(max_difference, 2e-4);
}

TEST(ClosedLoop, a_nonzero_downlink_delay_shifts_the_heading_by_tau_down) {
  Scenario s = paper();
  s.links.tau_up = 0.2;
  s.links.tau_down = 0.1;
  SimulationSummary summary;
  const auto rows = run(s, &summary);
  EXPECT_LE(summary.max_abs_err_y2, 1e-4);  // against y_m(t - tau_down)
  // The heading starts to move only tau_down after the 0.5 s step.
  for (const RecordRow& r : rows) {
    if (r.time < 0.6 - 1e-9) {
      EXPECT_NEAR(r.y2, 1.0, 1e-5) << r.time;
    }
  }
}

// With a 0.01 rad mismatch in the delayed-heading history, y2 - y_m follows the
// rightmost root of (s + chi1)(s^2 + chi2 s + chi3 exp(-s tau)).
void expect_rate_of_rightmost_root(double tau) {
  Scenario s = paper();
  s.commands.heading.steps.clear();
  s.commands.linear_velocity.steps.clear();
  s.disturbance.heading_history_offset = 0.01;
  s.duration = 30.0;
  s.rates.record = 100.0;
  const GrowthMeasurement m = measure_growth(s, tau, 2.0, 1e-9);
  ASSERT_TRUE(m.fit.ok);
  EXPECT_NEAR(m.fit.rate, m.rightmost_root.real(), 0.10 * std::abs(m.rightmost_root.real()))
      << "tau " << tau << " fitted " << m.fit.rate << " root " << m.rightmost_root;
}

TEST(ClosedLoop, beyond_tau_max_a_disturbance_grows_at_the_rate_of_the_rightmost_root) {
  expect_rate_of_rightmost_root(0.55);
}

TEST(ClosedLoop, below_tau_max_a_disturbance_decays_at_the_rate_of_the_rightmost_root) {
  expect_rate_of_rightmost_root(0.45);
}

TEST(ClosedLoop, runs_are_deterministic_and_noise_follows_its_seed) {
  Scenario s = paper();
  s.duration = 1.0;
  s.noise.heading_std = 1e-4;
  s.noise.heading_rate_std = 1e-3;
  const auto a = run(s), b = run(s);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) ASSERT_EQ(record_values(a[i]), record_values(b[i])) << i;
  s.noise.seed = 2;
  const auto c = run(s);
  EXPECT_NE(record_values(a.back()), record_values(c.back()));
}

// The paper has no voltage limit; real drives do. At +-4 V (the paper scenario peaks at
// 4.77 V) the step saturates the drives: model matching is lost while they are clipped,
// the loop stays bounded, and it returns to the model once they are not.
TEST(ClosedLoop, voltage_saturation_is_counted_and_costs_model_matching_only_while_it_lasts) {
  SimulationSummary free_run, clipped;
  run(paper(), &free_run);
  Scenario s = paper();
  s.safety.voltage_limit = 4.0;
  s.duration = 8.0;
  const auto rows = run(s, &clipped);
  EXPECT_EQ(free_run.saturated_steps, 0);
  EXPECT_GT(clipped.saturated_steps, 0);
  EXPECT_TRUE(clipped.all_finite);
  EXPECT_LE(clipped.peak_voltage, 4.0);
  EXPECT_GT(clipped.max_abs_err_y2, 100.0 * free_run.max_abs_err_y2);
  double late = 0.0;
  for (const RecordRow& r : rows) {
    if (r.time >= 7.0) late = std::max(late, std::abs(r.err_y2));
  }
  EXPECT_LT(late, 0.05 * clipped.max_abs_err_y2);
}

// all_finite speaks for every column written to run.csv: it claimed "true" while w2,
// w2_tilde and g were NaN (only y1, y2 and the voltages were looked at).
TEST(ClosedLoop, all_finite_is_false_when_any_recorded_column_is_not_finite) {
  const Scenario s = paper();
  const auto summary_of = [&s](double g, double w2) {
    RunRecorder recorder(s);
    recorder.on_operator(OperatorReport{0, 1.0, 0.5, g});
    RobotReport robot;
    robot.w2 = w2;
    recorder.on_robot(robot);
    std::vector<RecordRow> rows;
    recorder.take_rows(rows);
    EXPECT_EQ(rows.size(), 1u);
    return recorder.summary();
  };
  EXPECT_TRUE(summary_of(1.0, 0.0).all_finite);
  EXPECT_FALSE(summary_of(std::nan(""), 0.0).all_finite);
  EXPECT_FALSE(summary_of(1.0, -INFINITY).all_finite);
}

TEST(ClosedLoop, a_torque_pulse_is_rejected_and_the_loop_returns_to_the_model) {
  Scenario s = paper();
  s.disturbance.torque_pulses.push_back(TorquePulse{2.0, 0.05, 0.3, -0.3});
  s.duration = 8.0;
  SimulationSummary summary;
  const auto rows = run(s, &summary);
  EXPECT_GT(summary.max_abs_err_y2, 1e-2);  // the pulse does push the heading off the model
  EXPECT_TRUE(summary.all_finite);
  // ... and the loop pulls it back at the rightmost root's rate (-1.166 1/s at tau = 0.3:
  // about exp(-1.166 * 5) = 0.003 of the peak five seconds later).
  double late = 0.0;
  for (const RecordRow& r : rows) {
    if (r.time >= 7.0) late = std::max(late, std::abs(r.err_y2));
  }
  EXPECT_LT(late, 0.02 * summary.max_abs_err_y2);
}

}  // namespace
}  // namespace ddmr::core
