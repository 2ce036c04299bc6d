// Scenario loading: the paper file, the round trip through to_yaml, one test per kind
// of bad input and per validation rule (each checks the field and the rule), garbage
// inputs, and command-line overrides.
#include "core/config/scenario_yaml.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <string>

#include "core/base/config_error.hpp"

#ifndef DDMR_SOURCE_DIR
#define DDMR_SOURCE_DIR "."
#endif

namespace ddmr::core {
namespace {

// The required keys only; every other value takes its default.
const std::string kMinimal = R"(design: {chi1: 1.42662, chi2: 217.2061, chi3: 676.2171, k2: 0.1}
reference_model:
  time_constants: [0.04, 0.05, 0.06]
links:
  tau_up: 0.3
  tau_down: 0
commands:
  linear_velocity:
    - {at: 0.5, value: 0.55}
  heading:
    - {at: 0.5, value: 1.2}
duration: 4
)";

// kMinimal with one piece of text replaced (the replaced text must be there).
std::string edited(const std::string& from, const std::string& to) {
  std::string text = kMinimal;
  const std::size_t at = text.find(from);
  if (at == std::string::npos) {
    ADD_FAILURE() << "test bug: '" << from << "' is not in the minimal scenario";
    return text;
  }
  return text.replace(at, from.size(), to);
}

std::string with_extra(const std::string& yaml) { return kMinimal + yaml; }

// The ConfigError of parsing `text`; a test failure if it parses.
ConfigError error_of(const std::string& text) {
  try {
    parse_scenario(text, "test.yaml");
  } catch (const ConfigError& e) {
    return e;
  }
  ADD_FAILURE() << "expected a ConfigError for:\n" << text;
  return ConfigError("<none>", "<no error>");
}

ConfigError override_error(Scenario& s, const std::string& key, const std::string& value) {
  try {
    apply_override(s, key, value);
  } catch (const ConfigError& e) {
    return e;
  }
  ADD_FAILURE() << "expected a ConfigError for the override " << key << " = " << value;
  return ConfigError("<none>", "<no error>");
}

#define EXPECT_CONFIG_ERROR(error, expected_field, rule_part)  \
  do {                                                         \
    const ConfigError e_ = (error);                            \
    EXPECT_EQ(e_.field(), expected_field) << e_.what();        \
    EXPECT_NE(e_.rule().find(rule_part), std::string::npos)    \
        << "rule '" << e_.rule() << "' lacks '" << (rule_part) << "'"; \
  } while (0)

void expect_same_schedule(const StepSchedule& a, const StepSchedule& b) {
  ASSERT_EQ(a.steps.size(), b.steps.size());
  for (std::size_t i = 0; i < a.steps.size(); ++i) {
    EXPECT_EQ(a.steps[i].at, b.steps[i].at) << i;
    EXPECT_EQ(a.steps[i].value, b.steps[i].value) << i;
  }
}

// Field by field, doubles compared exactly.
void expect_same(const Scenario& a, const Scenario& b) {
  EXPECT_EQ(a.name, b.name);
  const RobotParams& ra = a.robot;
  const RobotParams& rb = b.robot;
  EXPECT_EQ(ra.wheel_radius, rb.wheel_radius);
  EXPECT_EQ(ra.half_track, rb.half_track);
  EXPECT_EQ(ra.chassis_mass, rb.chassis_mass);
  EXPECT_EQ(ra.wheel_mass, rb.wheel_mass);
  EXPECT_EQ(ra.com_offset, rb.com_offset);
  EXPECT_EQ(ra.chassis_inertia, rb.chassis_inertia);
  EXPECT_EQ(ra.wheel_axle_inertia, rb.wheel_axle_inertia);
  EXPECT_EQ(ra.wheel_diameter_inertia, rb.wheel_diameter_inertia);
  EXPECT_EQ(ra.armature_resistance, rb.armature_resistance);
  EXPECT_EQ(ra.armature_inductance, rb.armature_inductance);
  EXPECT_EQ(ra.torque_constant, rb.torque_constant);
  EXPECT_EQ(ra.back_emf_constant, rb.back_emf_constant);
  EXPECT_EQ(ra.viscous_friction, rb.viscous_friction);
  EXPECT_EQ(a.inner.lambda01, b.inner.lambda01);
  EXPECT_EQ(a.inner.lambda11, b.inner.lambda11);
  EXPECT_EQ(a.design.chi1, b.design.chi1);
  EXPECT_EQ(a.design.chi2, b.design.chi2);
  EXPECT_EQ(a.design.chi3, b.design.chi3);
  EXPECT_EQ(a.design.k2, b.design.k2);
  EXPECT_EQ(a.reference_model.time_constants, b.reference_model.time_constants);
  EXPECT_EQ(a.reference_model.gain, b.reference_model.gain);
  EXPECT_EQ(a.reference_model.numerator, b.reference_model.numerator);
  EXPECT_EQ(a.reference_model.denominator, b.reference_model.denominator);
  EXPECT_EQ(a.links.tau_up, b.links.tau_up);
  EXPECT_EQ(a.links.tau_down, b.links.tau_down);
  EXPECT_EQ(a.rates.inner, b.rates.inner);
  EXPECT_EQ(a.rates.sensor, b.rates.sensor);
  EXPECT_EQ(a.rates.outer, b.rates.outer);
  EXPECT_EQ(a.rates.record, b.rates.record);
  EXPECT_EQ(a.rates.plant_substeps, b.rates.plant_substeps);
  EXPECT_EQ(a.schemes.inner_loop, b.schemes.inner_loop);
  EXPECT_EQ(a.schemes.command_hold, b.schemes.command_hold);
  EXPECT_EQ(a.schemes.heading_hold, b.schemes.heading_hold);
  EXPECT_EQ(a.operating_point.linear_velocity, b.operating_point.linear_velocity);
  EXPECT_EQ(a.operating_point.heading, b.operating_point.heading);
  expect_same_schedule(a.commands.linear_velocity, b.commands.linear_velocity);
  expect_same_schedule(a.commands.heading, b.commands.heading);
  EXPECT_EQ(a.disturbance.heading_history_offset, b.disturbance.heading_history_offset);
  ASSERT_EQ(a.disturbance.torque_pulses.size(), b.disturbance.torque_pulses.size());
  for (std::size_t i = 0; i < a.disturbance.torque_pulses.size(); ++i) {
    const TorquePulse& pa = a.disturbance.torque_pulses[i];
    const TorquePulse& pb = b.disturbance.torque_pulses[i];
    EXPECT_EQ(pa.start, pb.start);
    EXPECT_EQ(pa.duration, pb.duration);
    EXPECT_EQ(pa.left, pb.left);
    EXPECT_EQ(pa.right, pb.right);
  }
  EXPECT_EQ(a.noise.heading_std, b.noise.heading_std);
  EXPECT_EQ(a.noise.heading_rate_std, b.noise.heading_rate_std);
  EXPECT_EQ(a.noise.seed, b.noise.seed);
  EXPECT_EQ(a.plant_error.relative, b.plant_error.relative);
  EXPECT_EQ(a.heading_sensor.resolution, b.heading_sensor.resolution);
  EXPECT_EQ(a.heading_sensor.bias, b.heading_sensor.bias);
  EXPECT_EQ(a.heading_sensor.rate_bias, b.heading_sensor.rate_bias);
  EXPECT_EQ(a.duration, b.duration);
  EXPECT_EQ(a.output, b.output);
}

const std::string kPaperPath = std::string(DDMR_SOURCE_DIR) + "/deploy/scenarios/paper.yaml";

// ----- the paper scenario -------------------------------------------------------

TEST(Scenario, paper_yaml_loads_with_the_values_of_spec_section_8) {
  const Scenario s = load_scenario(kPaperPath);
  EXPECT_EQ(s.name, "paper");
  const RobotParams defaults;
  EXPECT_EQ(s.robot.wheel_radius, 0.0975);
  EXPECT_EQ(s.robot.half_track, 0.165);
  EXPECT_EQ(s.robot.chassis_mass, 9.0);
  EXPECT_EQ(s.robot.wheel_mass, 0.5);
  EXPECT_EQ(s.robot.com_offset, 0.05);
  EXPECT_EQ(s.robot.chassis_inertia, 0.15);
  EXPECT_EQ(s.robot.wheel_axle_inertia, 0.0025);
  EXPECT_EQ(s.robot.wheel_diameter_inertia, 0.0012);
  EXPECT_EQ(s.robot.armature_resistance, 0.71);
  EXPECT_EQ(s.robot.armature_inductance, 0.66e-3);
  EXPECT_EQ(s.robot.torque_constant, 0.45);
  EXPECT_EQ(s.robot.back_emf_constant, 0.45);
  EXPECT_EQ(s.robot.viscous_friction, 0.01);
  EXPECT_EQ(s.robot.armature_inductance, defaults.armature_inductance);
  EXPECT_EQ(s.inner.lambda01, 100.0);
  EXPECT_EQ(s.inner.lambda11, 20.0);
  EXPECT_EQ(s.design.chi1, 1.42662);
  EXPECT_EQ(s.design.chi2, 217.2061);
  EXPECT_EQ(s.design.chi3, 676.2171);
  EXPECT_EQ(s.design.k2, 0.1);
  EXPECT_EQ(s.reference_model.time_constants, (std::vector<double>{0.04, 0.05, 0.06}));
  EXPECT_EQ(s.reference_model.gain, 1.0);
  EXPECT_TRUE(s.reference_model.numerator.empty());
  EXPECT_TRUE(s.reference_model.denominator.empty());
  EXPECT_EQ(s.links.tau_up, 0.3);
  EXPECT_EQ(s.links.tau_down, 0.0);
  EXPECT_EQ(s.links.total(), 0.3);
  EXPECT_EQ(s.rates.inner, 10000.0);
  EXPECT_EQ(s.rates.sensor, 1000.0);
  EXPECT_EQ(s.rates.outer, 1000.0);
  EXPECT_EQ(s.rates.record, 1000.0);
  EXPECT_EQ(s.rates.plant_substeps, 2);
  EXPECT_EQ(s.schemes.inner_loop, InnerLoopScheme::kMidpointPrediction);
  EXPECT_EQ(s.schemes.command_hold, HoldOrder::kSecond);
  EXPECT_EQ(s.schemes.heading_hold, HoldOrder::kSecond);
  EXPECT_EQ(s.operating_point.linear_velocity, 0.5);
  EXPECT_EQ(s.operating_point.heading, 1.0);
  // w1 = 0.5 then 0.55 from 0.5 s; r = 1.0 then 1.2 from 0.5 s.
  const double y1 = s.operating_point.linear_velocity, y2 = s.operating_point.heading;
  EXPECT_EQ(s.commands.linear_velocity.value_at(0.0, y1), 0.5);
  EXPECT_EQ(s.commands.linear_velocity.value_at(0.4999, y1), 0.5);
  EXPECT_EQ(s.commands.linear_velocity.value_at(0.5, y1), 0.55);
  EXPECT_EQ(s.commands.linear_velocity.value_at(4.0, y1), 0.55);
  EXPECT_EQ(s.commands.heading.value_at(0.4999, y2), 1.0);
  EXPECT_EQ(s.commands.heading.value_at(0.5, y2), 1.2);
  EXPECT_EQ(s.commands.heading.value_at(4.0, y2), 1.2);
  EXPECT_EQ(s.disturbance.heading_history_offset, 0.0);
  EXPECT_TRUE(s.disturbance.torque_pulses.empty());
  EXPECT_EQ(s.noise.heading_std, 0.0);
  EXPECT_EQ(s.noise.heading_rate_std, 0.0);
  EXPECT_EQ(s.duration, 4.0);
  EXPECT_EQ(s.output, "out/paper");
}

TEST(Scenario, paper_yaml_round_trips_through_to_yaml) {
  const Scenario s = load_scenario(kPaperPath);
  const std::string yaml = to_yaml(s);
  const Scenario back = parse_scenario(yaml, "to_yaml");
  expect_same(s, back);
  EXPECT_EQ(to_yaml(back), yaml);
}

// ----- defaults, names and the round trip ----------------------------------------

TEST(Scenario, a_file_with_only_the_required_keys_takes_the_struct_defaults) {
  const Scenario s = parse_scenario(kMinimal, "minimal");
  Scenario expected;  // defaults, with the values kMinimal gives
  expected.reference_model.time_constants = {0.04, 0.05, 0.06};
  expected.commands.linear_velocity.steps = {{0.5, 0.55}};
  expected.commands.heading.steps = {{0.5, 1.2}};
  expected.name = "scenario";
  expected.output = "out/scenario";
  expect_same(s, expected);
}

TEST(Scenario, output_defaults_to_out_slash_the_name) {
  const Scenario s = parse_scenario(with_extra("name: fast_link\n"), "x");
  EXPECT_EQ(s.name, "fast_link");
  EXPECT_EQ(s.output, "out/fast_link");
  EXPECT_EQ(parse_scenario(with_extra("name: a\noutput: /tmp/b\n"), "x").output, "/tmp/b");
}

TEST(Scenario, load_scenario_names_the_run_after_the_file_stem) {
  const std::string path = testing::TempDir() + "/my_run.yaml";
  {
    std::ofstream out(path);
    out << kMinimal;
  }
  const Scenario s = load_scenario(path);
  EXPECT_EQ(s.name, "my_run");
  EXPECT_EQ(s.output, "out/my_run");
}

TEST(Scenario, every_value_round_trips_exactly_through_to_yaml) {
  Scenario s = parse_scenario(kMinimal, "minimal");
  s.name = "odd: name # with \"quotes\"";
  s.output = "out/with space";
  s.robot.com_offset = -0.1 / 3.0;
  s.robot.wheel_radius = 0.1 + 0.2;  // 0.30000000000000004
  s.robot.armature_inductance = 6.6e-4;
  s.design.k2 = std::nextafter(0.1, 1.0);
  s.reference_model.time_constants.clear();
  s.reference_model.numerator = {2.0};
  s.reference_model.denominator = {1.0 / 7.0, 1.0 / 3.0, 1.5, 2.0};
  s.links.tau_up = 0.123456789012345678;
  s.links.tau_down = 1e-7;
  s.rates.inner = 20000.0;
  s.rates.plant_substeps = 7;
  s.schemes.inner_loop = InnerLoopScheme::kSampleInstant;
  s.schemes.command_hold = HoldOrder::kZero;
  s.schemes.heading_hold = HoldOrder::kFirst;
  s.operating_point.heading = -3.0e-300;
  s.commands.heading.steps = {{0.0, 1.0}, {0.25, 1.1}, {1.0 / 3.0, -1.0e4 / 7.0}};
  s.commands.linear_velocity.steps.clear();
  s.disturbance.heading_history_offset = 0.01;
  s.disturbance.torque_pulses = {{1.0, 0.05, 0.2, -0.2}, {2.0, 1e-3, 0.0, 0.7}};
  s.noise.heading_std = 1e-4;
  s.noise.heading_rate_std = 2.5e-3;
  s.noise.seed = std::numeric_limits<std::uint64_t>::max();
  for (std::size_t i = 0; i < kRobotParamCount; ++i) s.plant_error.relative[i] = 0.01 * static_cast<double>(i) - 0.05;
  s.plant_error.relative[2] = 1.0 / 3.0;  // chassis_mass
  s.heading_sensor.resolution = 2.0 * 3.14159265358979323846 / 4096.0;
  s.heading_sensor.bias = -0.1 / 3.0;
  s.heading_sensor.rate_bias = 1e-3;
  s.links.uplink.episodes = {{LinkEpisode::Kind::kOutage, 1.0, 0.5, 0.0}, {LinkEpisode::Kind::kDelay, 2.0, 0.25, 0.4}};
  s.safety.watchdog.overdue_after = 0.07;
  s.safety.stop_deceleration = 2.5;
  s.safety.reengage_time = 0.3;
  s.safety.heading_hold_rate = 1.5;
  s.duration = 2.5;
  s.validate();

  const std::string yaml = to_yaml(s);
  // The nested lists and sections the struct comparison below does not cover.
  EXPECT_NE(yaml.find("kind: delay"), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("extra_delay: 0.4"), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("overdue_after: 0.07"), std::string::npos) << yaml;
  const Scenario back = parse_scenario(yaml, "to_yaml");
  expect_same(s, back);
  EXPECT_EQ(to_yaml(back), yaml);
}

TEST(Scenario, to_yaml_writes_defaults_and_only_the_reference_model_form_in_use) {
  const std::string yaml = to_yaml(parse_scenario(kMinimal, "minimal"));
  for (const char* key : {"robot:", "wheel_radius:", "inner_loop:", "lambda01:", "rates:", "plant_substeps: 2",
                          "operator: 1000", "schemes:", "midpoint_prediction", "operating_point:",
                          "disturbance:", "torque_pulses: []", "noise:", "seed: 1", "output: out/scenario",
                          "plant_error:", "chassis_mass: 0", "heading_sensor:", "resolution: 0", "rate_bias: 0",
                          "gain: 1"}) {
    EXPECT_NE(yaml.find(key), std::string::npos) << key << " missing in\n" << yaml;
  }
  EXPECT_EQ(yaml.find("numerator"), std::string::npos) << yaml;
  EXPECT_EQ(yaml.find("denominator"), std::string::npos) << yaml;
}

TEST(Scenario, an_empty_schedule_holds_the_operating_point) {
  const Scenario s = parse_scenario(edited("    - {at: 0.5, value: 1.2}\n", "    []\n"), "x");
  EXPECT_TRUE(s.commands.heading.steps.empty());
  EXPECT_EQ(s.commands.heading.value_at(3.0, 1.0), 1.0);
}

TEST(Scenario, value_at_is_the_last_step_at_or_before_t) {
  StepSchedule sch;
  sch.steps = {{0.5, 2.0}, {1.0, 3.0}};
  EXPECT_EQ(sch.value_at(0.0, 7.0), 7.0);   // before the first step
  EXPECT_EQ(sch.value_at(0.4999999, 7.0), 7.0);
  EXPECT_EQ(sch.value_at(0.5, 7.0), 2.0);   // a step holds from its own instant on
  EXPECT_EQ(sch.value_at(0.75, 7.0), 2.0);
  EXPECT_EQ(sch.value_at(1.0, 7.0), 3.0);
  EXPECT_EQ(sch.value_at(100.0, 7.0), 3.0);
  EXPECT_EQ(StepSchedule{}.value_at(1.0, 7.0), 7.0);
}

TEST(Scenario, a_torque_pulse_without_left_or_right_applies_zero_there) {
  const Scenario s = parse_scenario(with_extra("disturbance:\n  torque_pulses: [{start: 1, duration: 0.1, left: 0.3}]\n"), "x");
  ASSERT_EQ(s.disturbance.torque_pulses.size(), 1u);
  EXPECT_EQ(s.disturbance.torque_pulses[0].left, 0.3);
  EXPECT_EQ(s.disturbance.torque_pulses[0].right, 0.0);
}

TEST(Scenario, an_empty_optional_section_keeps_its_defaults) {
  const Scenario s = parse_scenario(with_extra("robot:\nnoise: {}\n"), "x");
  EXPECT_EQ(s.robot.wheel_radius, RobotParams{}.wheel_radius);
  EXPECT_EQ(s.noise.seed, 1u);
}

// ----- model error and the heading sensor ------------------------------------------

TEST(Scenario, plant_error_gives_the_true_robot_as_the_nominal_one_times_one_plus_the_error) {
  const Scenario s = parse_scenario(
      with_extra("robot: {chassis_mass: 8}\nplant_error: {chassis_mass: 0.25, viscous_friction: -0.5}\n"), "x");
  const RobotParams actual = s.true_robot();
  EXPECT_EQ(s.robot.chassis_mass, 8.0);  // the nominal robot is untouched
  EXPECT_EQ(actual.chassis_mass, 10.0);
  EXPECT_EQ(actual.viscous_friction, 0.005);
  EXPECT_EQ(actual.wheel_radius, s.robot.wheel_radius);
  EXPECT_TRUE(s.plant_error.any());
  EXPECT_FALSE(parse_scenario(kMinimal, "x").plant_error.any());
}

TEST(Scenario, every_robot_parameter_may_carry_a_plant_error) {
  for (std::size_t i = 0; i < kRobotParamCount; ++i) {
    const RobotParamField& f = robot_param_fields()[i];
    const Scenario s = parse_scenario(with_extra("plant_error: {" + std::string(f.name) + ": 0.1}\n"), "x");
    EXPECT_EQ(s.plant_error.relative[i], 0.1) << f.name;
    EXPECT_EQ(s.true_robot().*f.member, s.robot.*f.member * 1.1) << f.name;
  }
}

TEST(Scenario, a_plant_error_that_makes_the_true_robot_unphysical_is_refused_naming_it) {
  EXPECT_CONFIG_ERROR(error_of(with_extra("plant_error: {chassis_mass: -1}\n")), "plant_error.chassis_mass",
                      "the true chassis_mass = robot.chassis_mass * (1 + -1) = 0 kg, which must be a finite number > 0");
  EXPECT_CONFIG_ERROR(error_of(with_extra("plant_error: {armature_inductance: -2}\n")),
                      "plant_error.armature_inductance", "> 0");
  EXPECT_CONFIG_ERROR(error_of(with_extra("plant_error: {viscous_friction: -1.5}\n")), "plant_error.viscous_friction",
                      ">= 0");
  // A true robot may lose its friction entirely, or have its centre of mass moved behind the axle.
  EXPECT_EQ(parse_scenario(with_extra("plant_error: {viscous_friction: -1}\n"), "x").true_robot().viscous_friction, 0.0);
  EXPECT_LT(parse_scenario(with_extra("plant_error: {com_offset: -3}\n"), "x").true_robot().com_offset, 0.0);
}

TEST(Scenario, plant_error_and_heading_sensor_keys_are_checked_like_every_section) {
  EXPECT_CONFIG_ERROR(error_of(with_extra("plant_error: {chasis_mass: 0.1}\n")), "plant_error.chasis_mass",
                      "did you mean 'chassis_mass'?");
  EXPECT_CONFIG_ERROR(error_of(with_extra("plant_eror: {chassis_mass: 0.1}\n")), "plant_eror",
                      "did you mean 'plant_error'?");
  EXPECT_CONFIG_ERROR(error_of(with_extra("heading_sensor: {resolutoin: 0.01}\n")), "heading_sensor.resolutoin",
                      "did you mean 'resolution'?");
  EXPECT_CONFIG_ERROR(error_of(with_extra("plant_error: {chassis_mass: 5%}\n")), "plant_error.chassis_mass",
                      "must be a number");
  EXPECT_CONFIG_ERROR(error_of(with_extra("heading_sensor: {bias: .inf}\n")), "heading_sensor.bias", "finite");
}

TEST(Scenario, heading_sensor_bounds_are_enforced) {
  EXPECT_CONFIG_ERROR(error_of(with_extra("heading_sensor: {resolution: -0.001}\n")), "heading_sensor.resolution",
                      "[0, pi/2]");
  EXPECT_CONFIG_ERROR(error_of(with_extra("heading_sensor: {resolution: 2}\n")), "heading_sensor.resolution",
                      "[0, pi/2]");
  EXPECT_CONFIG_ERROR(error_of(with_extra("heading_sensor: {bias: 3.5}\n")), "heading_sensor.bias", "pi rad");
  // The screens reject sensed headings beyond their bound: the biased resting heading too.
  EXPECT_CONFIG_ERROR(error_of(with_extra("heading_sensor: {bias: 0.3}\nsafety: {screen: {max_abs_heading: 1.2}}\n")),
                      "heading_sensor.bias", "safety.screen.max_abs_heading = 1.2");
}

TEST(Scenario, the_heading_sensor_quantizes_then_adds_its_biases) {
  HeadingSensor sensor;
  EXPECT_EQ(sensor.heading(1.2345), 1.2345);  // exact by default
  EXPECT_TRUE(std::signbit(sensor.heading(-0.0)));
  sensor.resolution = 0.25;
  EXPECT_EQ(sensor.heading(1.1), 1.0);
  EXPECT_EQ(sensor.heading(1.2), 1.25);
  EXPECT_EQ(sensor.heading(-0.13), -0.25);
  sensor.bias = 0.01;
  EXPECT_DOUBLE_EQ(sensor.heading(1.1), 1.01);
  sensor.rate_bias = -0.5;
  EXPECT_EQ(sensor.heading_rate(2.0), 1.5);
}

// ----- malformed input ------------------------------------------------------------

TEST(Scenario, malformed_yaml_names_the_scenario_with_line_and_column) {
  const ConfigError e = error_of("design: {chi1: 1\nlinks: [1, 2\n");
  EXPECT_EQ(e.field(), "scenario");
  EXPECT_NE(e.rule().find("test.yaml"), std::string::npos) << e.rule();
  EXPECT_NE(e.rule().find("not valid YAML"), std::string::npos) << e.rule();
  EXPECT_NE(e.rule().find("line "), std::string::npos) << e.rule();
  EXPECT_NE(e.rule().find("column "), std::string::npos) << e.rule();
}

TEST(Scenario, an_empty_file_is_rejected) {
  EXPECT_CONFIG_ERROR(error_of(""), "scenario", "is empty");
  EXPECT_CONFIG_ERROR(error_of("# only a comment\n"), "scenario", "is empty");
}

TEST(Scenario, a_top_level_list_is_rejected) {
  EXPECT_CONFIG_ERROR(error_of("- design\n- links\n"), "scenario", "must be a mapping (got a list)");
  EXPECT_CONFIG_ERROR(error_of("just words"), "scenario", "must be a mapping");
}

TEST(Scenario, several_yaml_documents_are_rejected) {
  EXPECT_CONFIG_ERROR(error_of(kMinimal + "---\n" + kMinimal), "scenario", "2 YAML documents");
}

TEST(Scenario, an_unreadable_file_is_a_scenario_error_naming_the_path) {
  EXPECT_CONFIG_ERROR(
      [] {
        try {
          load_scenario("/nonexistent/dir/x.yaml");
        } catch (const ConfigError& e) {
          return e;
        }
        return ConfigError("<none>", "<no error>");
      }(),
      "scenario", "/nonexistent/dir/x.yaml");
}

TEST(Scenario, garbage_never_crashes_and_is_a_config_error) {
  using namespace std::string_literals;
  const std::string garbage[] = {
      "\x00\x01\x02\xff\xfe binary"s,
      "\xef\xbb\xbf\x80\x81:\x82",
      "{{{{{{",
      std::string(20000, '['),
      "- - - - -",
      ":::",
      "\t\tdesign: 1",
      "%YAML 9.9\n--- a",
      "a: &x [*x]",
      "a: *nowhere",
      "? [a, b]\n: 1\n",
      "design: {chi1: {chi1: {chi1: [[[]]]}}}",
      "duration: 4\nduration: 5\n",
      std::string(100000, 'x') + ": 1",
      "\"unterminated",
  };
  for (const std::string& text : garbage) {
    EXPECT_THROW(parse_scenario(text, "garbage"), ConfigError) << text.substr(0, 60);
  }
}

// ----- keys -----------------------------------------------------------------------

TEST(Scenario, an_unknown_key_suggests_the_nearest_valid_name) {
  EXPECT_CONFIG_ERROR(error_of(edited("tau_up:", "tau_upp:")), "links.tau_upp", "did you mean 'tau_up'?");
  EXPECT_CONFIG_ERROR(error_of(edited("duration:", "duratoin:")), "duratoin", "did you mean 'duration'?");
  EXPECT_CONFIG_ERROR(error_of(with_extra("robot: {wheel_raduis: 0.1}\n")), "robot.wheel_raduis",
                      "did you mean 'wheel_radius'?");
  EXPECT_CONFIG_ERROR(error_of(with_extra("rates: {Sensor: 500}\n")), "rates.Sensor", "did you mean 'sensor'?");
  EXPECT_CONFIG_ERROR(error_of(with_extra("inner: {lambda01: 50}\n")), "inner", "did you mean 'inner_loop'?");
}

TEST(Scenario, an_unknown_key_far_from_every_name_lists_the_valid_keys) {
  const ConfigError e = error_of(edited("tau_up: 0.3", "tau_up: 0.3\n  bandwidth: 3"));
  EXPECT_EQ(e.field(), "links.bandwidth");
  EXPECT_NE(e.rule().find("unknown key"), std::string::npos) << e.rule();
  EXPECT_EQ(e.rule().find("did you mean"), std::string::npos) << e.rule();
  EXPECT_NE(e.rule().find("tau_up, tau_down"), std::string::npos) << e.rule();
}

TEST(Scenario, an_unknown_key_inside_a_list_item_names_the_item) {
  EXPECT_CONFIG_ERROR(error_of(edited("{at: 0.5, value: 1.2}", "{at: 0.5, valeu: 1.2}")), "commands.heading[0].valeu",
                      "did you mean 'value'?");
}

TEST(Scenario, a_missing_required_key_is_named) {
  EXPECT_CONFIG_ERROR(error_of(edited("  tau_down: 0\n", "")), "links.tau_down", "required");
  EXPECT_CONFIG_ERROR(error_of(edited(" k2: 0.1", "")), "design.k2", "required");
  EXPECT_CONFIG_ERROR(error_of(edited("duration: 4\n", "")), "duration", "required");
}

TEST(Scenario, a_missing_required_section_is_named) {
  EXPECT_CONFIG_ERROR(error_of(edited("design: {chi1: 1.42662, chi2: 217.2061, chi3: 676.2171, k2: 0.1}\n", "")),
                      "design", "required");
  EXPECT_CONFIG_ERROR(error_of(edited("  heading:\n    - {at: 0.5, value: 1.2}\n", "")), "commands.heading",
                      "required");
}

TEST(Scenario, a_missing_key_in_a_list_item_names_the_item) {
  EXPECT_CONFIG_ERROR(error_of(edited("{at: 0.5, value: 1.2}", "{at: 0.5}")), "commands.heading[0].value", "required");
  EXPECT_CONFIG_ERROR(error_of(with_extra("disturbance: {torque_pulses: [{duration: 1}]}\n")),
                      "disturbance.torque_pulses[0].start", "required");
}

TEST(Scenario, a_key_given_twice_is_rejected) {
  EXPECT_CONFIG_ERROR(error_of(edited("  tau_down: 0\n", "  tau_down: 0\n  tau_up: 0.4\n")), "links.tau_up",
                      "twice");
}

TEST(Scenario, a_key_that_is_not_a_name_is_rejected) {
  EXPECT_CONFIG_ERROR(error_of(with_extra("? [a, b]\n: 1\n")), "scenario", "keys must be names");
}

// ----- types ------------------------------------------------------------------------

TEST(Scenario, a_string_where_a_number_is_expected_is_a_type_error) {
  EXPECT_CONFIG_ERROR(error_of(edited("tau_up: 0.3", "tau_up: fast")), "links.tau_up", "must be a number (got 'fast')");
}

TEST(Scenario, a_quoted_number_is_a_string_not_a_number) {
  EXPECT_CONFIG_ERROR(error_of(edited("tau_up: 0.3", "tau_up: \"0.3\"")), "links.tau_up",
                      "must be a number (got the quoted string");
}

TEST(Scenario, a_list_where_a_number_is_expected_is_a_type_error) {
  EXPECT_CONFIG_ERROR(error_of(edited("k2: 0.1", "k2: [0.1]")), "design.k2", "must be a number (got a list)");
  EXPECT_CONFIG_ERROR(error_of(edited("duration: 4", "duration:")), "duration", "must be a number (got nothing)");
}

TEST(Scenario, a_number_where_a_list_is_expected_is_a_type_error) {
  EXPECT_CONFIG_ERROR(error_of(edited("time_constants: [0.04, 0.05, 0.06]", "time_constants: 0.04")),
                      "reference_model.time_constants", "must be a list of numbers");
  EXPECT_CONFIG_ERROR(error_of(edited("    - {at: 0.5, value: 1.2}\n", "    1.2\n")), "commands.heading",
                      "must be a list");
}

TEST(Scenario, a_bad_item_of_a_number_list_is_named_by_index) {
  EXPECT_CONFIG_ERROR(error_of(edited("[0.04, 0.05, 0.06]", "[0.04, x, 0.06]")), "reference_model.time_constants[1]",
                      "must be a number");
}

TEST(Scenario, a_section_that_is_not_a_mapping_is_a_type_error) {
  EXPECT_CONFIG_ERROR(error_of(with_extra("rates: 1000\n")), "rates", "must be a mapping of keys (got '1000')");
  EXPECT_CONFIG_ERROR(error_of(edited("{at: 0.5, value: 1.2}", "[0.5, 1.2]")), "commands.heading[0]",
                      "must be a mapping");
}

TEST(Scenario, a_list_where_a_string_is_expected_is_a_type_error) {
  EXPECT_CONFIG_ERROR(error_of(with_extra("output: [a, b]\n")), "output", "must be a string (got a list)");
}

TEST(Scenario, nan_is_rejected_where_a_finite_number_is_required) {
  EXPECT_CONFIG_ERROR(error_of(edited("chi1: 1.42662", "chi1: .nan")), "design.chi1", "must be a finite number");
}

TEST(Scenario, infinity_is_rejected_where_a_finite_number_is_required) {
  EXPECT_CONFIG_ERROR(error_of(edited("tau_down: 0", "tau_down: .inf")), "links.tau_down", "must be a finite number");
  EXPECT_CONFIG_ERROR(error_of(edited("tau_down: 0", "tau_down: -.Inf")), "links.tau_down", "must be a finite number");
  EXPECT_CONFIG_ERROR(error_of(edited("tau_down: 0", "tau_down: 1e400")), "links.tau_down", "must be a finite number");
}

TEST(Scenario, non_integer_plant_substeps_are_rejected) {
  EXPECT_CONFIG_ERROR(error_of(with_extra("rates: {plant_substeps: 4.5}\n")), "rates.plant_substeps",
                      "must be an integer (got '4.5')");
  EXPECT_CONFIG_ERROR(error_of(with_extra("rates: {plant_substeps: 99999999999}\n")), "rates.plant_substeps",
                      "must be an integer of at most");
}

TEST(Scenario, a_negative_or_fractional_seed_is_rejected) {
  EXPECT_CONFIG_ERROR(error_of(with_extra("noise: {seed: -1}\n")), "noise.seed", "must be a non-negative integer");
  EXPECT_CONFIG_ERROR(error_of(with_extra("noise: {seed: 1.5}\n")), "noise.seed", "must be a non-negative integer");
}

TEST(Scenario, an_unknown_scheme_word_lists_the_valid_words) {
  const ConfigError e = error_of(with_extra("schemes: {inner_loop: midpoint}\n"));
  EXPECT_EQ(e.field(), "schemes.inner_loop");
  EXPECT_NE(e.rule().find("must be one of: sample_instant, midpoint_prediction"), std::string::npos) << e.rule();
  EXPECT_CONFIG_ERROR(error_of(with_extra("schemes: {command_hold: third_order}\n")), "schemes.command_hold",
                      "zero_order, first_order, second_order");
  EXPECT_CONFIG_ERROR(error_of(with_extra("schemes: {heading_hold: second_ordr}\n")), "schemes.heading_hold",
                      "did you mean 'second_order'?");
}

// ----- rules of Scenario::validate ---------------------------------------------------

TEST(Scenario, a_negative_delay_is_rejected) {
  EXPECT_CONFIG_ERROR(error_of(edited("tau_up: 0.3", "tau_up: -0.1")), "links.tau_up", "must be a finite delay >= 0");
}

TEST(Scenario, a_rate_whose_period_is_not_a_multiple_of_the_inner_period_is_rejected) {
  // 800 Hz -> 1.25 ms = 12.5 inner periods of 0.1 ms.
  EXPECT_CONFIG_ERROR(error_of(with_extra("rates: {sensor: 800}\n")), "rates.sensor",
                      "whole multiple of the inner period");
  EXPECT_CONFIG_ERROR(error_of(with_extra("rates: {operator: 800}\n")), "rates.operator",
                      "whole multiple of the inner period");
  EXPECT_CONFIG_ERROR(error_of(with_extra("rates: {record: 20000}\n")), "rates.record",
                      "whole multiple of the inner period");
}

TEST(Scenario, a_rate_without_a_whole_ns_period_or_not_positive_is_rejected) {
  // 3e8 Hz -> 3.33 ns.
  EXPECT_CONFIG_ERROR(error_of(with_extra("rates: {inner: 300000000}\n")), "rates.inner", "whole number of nanoseconds");
  EXPECT_CONFIG_ERROR(error_of(with_extra("rates: {record: 0}\n")), "rates.record", "must be a positive rate");
}

TEST(Scenario, plant_substeps_outside_1_to_1000_are_rejected) {
  EXPECT_CONFIG_ERROR(error_of(with_extra("rates: {plant_substeps: 0}\n")), "rates.plant_substeps", "[1, 1000]");
  EXPECT_CONFIG_ERROR(error_of(with_extra("rates: {plant_substeps: 1001}\n")), "rates.plant_substeps", "[1, 1000]");
}

TEST(Scenario, a_schedule_that_is_not_strictly_increasing_is_rejected) {
  EXPECT_CONFIG_ERROR(error_of(edited("{at: 0.5, value: 1.2}", "{at: 1, value: 1.2}\n    - {at: 1, value: 1.3}")),
                      "commands.heading[1].at", "must be strictly increasing");
}

TEST(Scenario, a_step_before_time_zero_is_rejected) {
  EXPECT_CONFIG_ERROR(error_of(edited("{at: 0.5, value: 0.55}", "{at: -0.5, value: 0.55}")),
                      "commands.linear_velocity[0].at", "must be a finite time >= 0");
}

TEST(Scenario, a_torque_pulse_with_zero_duration_is_rejected) {
  EXPECT_CONFIG_ERROR(error_of(with_extra("disturbance: {torque_pulses: [{start: 1, duration: 0.1}, {start: 2, duration: 0}]}\n")),
                      "disturbance.torque_pulses[1].duration", "must be a finite time > 0");
}

TEST(Scenario, a_torque_pulse_starting_before_zero_is_rejected) {
  EXPECT_CONFIG_ERROR(error_of(with_extra("disturbance: {torque_pulses: [{start: -1, duration: 0.1}]}\n")),
                      "disturbance.torque_pulses[0].start", "must be a finite time >= 0");
}

TEST(Scenario, negative_noise_is_rejected) {
  EXPECT_CONFIG_ERROR(error_of(with_extra("noise: {heading_std: -0.01}\n")), "noise.heading_std", ">= 0");
  EXPECT_CONFIG_ERROR(error_of(with_extra("noise: {heading_rate_std: -1}\n")), "noise.heading_rate_std", ">= 0");
}

TEST(Scenario, a_duration_that_is_not_positive_is_rejected) {
  EXPECT_CONFIG_ERROR(error_of(edited("duration: 4", "duration: 0")), "duration", "must be a finite time > 0");
}

TEST(Scenario, a_duration_shorter_than_one_inner_period_is_rejected) {
  EXPECT_CONFIG_ERROR(error_of(edited("duration: 4", "duration: 0.00005")), "duration",
                      "at least one inner period (0.0001 s)");
  EXPECT_NO_THROW(parse_scenario(edited("duration: 4", "duration: 0.0001"), "x"));
}

TEST(Scenario, an_empty_output_or_name_is_rejected) {
  EXPECT_CONFIG_ERROR(error_of(with_extra("output: \"\"\n")), "output", "must not be empty");
  EXPECT_CONFIG_ERROR(error_of(with_extra("name: \"\"\n")), "name", "must not be empty");
}

TEST(Scenario, both_reference_model_forms_given_is_rejected) {
  EXPECT_CONFIG_ERROR(error_of(edited("  time_constants: [0.04, 0.05, 0.06]\n",
                                      "  time_constants: [0.04, 0.05, 0.06]\n  numerator: [1]\n  denominator: [1, 1, 1, 1]\n")),
                      "reference_model", "not both");
}

TEST(Scenario, a_gain_with_the_coefficient_form_is_rejected) {
  EXPECT_CONFIG_ERROR(error_of(edited("  time_constants: [0.04, 0.05, 0.06]\n",
                                      "  numerator: [1]\n  denominator: [1, 3, 3, 1]\n  gain: 2\n")),
                      "reference_model.gain", "only used with time_constants");
}

TEST(Scenario, the_coefficient_form_of_the_reference_model_is_accepted) {
  const Scenario s = parse_scenario(
      edited("  time_constants: [0.04, 0.05, 0.06]\n", "  numerator: [1]\n  denominator: [1, 3, 3, 1]\n"), "x");
  EXPECT_EQ(s.reference_model.numerator, (std::vector<double>{1.0}));
  EXPECT_EQ(s.reference_model.denominator, (std::vector<double>{1.0, 3.0, 3.0, 1.0}));
  EXPECT_TRUE(s.reference_model.time_constants.empty());
}

TEST(Scenario, section_rules_are_reported_with_their_section_prefix) {
  EXPECT_CONFIG_ERROR(error_of(with_extra("robot: {wheel_radius: 0}\n")), "robot.wheel_radius", "> 0");
  EXPECT_CONFIG_ERROR(error_of(with_extra("inner_loop: {lambda01: -1}\n")), "inner_loop.lambda01", "> 0");
  EXPECT_CONFIG_ERROR(error_of(edited("chi3: 676.2171", "chi3: 1e6")), "design.chi3", "chi3 < chi2^2/4");
  EXPECT_CONFIG_ERROR(error_of(edited("[0.04, 0.05, 0.06]", "[0.04, -0.05, 0.06]")),
                      "reference_model.time_constants[1]", "> 0");
}

// Rules the parser cannot reach (it already rejects non-finite numbers) hold for
// scenarios built in code.
TEST(Scenario, validate_rejects_non_finite_values_set_in_code) {
  Scenario s = parse_scenario(kMinimal, "x");
  Scenario bad = s;
  bad.operating_point.heading = std::nan("");
  EXPECT_CONFIG_ERROR([&] { try { bad.validate(); } catch (const ConfigError& e) { return e; } return ConfigError("", ""); }(),
                      "operating_point.heading", "finite");
  bad = s;
  bad.disturbance.heading_history_offset = INFINITY;
  EXPECT_CONFIG_ERROR([&] { try { bad.validate(); } catch (const ConfigError& e) { return e; } return ConfigError("", ""); }(),
                      "disturbance.heading_history_offset", "finite");
  bad = s;
  bad.commands.heading.steps[0].value = std::nan("");
  EXPECT_CONFIG_ERROR([&] { try { bad.validate(); } catch (const ConfigError& e) { return e; } return ConfigError("", ""); }(),
                      "commands.heading[0].value", "finite");
  bad = s;
  bad.links.tau_down = std::nan("");
  EXPECT_CONFIG_ERROR([&] { try { bad.validate(); } catch (const ConfigError& e) { return e; } return ConfigError("", ""); }(),
                      "links.tau_down", "finite");
}

// ----- overrides ----------------------------------------------------------------------

TEST(Scenario, apply_override_sets_one_value_by_its_dotted_key) {
  Scenario s = load_scenario(kPaperPath);
  apply_override(s, "links.tau_up", "0.45");
  EXPECT_EQ(s.links.tau_up, 0.45);
  apply_override(s, "design.k2", "0.2");
  EXPECT_EQ(s.design.k2, 0.2);
  apply_override(s, "schemes.command_hold", "first_order");
  EXPECT_EQ(s.schemes.command_hold, HoldOrder::kFirst);
  apply_override(s, "rates.plant_substeps", "8");
  EXPECT_EQ(s.rates.plant_substeps, 8);
  EXPECT_EQ(s.name, "paper");  // untouched values stay
  EXPECT_EQ(s.links.tau_down, 0.0);
}

TEST(Scenario, apply_override_takes_lists_items_and_whole_sections) {
  Scenario s = load_scenario(kPaperPath);
  apply_override(s, "reference_model.time_constants", "[0.03, 0.04, 0.05, 0.06]");
  EXPECT_EQ(s.reference_model.time_constants, (std::vector<double>{0.03, 0.04, 0.05, 0.06}));
  apply_override(s, "commands.heading[1].value", "1.5");
  EXPECT_EQ(s.commands.heading.steps[1].value, 1.5);
  apply_override(s, "commands.linear_velocity", "[]");
  EXPECT_TRUE(s.commands.linear_velocity.steps.empty());
  // Switching the reference-model form needs the whole section in one override.
  apply_override(s, "reference_model", "{numerator: [1], denominator: [1, 3, 3, 1]}");
  EXPECT_TRUE(s.reference_model.time_constants.empty());
  EXPECT_EQ(s.reference_model.denominator, (std::vector<double>{1.0, 3.0, 3.0, 1.0}));
  apply_override(s, "disturbance.torque_pulses", "[{start: 1, duration: 0.2, right: 0.1}]");
  ASSERT_EQ(s.disturbance.torque_pulses.size(), 1u);
  EXPECT_EQ(s.disturbance.torque_pulses[0].right, 0.1);
}

TEST(Scenario, apply_override_rejects_an_unknown_key_with_a_suggestion) {
  Scenario s = load_scenario(kPaperPath);
  EXPECT_CONFIG_ERROR(override_error(s, "links.tau_upp", "0.45"), "links.tau_upp", "did you mean 'tau_up'?");
  EXPECT_CONFIG_ERROR(override_error(s, "linkz.tau_up", "0.45"), "linkz", "did you mean 'links'?");
  EXPECT_CONFIG_ERROR(override_error(s, "design.k2.x", "1"), "design.k2", "is not a section");
  EXPECT_CONFIG_ERROR(override_error(s, "commands.heading[5].at", "1"), "commands.heading", "has no item [5]");
  EXPECT_CONFIG_ERROR(override_error(s, "links..tau_up", "1"), "links..tau_up", "is not a valid key");
  EXPECT_CONFIG_ERROR(override_error(s, "", "1"), "override", "is not a valid key");
  EXPECT_CONFIG_ERROR(override_error(s, "commands.heading[x].at", "1"), "commands.heading[x].at", "is not a valid key");
}

TEST(Scenario, apply_override_rejects_a_bad_value_and_leaves_the_scenario_unchanged) {
  const Scenario original = load_scenario(kPaperPath);
  Scenario s = original;
  EXPECT_CONFIG_ERROR(override_error(s, "links.tau_up", "abc"), "links.tau_up", "must be a number (got 'abc')");
  EXPECT_CONFIG_ERROR(override_error(s, "links.tau_up", "-1"), "links.tau_up", "must be a finite delay >= 0");
  EXPECT_CONFIG_ERROR(override_error(s, "links.tau_up", ".nan"), "links.tau_up", "must be a finite number");
  EXPECT_CONFIG_ERROR(override_error(s, "links.tau_up", ""), "links.tau_up", "must be a number (got nothing)");
  EXPECT_CONFIG_ERROR(override_error(s, "links.tau_up", "[1, 2"), "links.tau_up", "is not valid YAML");
  EXPECT_CONFIG_ERROR(override_error(s, "rates.plant_substeps", "2.5"), "rates.plant_substeps", "must be an integer");
  EXPECT_CONFIG_ERROR(override_error(s, "schemes.inner_loop", "fast"), "schemes.inner_loop", "must be one of");
  EXPECT_CONFIG_ERROR(override_error(s, "rates.sensor", "800"), "rates.sensor", "whole multiple of the inner period");
  EXPECT_CONFIG_ERROR(override_error(s, "reference_model.numerator", "[1]"), "reference_model", "not both");
  expect_same(s, original);
}

// Repeated --set options are one change: the rules between fields are checked once all
// are set, so a rule that links two keys does not depend on their order.
TEST(Scenario, apply_overrides_checks_the_rules_between_fields_once_all_are_set) {
  const Scenario original = load_scenario(kPaperPath);
  Scenario s = original;
  apply_overrides(s, {{"schemes.uplink_hold", "model"}, {"schemes.downlink_hold", "model"},
                      {"links.uplink.loss", "0.1"}, {"links.uplink.loss_model", "bernoulli"}});
  EXPECT_EQ(s.schemes.uplink_hold, UplinkHold::kModel);
  EXPECT_EQ(s.schemes.downlink_hold, DownlinkHold::kModel);
  EXPECT_EQ(s.links.uplink.loss, 0.1);
  // One at a time the first is refused, and leaves the scenario as it was.
  Scenario alone = original;
  EXPECT_CONFIG_ERROR(override_error(alone, "schemes.uplink_hold", "model"), "schemes.uplink_hold",
                      "model needs schemes.downlink_hold model");
  expect_same(alone, original);
  // A bad value is still named by its own key, wherever it stands.
  Scenario bad = original;
  try {
    apply_overrides(bad, {{"links.tau_up", "abc"}, {"schemes.downlink_hold", "model"}});
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), "links.tau_up");
  }
  expect_same(bad, original);
}

