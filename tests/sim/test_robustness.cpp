// Robustness (docs/robustness.md): the true plant apart from the nominal model, the
// heading sensor's quantization and biases, and the tau sweep's flags for fits that
// cannot be trusted (saturated drives, two rightmost modes too close to separate).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "core/config/scenario_yaml.hpp"
#include "core/nodes/simulation.hpp"
#include "core/nodes/stations.hpp"
#include "core/record/run_recorder.hpp"

namespace ddmr::core {
namespace {

Scenario paper() { return load_scenario(DDMR_SOURCE_DIR "/deploy/scenarios/paper.yaml"); }

std::vector<RecordRow> run(const Scenario& s, SimulationSummary* summary = nullptr) {
  std::vector<RecordRow> rows;
  SimulationHooks hooks;
  hooks.on_record = [&rows](const RecordRow& r) { rows.push_back(r); };
  const SimulationSummary out = simulate(s, hooks);
  if (summary) *summary = out;
  return rows;
}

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
  const HeadingSample sensed = robot.sense();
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

TEST(Robustness, quantization_costs_matching_of_the_order_of_the_resolution) {
  Scenario s = paper();
  s.heading_sensor.resolution = 1e-4;
  const double worst = max_abs_err_y2(run(s));
  EXPECT_GT(worst, 1e-5);  // it is felt...
  EXPECT_LT(worst, 2e-3);  // ... and stays of the resolution's order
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

}  // namespace
}  // namespace ddmr::core
