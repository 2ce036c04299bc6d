// Robustness (docs/robustness.md): the true plant apart from the nominal model, the
// heading sensor's quantization and biases, and the tau sweep's flags for fits that
// cannot be trusted (saturated drives, two rightmost modes too close to separate).
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "core/config/scenario_yaml.hpp"
#include "core/control/linearised_loop.hpp"
#include "core/nodes/simulation.hpp"
#include "closed_loop_runs.hpp"
#include "core/nodes/stations.hpp"
#include "core/record/run_recorder.hpp"

namespace ddmr::core {
namespace {

using testing_runs::paper;
using testing_runs::run;

double max_abs_err_y2(const std::vector<RecordRow>& rows) {
  double m = 0.0;
  for (const RecordRow& r : rows) m = std::max(m, std::abs(r.err_y2));
  return m;
}

// Every value of every row equal (==, so byte for byte in run.csv).
void expect_identical(const std::vector<RecordRow>& a, const std::vector<RecordRow>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) ASSERT_EQ(record_values(a[i]), record_values(b[i])) << "row " << i;
}

// ----- model error and the sensor ---------------------------------------------------

TEST(Robustness, an_explicitly_zero_model_and_sensor_error_runs_exactly_as_none) {
  const Scenario none = paper();
  Scenario zero = none;
  std::string every_key;
  for (const RobotParamField& f : robot_param_fields()) every_key += std::string(every_key.empty() ? "" : ", ") + f.name + ": 0";
  apply_override(zero, "plant_error", "{" + every_key + "}");
  apply_override(zero, "heading_sensor", "{resolution: 0, bias: 0, rate_bias: 0}");
  SimulationSummary s_none, s_zero;
  const auto a = run(none, &s_none), b = run(zero, &s_zero);
  expect_identical(a, b);
  EXPECT_EQ(s_none.max_abs_err_y2, s_zero.max_abs_err_y2);
  EXPECT_EQ(s_none.peak_voltage, s_zero.peak_voltage);
  EXPECT_EQ(s_none.max_voltage_step, s_zero.max_voltage_step);
  // ... and the comparison sees the smallest error there is.
  Scenario tiny = none;
  tiny.plant_error.relative[2] = 1e-9;  // chassis_mass
  EXPECT_NE(record_values(run(tiny).back()), record_values(a.back()));
}

TEST(Robustness, the_plant_integrates_the_true_robot_and_the_station_keeps_the_nominal_one) {
  Scenario s = paper();
  s.plant_error.relative[2] = 0.1;  // chassis_mass
  const SimulatedRobot robot(s);
  EXPECT_EQ(robot.plant().params().chassis_mass, 1.1 * s.robot.chassis_mass);
  EXPECT_EQ(robot.station().model().params().chassis_mass, s.robot.chassis_mass);
}

// The matching degrades continuously with the size of the model error: small for a
// small error, larger for every larger one, about in proportion at first.
TEST(Robustness, matching_degrades_continuously_as_the_mass_error_grows) {
  std::vector<double> worst;
  for (const double error : {0.0, 0.01, 0.02, 0.05, 0.10}) {
    Scenario s = paper();
    s.plant_error.relative[2] = error;  // chassis_mass
    worst.push_back(max_abs_err_y2(run(s)));
  }
  for (std::size_t i = 1; i < worst.size(); ++i) {
    EXPECT_GT(worst[i], worst[i - 1]) << "error #" << i << ": " << worst[i] << " vs " << worst[i - 1];
  }
  EXPECT_LT(worst[0], 1e-5);  // the exact model: the discretisation floor
  EXPECT_LT(worst[1], 1e-3);  // 1 %: still small against the 0.2 rad step
  // Continuous: 1 % costs about half of what 2 % does (linear for small errors).
  const double ratio = (worst[1] - worst[0]) / (worst[2] - worst[0]);
  EXPECT_GT(ratio, 0.35);
  EXPECT_LT(ratio, 0.65);
}

TEST(Robustness, the_sensor_reports_the_quantized_and_biased_heading) {
  Scenario s = paper();
  s.heading_sensor.resolution = 2.0 * 3.14159265358979323846 / 4096.0;
  s.heading_sensor.bias = 0.002;
  s.heading_sensor.rate_bias = -0.001;
  const SimulatedRobot robot(s);
  const HeadingSample sensed = robot.sense(0);
  const double q = s.heading_sensor.resolution;
  EXPECT_EQ(sensed.phi, q * std::round(robot.state()[kPhi] / q) + 0.002);
  EXPECT_EQ(sensed.phi_rate, robot.plant().heading_rate(robot.state()) - 0.001);
}

// A bias enters every heading sample, so the loop makes the SENSED heading follow y_m:
// the true heading settles off by the bias (noise, entering layer 2 only, would not do that).
TEST(Robustness, a_heading_bias_offsets_the_true_heading_by_minus_the_bias) {
  Scenario s = paper();
  s.heading_sensor.bias = 0.01;
  s.duration = 8.0;
  const auto rows = run(s);
  EXPECT_NEAR(rows.back().err_y2, -0.01, 1e-4);
}

// Rounding the heading acts like a measurement error of up to half the resolution: it
// is felt in proportion, and the loop filters it to well below the resolution.
TEST(Robustness, quantization_costs_matching_in_proportion_to_the_resolution) {
  const double exact = max_abs_err_y2(run(paper()));
  std::vector<double> worst;
  for (const double resolution : {1e-3, 1e-2}) {
    Scenario s = paper();
    s.heading_sensor.resolution = resolution;
    worst.push_back(max_abs_err_y2(run(s)));
    EXPECT_GT(worst.back(), 5.0 * exact) << resolution;
    EXPECT_LT(worst.back(), 0.5 * resolution) << resolution;
  }
  EXPECT_GT(worst[1], 5.0 * worst[0]);
}

// ----- the tau sweep's flags -----------------------------------------------------------

Scenario stability_run(const DesignParams& design) {
  Scenario s = paper();
  s.design = design;
  s.commands.heading.steps.clear();
  s.commands.linear_velocity.steps.clear();
  s.disturbance.heading_history_offset = 0.01;
  s.duration = 30.0;
  s.rates.record = 100.0;
  return s;
}

TEST(Robustness, the_paper_design_fits_are_not_flagged) {
  for (const double tau : {0.3, 0.45, 0.55}) {
    const GrowthMeasurement m = measure_growth(stability_run(DesignParams{}), tau, 2.0, 1e-9);
    EXPECT_EQ(m.saturated_steps, 0) << tau;
    EXPECT_FALSE(m.roots_too_close(0.2)) << tau << ": " << m.rightmost_root << " " << m.second_root;
  }
}

// A design that grows faster than the paper's (chi3 = 1000: tau_max = 0.337 s) at
// tau = 0.4 s: its disturbance reaches the 24 V limit within the 30 s window, and the
// clipped loop grows about 16 % slower than the root. The flag says so; without the
// limit the same fit agrees with the root.
TEST(Robustness, a_fit_whose_window_saw_saturated_drives_is_flagged) {
  DesignParams fast;
  fast.chi3 = 1000.0;
  Scenario s = stability_run(fast);
  const GrowthMeasurement clipped = measure_growth(s, 0.4, 2.0, 1e-9);
  ASSERT_TRUE(clipped.fit.ok);
  EXPECT_GT(clipped.saturated_steps, 0);
  EXPECT_LT(clipped.fit.rate, 0.9 * clipped.rightmost_root.real()) << clipped.fit.rate << " " << clipped.rightmost_root;

  s.safety.voltage_limit = std::numeric_limits<double>::max();  // what --no-voltage-limit sets
  const GrowthMeasurement free_run = measure_growth(s, 0.4, 2.0, 1e-9);
  ASSERT_TRUE(free_run.fit.ok);
  EXPECT_EQ(free_run.saturated_steps, 0);
  EXPECT_NEAR(free_run.fit.rate, free_run.rightmost_root.real(), 0.03 * free_run.rightmost_root.real());
}

// Saturation before the fit's window (here: only in the first second's transient) is
// not the fit's concern.
TEST(Robustness, saturation_outside_the_fit_window_is_not_counted_against_the_fit) {
  Scenario s = stability_run(DesignParams{});
  s.disturbance.torque_pulses = {{0.1, 0.05, 30.0, -30.0}};  // a kick the drives cannot follow at 24 V
  SimulationSummary whole_run;
  run(s, &whole_run);
  ASSERT_GT(whole_run.saturated_steps, 0);
  const GrowthMeasurement m = measure_growth(s, 0.3, 2.0, 1e-9);
  ASSERT_TRUE(m.fit.ok);
  EXPECT_EQ(m.saturated_steps, 0);
}

// The paper's design at tau = 0.7 s without the voltage limit: the growing oscillation
// drives the heading rate beyond the screens' bound, the robot stops, and the fit
// measures the stop, not the mode. Flagged; at 0.6 s the robot stays in closed loop.
TEST(Robustness, a_fit_whose_window_saw_the_safe_mode_is_flagged) {
  Scenario s = stability_run(DesignParams{});
  s.safety.voltage_limit = std::numeric_limits<double>::max();
  const GrowthMeasurement stopped = measure_growth(s, 0.7, 2.0, 1e-9);
  EXPECT_GT(stopped.safe_mode_rows, 0);
  EXPECT_EQ(stopped.saturated_steps, 0);
  const GrowthMeasurement engaged = measure_growth(s, 0.6, 2.0, 1e-9);
  EXPECT_EQ(engaged.safe_mode_rows, 0);
}

// chi1 = 1.6 next to the quadratic factor's rightmost root at tau = 0.3 s (chi3 =
// chi2 makes it real, at -1.656): two real modes of nearly equal rate, which the fit
// mixes (it lands outside both). Flagged; chi1 = 1.0, far from it, is not.
TEST(Robustness, a_fit_whose_two_rightmost_modes_are_too_close_is_flagged) {
  DesignParams close;
  close.chi1 = 1.6;
  close.chi3 = close.chi2;
  const GrowthMeasurement m = measure_growth(stability_run(close), 0.3, 2.0, 1e-9);
  EXPECT_NEAR(m.rightmost_root.real(), -1.6, 1e-9);
  EXPECT_EQ(m.rightmost_root.imag(), 0.0);
  EXPECT_NEAR(m.second_root.real(), -1.656, 1e-3);
  EXPECT_EQ(m.second_root.imag(), 0.0);
  EXPECT_TRUE(m.roots_too_close(0.2));
  EXPECT_EQ(m.saturated_steps, 0);

  close.chi1 = 1.0;
  const GrowthMeasurement apart = measure_growth(stability_run(close), 0.3, 2.0, 1e-9);
  EXPECT_FALSE(apart.roots_too_close(0.2)) << apart.rightmost_root << " " << apart.second_root;
  EXPECT_NEAR(apart.fit.rate, apart.rightmost_root.real(), 0.03 * std::abs(apart.rightmost_root.real()));
}

// ----- robust stability: predicted by the linearised true loop, measured ----------

std::size_t parameter_index(const char* name) {
  const auto& f = robot_param_fields();
  for (std::size_t i = 0; i < f.size(); ++i) {
    if (std::string(f[i].name) == name) return i;
  }
  throw std::invalid_argument(name);
}

Scenario with_error(Scenario s, const char* parameter, double error) {
  s.plant_error.relative[parameter_index(parameter)] = error;
  s.validate();
  return s;
}

// Two perturbed plants, one that decays and one that grows at tau = 0.3 s: the fitted
// rate of y2 - y_m agrees with the linearised true loop's root, and not with the
// design's p_a (which the exact model would have).
TEST(Robustness, the_linearised_true_loop_predicts_the_fitted_rate_of_perturbed_plants) {
  const Complex nominal = analyse_stability(DesignParams{}, 0.3).rightmost_root;
  for (const auto& [parameter, error] : {std::pair{"torque_constant", 0.2}, std::pair{"chassis_inertia", -0.8}}) {
    const Scenario s = with_error(stability_run(DesignParams{}), parameter, error);
    const GrowthMeasurement m = measure_growth(s, 0.3, 2.0, 1e-9);
    ASSERT_TRUE(m.fit.ok) << parameter;
    EXPECT_EQ(m.saturated_steps, 0) << parameter;
    EXPECT_FALSE(m.roots_too_close(0.2)) << parameter;
    const double predicted = m.rightmost_root.real();
    EXPECT_NEAR(m.fit.rate, predicted, 0.05 * std::abs(predicted)) << parameter << " " << error;
    EXPECT_GT(std::abs(m.fit.rate - nominal.real()), 0.2 * std::abs(nominal.real())) << parameter;
  }
}

// The tolerated error is where the simulated loop turns: a plant 5 points inside it
// decays, one 5 points beyond grows.
TEST(Robustness, a_plant_inside_the_tolerated_error_decays_and_one_beyond_it_grows) {
  const Scenario base = stability_run(DesignParams{});
  const ParameterTolerance t = tolerated_error(loop_model(base), parameter_index("chassis_inertia"), 0.3, 0.9);
  ASSERT_FALSE(t.below_capped);
  ASSERT_GT(t.below, 0.1);
  const GrowthMeasurement inside = measure_growth(with_error(base, "chassis_inertia", -(t.below - 0.05)), 0.3, 2.0, 1e-9);
  const GrowthMeasurement beyond = measure_growth(with_error(base, "chassis_inertia", -(t.below + 0.05)), 0.3, 2.0, 1e-9);
  ASSERT_TRUE(inside.fit.ok);
  ASSERT_TRUE(beyond.fit.ok);
  EXPECT_LT(inside.fit.rate, 0.0);
  EXPECT_GT(beyond.fit.rate, 0.0);
  EXPECT_EQ(beyond.saturated_steps, 0);
}

// The design ddmr-design finds at tau = 0.3 s with chi2 <= the paper's (docs/design-synthesis.md)
// sits on a cluster: a near-double root of the quadratic factor at -3.2822 with -chi1 =
// -3.2855 beside it, so the error decays like (A + B t + C t^2) e^{-x t} and a plain
// exponential fit lands near -x + 2/t. Fitting ln|e| = c0 + c1 ln t + c2 t instead takes the
// polynomial factor out: c2 is the decay, confirmed within 5 % of the root.
TEST(Robustness, the_synthesised_design_decays_at_its_predicted_rate) {
  DesignParams best;
  best.chi1 = 3.285470542;
  best.chi2 = 217.2061;
  best.chi3 = 262.2964464;
  const GrowthMeasurement m = measure_growth(stability_run(best), 0.3, 2.0, 1e-9);
  ASSERT_EQ(m.saturated_steps, 0);
  Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
  int used = 0;
  for (std::size_t i = 0; i < m.time.size(); ++i) {
    const double t = m.time[i], e = std::abs(m.err_y2[i]);
    if (t < 2.0 || e < 1e-9) continue;
    const Eigen::Vector3d row(1.0, std::log(t), t);
    normal += row * row.transpose();
    rhs += row * std::log(e);
    ++used;
  }
  ASSERT_GT(used, 100);
  const double decay = normal.ldlt().solve(rhs)[2];
  EXPECT_NEAR(decay, m.rightmost_root.real(), 0.05 * std::abs(m.rightmost_root.real()))
      << "plain exponential fit " << m.fit.rate;
}

}  // namespace
}  // namespace ddmr::core