// A command carries the reference model's state in a fixed capacity (8): a larger model
// is refused when the scenario is read, naming the key, not when the operator starts.
TEST(Scenario, the_model_downlink_refuses_a_reference_model_above_order_8) {
  Scenario s = load_scenario(kPaperPath);
  apply_overrides(s, {{"reference_model.time_constants", "[0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01]"},
                      {"schemes.downlink_hold", "model"}});  // order 8: accepted
  EXPECT_CONFIG_ERROR(
      override_error(s, "reference_model.time_constants", "[0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01]"),
      "schemes.downlink_hold", "reference_model has order 9");
}

}  // namespace
}  // namespace ddmr::core

namespace ddmr::core {
namespace {

TEST(Scenario, the_run_section_selects_the_clock_and_names_the_robot_and_domain) {
  const Scenario s = parse_scenario(with_extra("run: {clock: lockstep, robot_id: 7, domain_id: 42}\n"), "t.yaml");
  EXPECT_EQ(s.run.clock, ClockMode::kLockstep);
  EXPECT_EQ(s.run.robot_id, 7u);
  EXPECT_EQ(s.run.domain_id, 42);
  EXPECT_EQ(parse_scenario(kMinimal, "t.yaml").run.clock, ClockMode::kRealTime);
}

TEST(Scenario, run_rules_each_name_their_key) {
  EXPECT_CONFIG_ERROR(error_of(with_extra("run: {clock: lockstpe}\n")), "run.clock", "did you mean 'lockstep'");
  EXPECT_CONFIG_ERROR(error_of(with_extra("run: {domain_id: 233}\n")), "run.domain_id", "[0, 232]");
  EXPECT_CONFIG_ERROR(error_of(with_extra("run: {robot_id: 0}\n")), "run.robot_id", ">= 1");
  EXPECT_CONFIG_ERROR(error_of(with_extra("run: {release_lead: -0.001}\n")), "run.release_lead", "[0, 1]");
  EXPECT_CONFIG_ERROR(error_of(with_extra("run: {discovery_timeout: 0}\n")), "run.discovery_timeout", "(0, 600]");
}

}  // namespace
}  // namespace ddmr::core

namespace ddmr::core {
namespace {

TEST(Scenario, the_safety_section_sets_the_voltage_limit_and_the_screen) {
  const Scenario s = parse_scenario(
      with_extra("safety: {voltage_limit: 12, screen: {max_abs_heading_rate: 5, future_tolerance: 0.002}}\n"), "t.yaml");
  EXPECT_EQ(s.safety.voltage_limit, 12.0);
  EXPECT_EQ(s.safety.screen.max_abs_heading_rate, 5.0);
  EXPECT_EQ(s.safety.screen.future_tolerance, 0.002);
  EXPECT_EQ(parse_scenario(kMinimal, "t.yaml").safety.voltage_limit, 24.0);
}

TEST(Scenario, safety_rules_each_name_their_key) {
  EXPECT_CONFIG_ERROR(error_of(with_extra("safety: {voltage_limit: 0}\n")), "safety.voltage_limit", "> 0 V");
  EXPECT_CONFIG_ERROR(error_of(with_extra("safety: {screen: {max_abs_speed_command: -1}}\n")),
                      "safety.screen.max_abs_speed_command", "> 0");
  EXPECT_CONFIG_ERROR(error_of(with_extra("safety: {screen: {stale_after: -0.5}}\n")), "safety.screen.stale_after",
                      ">= 0 s");
  EXPECT_CONFIG_ERROR(error_of(with_extra("safety: {screen: {max_abs_heading_rat: 5}}\n")),
                      "safety.screen.max_abs_heading_rat", "did you mean 'max_abs_heading_rate'");
}

}  // namespace
}  // namespace ddmr::core

// Bad input that is finite, or merely large (issue: bad input, the remaining holes).
namespace ddmr::core {
namespace {

TEST(Scenario, a_commanded_heading_beyond_the_screens_bound_is_refused) {
  // 1e308 passed the reader and overflowed the law into NaN in ddmr-sim, while the robot
  // process rejected every command.
  EXPECT_CONFIG_ERROR(error_of(edited("{at: 0.5, value: 1.2}", "{at: 0.5, value: 1e308}")),
                      "commands.heading[0].value", "at most safety.screen.max_abs_heading = 10000 rad");
  EXPECT_CONFIG_ERROR(error_of(edited("{at: 0.5, value: 1.2}", "{at: 0.5, value: -10000.5}")),
                      "commands.heading[0].value", "max_abs_heading");
  EXPECT_NO_THROW(parse_scenario(edited("{at: 0.5, value: 1.2}", "{at: 0.5, value: -10000}"), "t.yaml"));
}

TEST(Scenario, a_commanded_speed_beyond_the_screens_bound_is_refused) {
  EXPECT_CONFIG_ERROR(error_of(edited("{at: 0.5, value: 0.55}", "{at: 0.5, value: 11}")),
                      "commands.linear_velocity[0].value", "at most safety.screen.max_abs_speed_command = 10 m/s");
}

TEST(Scenario, an_operating_point_beyond_the_screens_bounds_is_refused) {
  EXPECT_CONFIG_ERROR(error_of(with_extra("operating_point: {heading: 2e4}\n")), "operating_point.heading",
                      "max_abs_heading");
  EXPECT_CONFIG_ERROR(error_of(with_extra("operating_point: {linear_velocity: -1e300}\n")),
                      "operating_point.linear_velocity", "max_abs_speed_command");
}

TEST(Scenario, a_heading_history_offset_that_leaves_the_screens_bound_is_refused) {
  // The histories start at operating_point.heading + offset (1 rad + offset here).
  EXPECT_CONFIG_ERROR(error_of(with_extra("disturbance: {heading_history_offset: 1e308}\n")),
                      "disturbance.heading_history_offset", "operating_point.heading + heading_history_offset");
  EXPECT_CONFIG_ERROR(error_of(with_extra("disturbance: {heading_history_offset: 9999.5}\n")),
                      "disturbance.heading_history_offset", "max_abs_heading");
  EXPECT_NO_THROW(parse_scenario(with_extra("disturbance: {heading_history_offset: 9998.5}\n"), "t.yaml"));
}

TEST(Scenario, the_command_bounds_follow_the_screens_settings) {
  EXPECT_NO_THROW(parse_scenario(edited("{at: 0.5, value: 1.2}", "{at: 0.5, value: 5e4}") +
                                     "safety: {screen: {max_abs_heading: 1e5}}\n",
                                 "t.yaml"));
  EXPECT_CONFIG_ERROR(error_of(with_extra("safety: {screen: {max_abs_speed_command: 0.5}}\n")),
                      "commands.linear_velocity[0].value", "max_abs_speed_command = 0.5 m/s");
}

TEST(Scenario, a_file_larger_than_the_limit_is_refused_at_once_naming_the_limit) {
  const std::string path = ::testing::TempDir() + "/huge_scenario.yaml";
  {
    std::ofstream out(path);
    out << kMinimal;
    const std::string comment(99, '#');
    while (static_cast<std::size_t>(out.tellp()) <= kMaxScenarioBytes) out << comment << '\n';
  }
  try {
    load_scenario(path);
    ADD_FAILURE() << "a file above " << kMaxScenarioBytes << " bytes was accepted";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), "scenario");
    EXPECT_NE(e.rule().find("larger than 1048576 bytes (1 MiB)"), std::string::npos) << e.what();
  }
  std::remove(path.c_str());
  EXPECT_CONFIG_ERROR(error_of(kMinimal + std::string(kMaxScenarioBytes, '\n')), "scenario", "at most 1048576");
}

TEST(Scenario, a_list_longer_than_the_limit_is_refused_naming_the_list_and_the_limit) {
  std::string pulses = "disturbance:\n  torque_pulses:\n";
  for (std::size_t i = 0; i <= kMaxListItems; ++i) pulses += "    - {start: 1, duration: 1}\n";
  EXPECT_CONFIG_ERROR(error_of(with_extra(pulses)), "disturbance.torque_pulses",
                      "has 10001 items; a list may have at most 10000");
  std::string numbers = "[0.04";
  for (std::size_t i = 0; i < kMaxListItems; ++i) numbers += ", 0.05";
  EXPECT_CONFIG_ERROR(error_of(edited("[0.04, 0.05, 0.06]", numbers + "]")), "reference_model.time_constants",
                      "at most 10000");
  std::string pulses_at_limit = "disturbance:\n  torque_pulses:\n";
  for (std::size_t i = 0; i < kMaxListItems; ++i) pulses_at_limit += "    - {start: 1, duration: 1}\n";
  EXPECT_NO_THROW(parse_scenario(with_extra(pulses_at_limit), "t.yaml"));
}

TEST(Scenario, nesting_too_deep_for_the_yaml_reader_is_named_as_such) {
  const std::string deep = "design: " + std::string(3000, '[') + std::string(3000, ']') + "\n";
  const ConfigError e = error_of(deep);
  EXPECT_EQ(e.field(), "scenario");
  EXPECT_NE(e.rule().find("nested too deeply"), std::string::npos) << e.what();
  EXPECT_EQ(e.rule().find("bad file"), std::string::npos) << e.what();
}

TEST(Scenario, a_rate_whose_period_is_nearly_a_whole_ns_is_refused_as_itself) {
  // 1e9 / 10000.5 = 99995.00025 ns: it was rounded to 99995 ns, and the error then fell
  // on rates.sensor.
  EXPECT_CONFIG_ERROR(error_of(with_extra("rates: {inner: 10000.5}\n")), "rates.inner",
                      "whole number of nanoseconds (1e9 / 10000.5 Hz = 99995.00025 ns)");
  // Round-off is not a fraction: 1001001.001001001 Hz is 999 ns, as 1e9 / 999 is.
  EXPECT_EQ(period_from_rate(1001001.001001001, "r"), 999);
  EXPECT_EQ(period_from_rate(1e9 / 999.0, "r"), 999);
  EXPECT_EQ(period_from_rate(1e9 / 3.0, "r"), 3);
}

TEST(Scenario, a_tau_at_tau_max_is_refused_with_digits_that_tell_them_apart) {
  Scenario s = parse_scenario(kMinimal, "t.yaml");
  const double bound = tau_max(s.design);  // 0.4999999908642113 s for the paper's design
  s.links.tau_up = std::nextafter(bound, 0.0);
  EXPECT_NO_THROW(refuse_tau_beyond_tau_max(s, "the scenario's", "use --force"));
  for (const double tau : {bound, 0.5}) {
    s.links.tau_up = tau;
    try {
      refuse_tau_beyond_tau_max(s, "the scenario's", "use --force");
      ADD_FAILURE() << "tau = " << tau << " >= tau_max was accepted";
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.field(), "links");
      EXPECT_NE(e.rule().find("the scenario's delay tau = tau_up + tau_down = "), std::string::npos) << e.what();
      EXPECT_NE(e.rule().find("(use --force)"), std::string::npos) << e.what();
    }
  }
  // Six digits printed "0.500000 is not below 0.500000".
  try {
    refuse_tau_beyond_tau_max(s, "the scenario's", "use --force");
  } catch (const ConfigError& e) {
    EXPECT_NE(e.rule().find("= 0.5 s is not below tau_max = 0.4999999908642113 s"), std::string::npos) << e.what();
  }
}

TEST(Scenario, a_long_override_value_is_cut_short_in_its_message) {
  Scenario s = parse_scenario(kMinimal, "t.yaml");
  const ConfigError e = override_error(s, "links.tau_up", "[" + std::string(5000, '1'));
  EXPECT_LT(e.rule().size(), 300u) << e.what();
  EXPECT_NE(e.rule().find("..."), std::string::npos) << e.what();
}

}  // namespace
}  // namespace ddmr::core
