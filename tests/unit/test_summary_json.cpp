// The end-of-run reports as JSON (app/summary_json.hpp): every field under its key, the
// values unchanged through text and back, empty optionals as null.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <set>
#include <stdexcept>
#include <string>

#include "app/summary_json.hpp"

namespace ddmr {
namespace {

using nlohmann::json;

// Through the text a reader of the file sees.
json round_trip(const json& j) { return json::parse(j.dump(2)); }

std::set<std::string> keys(const json& j) {
  std::set<std::string> out;
  for (const auto& [k, v] : j.items()) out.insert(k);
  return out;
}

core::ScreenCounts screen(std::uint64_t base) {
  core::ScreenCounts c;
  c.accepted = base;
  c.non_finite = base + 1;
  c.out_of_range = base + 2;
  c.future = base + 3;
  c.stale = base + 4;
  c.duplicate = base + 5;
  return c;
}

core::LinkStats link(std::uint64_t base) {
  core::LinkStats s;
  s.received = base;
  s.lost = base + 1;
  s.late = base + 2;
  s.late_copies = base + 3;
  s.duplicated = base + 4;
  s.duplicate_offers = base + 5;
  s.reordered = base + 6;
  s.truncated = base + 7;
  s.delivered = base + 8;
  s.release_errors = base + 9;
  s.release_error_min = -1234;
  s.release_error_mean = 56.789;
  s.release_error_p99 = 99'000;
  s.release_error_max = 123'456;
  s.released_past_gate = base + 10;
  s.past_gate_came_in_late = base + 11;
  return s;
}

core::LoopTiming::Report timing() {
  core::LoopTiming::Report r;
  r.period = 1'000'000;
  r.samples = 3000;
  r.missed = 2;
  r.min_ns = -12.5;
  r.mean_ns = 3.25;
  r.stddev_ns = 7.125;
  r.p99_ns = 41'000;
  r.max_ns = 1.5e6;
  return r;
}

TEST(SummaryJson, a_screen_writes_each_reason_and_the_rejected_total) {
  const json j = round_trip(screen(10));
  EXPECT_EQ(keys(j), (std::set<std::string>{"accepted", "rejected", "non_finite", "out_of_range", "future", "stale",
                                            "duplicate"}));
  EXPECT_EQ(j["accepted"], 10u);
  EXPECT_EQ(j["rejected"], 11u + 12u + 13u + 14u + 15u);
  EXPECT_EQ(j["non_finite"], 11u);
  EXPECT_EQ(j["out_of_range"], 12u);
  EXPECT_EQ(j["future"], 13u);
  EXPECT_EQ(j["stale"], 14u);
  EXPECT_EQ(j["duplicate"], 15u);
}

TEST(SummaryJson, link_statistics_keep_every_counter_and_the_release_errors_in_ns) {
  const json j = round_trip(link(100));
  EXPECT_EQ(j.size(), 16u);
  EXPECT_EQ(j["received"], 100u);
  EXPECT_EQ(j["lost"], 101u);
  EXPECT_EQ(j["late"], 102u);
  EXPECT_EQ(j["late_copies"], 103u);
  EXPECT_EQ(j["duplicated"], 104u);
  EXPECT_EQ(j["duplicate_offers"], 105u);
  EXPECT_EQ(j["reordered"], 106u);
  EXPECT_EQ(j["truncated"], 107u);
  EXPECT_EQ(j["delivered"], 108u);
  EXPECT_EQ(j["release_errors"], 109u);
  EXPECT_EQ(j["release_error_min_ns"], -1234);
  EXPECT_EQ(j["release_error_mean_ns"].get<double>(), 56.789);
  EXPECT_EQ(j["release_error_p99_ns"], 99'000);
  EXPECT_EQ(j["release_error_max_ns"], 123'456);
  EXPECT_EQ(j["released_past_gate"], 110u);
  EXPECT_EQ(j["past_gate_came_in_late"], 111u);
}

TEST(SummaryJson, a_robot_summary_has_every_field_and_nulls_for_what_it_did_not_measure) {
  core::RobotSummary s;
  s.robot_id = 3;
  s.clock = "lockstep";
  s.heading_samples_sent = 4000;
  s.telemetry_rows = 400;
  s.telemetry_samples = 40;
  s.non_finite_steps = 1;
  s.lockstep_waits = 77;
  s.saturated_steps = 5;
  s.voltage_limit = 12.5;
  s.loopback_screen = screen(0);
  s.downlink_screen = screen(20);
  s.foreign_loopback_headings = 6;
  s.foreign_commands = 7;
  s.ignored_before_join = 8;
  s.mode_changes = 9;
  s.stops = 2;
  s.reengagements = 1;
  s.final_mode = core::RobotMode::kStopped;
  s.config_refusals = 4;
  s.rebuilds = core::RebuildCounts{16, 17, 18};
  s.dds = core::StreamHealth{11, 12, 13};
  s.unexpected_loopback_headings = core::UnexpectedWriters{14, false};
  s.unexpected_commands = core::UnexpectedWriters{15, true};
  const json j = round_trip(s);
  EXPECT_EQ(keys(j), (std::set<std::string>{"robot_id", "clock", "heading_samples_sent", "telemetry_rows",
                                            "telemetry_samples", "non_finite_steps", "lockstep_waits",
                                            "saturated_steps", "voltage_limit", "loopback_screen", "downlink_screen",
                                            "foreign_loopback_headings", "foreign_commands", "joined_at",
                                            "ignored_before_join", "mode_changes", "stops", "reengagements",
                                            "final_mode", "config_refusals", "rebuilds", "loop_timing", "dds",
                                            "unexpected_loopback_headings", "unexpected_commands"}));
  EXPECT_EQ(j["robot_id"], 3u);
  EXPECT_EQ(j["clock"], "lockstep");
  EXPECT_EQ(j["heading_samples_sent"], 4000u);
  EXPECT_EQ(j["telemetry_rows"], 400u);
  EXPECT_EQ(j["telemetry_samples"], 40u);
  EXPECT_EQ(j["non_finite_steps"], 1u);
  EXPECT_EQ(j["lockstep_waits"], 77u);
  EXPECT_EQ(j["saturated_steps"], 5u);
  EXPECT_EQ(j["voltage_limit"].get<double>(), 12.5);
  EXPECT_EQ(j["loopback_screen"]["rejected"], 1u + 2u + 3u + 4u + 5u);
  EXPECT_EQ(j["downlink_screen"]["accepted"], 20u);
  EXPECT_EQ(j["foreign_loopback_headings"], 6u);
  EXPECT_EQ(j["foreign_commands"], 7u);
  EXPECT_TRUE(j["joined_at"].is_null());
  EXPECT_EQ(j["ignored_before_join"], 8u);
  EXPECT_EQ(j["mode_changes"], 9u);
  EXPECT_EQ(j["stops"], 2u);
  EXPECT_EQ(j["reengagements"], 1u);
  EXPECT_EQ(j["final_mode"], "stopped");
  EXPECT_EQ(j["config_refusals"], 4u);
  EXPECT_EQ(j["rebuilds"], (json{{"late_samples", 16}, {"late_commands", 17}, {"foreign_models", 18}}));
  EXPECT_TRUE(j["loop_timing"].is_null());
  EXPECT_EQ(j["dds"], (json{{"deadlines_missed", 11}, {"writers_lost", 12}, {"samples_lost", 13}}));
  EXPECT_EQ(j["unexpected_loopback_headings"], (json{{"samples", 14}, {"refused", false}}));
  EXPECT_EQ(j["unexpected_commands"], (json{{"samples", 15}, {"refused", true}}));
}

TEST(SummaryJson, a_set_optional_is_written_as_its_value) {
  core::RobotSummary s;
  s.joined_at = 2.345;
  s.loop_timing = timing();
  const json j = round_trip(s);
  EXPECT_EQ(j["joined_at"].get<double>(), 2.345);
  EXPECT_EQ(j["loop_timing"], (json{{"period_ns", 1'000'000}, {"samples", 3000}, {"missed", 2}, {"min_ns", -12.5},
                                    {"mean_ns", 3.25}, {"stddev_ns", 7.125}, {"p99_ns", 41'000}, {"max_ns", 1.5e6}}));
}

TEST(SummaryJson, a_netem_summary_has_its_three_links_and_the_clock_offset) {
  core::NetemSummary s;
  s.robot_id = 2;
  s.clock = "realtime";
  s.uplink = link(1000);
  s.loopback = link(2000);
  s.downlink = link(3000);
  s.clock_offset.add(-500);
  s.clock_offset.add(1500);
  s.foreign_samples = 9;
  s.unexpected_raw_commands = core::UnexpectedWriters{4, true};
  s.downlink_past_gate = {core::PastGateRelease{1'000'000, 3'000'000, 5'100'000, true}};
  s.uplink_slowest = {core::SlowRelease{2'000'000, 310'000}, core::SlowRelease{12'000'000, 290'000}};
  s.epoch = 123'456'789;
  const json j = round_trip(s);
  EXPECT_EQ(keys(j), (std::set<std::string>{"robot_id", "clock", "uplink", "loopback", "downlink", "past_gate",
                                            "slowest_releases", "epoch_steady_ns", "clock_offset", "joined_at",
                                            "foreign_samples", "unexpected_raw_headings", "unexpected_raw_commands"}));
  EXPECT_EQ(j["past_gate"], (json{{"uplink", json::array()},
                                  {"loopback", json::array()},
                                  {"downlink",
                                   {{{"stamp_ns", 1'000'000}, {"scheduled_ns", 3'000'000}, {"actual_ns", 5'100'000},
                                     {"came_in_late", true}}}}}));
  EXPECT_EQ(j["slowest_releases"], (json{{"uplink",
                                          {{{"scheduled_ns", 2'000'000}, {"error_ns", 310'000}},
                                           {{"scheduled_ns", 12'000'000}, {"error_ns", 290'000}}}},
                                         {"loopback", json::array()},
                                         {"downlink", json::array()}}));
  EXPECT_EQ(j["epoch_steady_ns"], 123'456'789);
  EXPECT_EQ(j["uplink"]["received"], 1000u);
  EXPECT_EQ(j["loopback"]["received"], 2000u);
  EXPECT_EQ(j["downlink"]["delivered"], 3008u);
  EXPECT_EQ(j["clock_offset"], (json{{"n", 2}, {"min_ns", -500}, {"mean_ns", 500.0}, {"max_ns", 1500}}));
  EXPECT_TRUE(j["joined_at"].is_null());
  EXPECT_EQ(j["foreign_samples"], 9u);
  EXPECT_EQ(j["unexpected_raw_headings"], (json{{"samples", 0}, {"refused", false}}));
  EXPECT_EQ(j["unexpected_raw_commands"], (json{{"samples", 4}, {"refused", true}}));
}

TEST(SummaryJson, an_operator_summary_has_its_screen_its_commands_and_its_timing) {
  core::OperatorSummary s;
  s.robot_id = 1;
  s.clock = "realtime";
  s.uplink_screen = screen(30);
  s.foreign_uplink_headings = 3;
  s.commands_sent = 5000;
  s.commands_withheld = 120;
  s.joined_at = 4.5;
  s.forced_beyond_tau_max = true;
  s.loop_timing = timing();
  s.unexpected_uplink_headings = core::UnexpectedWriters{6, false};
  s.rebuilds.late_samples = 7;
  const json j = round_trip(s);
  EXPECT_EQ(j["rebuilds"], (json{{"late_samples", 7}, {"late_commands", 0}, {"foreign_models", 0}}));
  EXPECT_EQ(keys(j), (std::set<std::string>{"robot_id", "clock", "uplink_screen", "foreign_uplink_headings",
                                            "commands_sent", "commands_withheld", "joined_at",
                                            "forced_beyond_tau_max", "rebuilds", "loop_timing",
                                            "unexpected_uplink_headings"}));
  EXPECT_EQ(j["uplink_screen"]["accepted"], 30u);
  EXPECT_EQ(j["foreign_uplink_headings"], 3u);
  EXPECT_EQ(j["commands_sent"], 5000u);
  EXPECT_EQ(j["commands_withheld"], 120u);
  EXPECT_EQ(j["joined_at"].get<double>(), 4.5);
  EXPECT_EQ(j["forced_beyond_tau_max"], true);
  EXPECT_EQ(j["loop_timing"]["missed"], 2u);
  EXPECT_EQ(j["unexpected_uplink_headings"]["samples"], 6u);
}

TEST(SummaryJson, the_simulation_summary_keeps_the_keys_of_summary_json) {
  core::SimulationSummary s;
  s.duration = 4.0;
  s.inner_steps = 40'000;
  s.max_abs_err_y1 = 1e-12;
  s.max_abs_err_y2 = 3.0e-9;
  s.peak_voltage = 6.5;
  s.peak_current = 1.25;
  s.peak_wheel_speed = 20.0;
  s.all_finite = false;
  s.saturated_steps = 17;
  s.stability = core::StabilityReport{0.3, 0.49999999086421132, core::DelayMargin{0.5, 2.75},
                                      core::Complex(-0.625, 1.5)};
  s.uplink = link(10);
  s.loopback = link(20);
  s.downlink = link(30);
  s.uplink_screen = screen(1);
  s.loopback_screen = screen(2);
  s.downlink_screen = screen(3);
  s.mode_changes = 4;
  s.reengagements = 1;
  s.final_mode = core::RobotMode::kGrace;
  s.max_voltage_step = 0.125;
  s.max_reengage_voltage_step = 0.0625;
  const json j = round_trip(s);
  EXPECT_EQ(keys(j), (std::set<std::string>{"duration", "inner_steps", "tau", "tau_max", "delay_margin",
                                            "crossing_frequency", "rightmost_root_real", "rightmost_root_imag",
                                            "max_abs_err_y1", "max_abs_err_y2", "peak_voltage", "peak_current",
                                            "peak_wheel_speed", "all_finite", "saturated_steps", "mode_changes",
                                            "reengagements", "final_mode", "max_voltage_step",
                                            "max_reengage_voltage_step", "uplink_screen", "loopback_screen",
                                            "downlink_screen", "uplink", "loopback", "downlink"}));
  EXPECT_EQ(j["duration"].get<double>(), 4.0);
  EXPECT_EQ(j["inner_steps"], 40'000);
  EXPECT_EQ(j["tau"].get<double>(), 0.3);
  EXPECT_EQ(j["tau_max"].get<double>(), 0.49999999086421132);
  EXPECT_EQ(j["delay_margin"].get<double>(), 0.5);
  EXPECT_EQ(j["crossing_frequency"].get<double>(), 2.75);
  EXPECT_EQ(j["rightmost_root_real"].get<double>(), -0.625);
  EXPECT_EQ(j["rightmost_root_imag"].get<double>(), 1.5);
  EXPECT_EQ(j["max_abs_err_y1"].get<double>(), 1e-12);
  EXPECT_EQ(j["max_abs_err_y2"].get<double>(), 3.0e-9);
  EXPECT_EQ(j["peak_voltage"].get<double>(), 6.5);
  EXPECT_EQ(j["peak_current"].get<double>(), 1.25);
  EXPECT_EQ(j["peak_wheel_speed"].get<double>(), 20.0);
  EXPECT_EQ(j["all_finite"], false);
  EXPECT_EQ(j["saturated_steps"], 17);
  EXPECT_EQ(j["mode_changes"], 4);
  EXPECT_EQ(j["reengagements"], 1);
  EXPECT_EQ(j["final_mode"], "grace");
  EXPECT_EQ(j["max_voltage_step"].get<double>(), 0.125);
  EXPECT_EQ(j["max_reengage_voltage_step"].get<double>(), 0.0625);
  EXPECT_EQ(j["uplink_screen"]["accepted"], 1u);
  EXPECT_EQ(j["loopback_screen"]["accepted"], 2u);
  EXPECT_EQ(j["downlink_screen"]["accepted"], 3u);
  EXPECT_EQ(j["uplink"]["received"], 10u);
  EXPECT_EQ(j["loopback"]["received"], 20u);
  EXPECT_EQ(j["downlink"]["received"], 30u);
}

TEST(SummaryJson, an_infinite_delay_margin_and_a_nan_error_are_written_as_null) {
  core::SimulationSummary s;
  s.stability.margin.tau = std::numeric_limits<double>::infinity();
  s.max_abs_err_y2 = std::nan("");
  const json j = round_trip(s);
  EXPECT_TRUE(j["delay_margin"].is_null());
  EXPECT_TRUE(j["max_abs_err_y2"].is_null());
}

TEST(SummaryJson, doubles_come_back_bit_for_bit) {
  for (const double x : {0.1 + 0.2, 1.0 / 3.0, 5e-324, 1.7976931348623157e308, -2.2250738585072014e-308,
                         0.49999999086421132}) {
    core::RobotSummary s;
    s.voltage_limit = x;
    EXPECT_EQ(round_trip(s)["voltage_limit"].get<double>(), x);
  }
}

TEST(SummaryJson, a_written_file_parses_back_to_the_same_value) {
  const std::string path = ::testing::TempDir() + "summary_json_test_" + std::to_string(::getpid()) + ".json";
  core::OperatorSummary s;
  s.commands_sent = 42;
  app::write_json_file(path, s);
  std::ifstream in(path);
  const json back = json::parse(in);
  EXPECT_EQ(back, json(s));
  std::remove(path.c_str());
}

TEST(SummaryJson, a_file_that_cannot_be_written_throws_naming_its_path) {
  const std::string path = "/nonexistent-folder-of-this-test/robot_summary.json";
  try {
    app::write_json_file(path, json{{"a", 1}});
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
}

TEST(SummaryJson, a_robot_that_joined_writes_its_report_beside_its_joined_log) {
  EXPECT_EQ(app::robot_summary_path("out/a", 0), "out/a/robot_summary.json");
  EXPECT_EQ(app::robot_summary_path("out/a", 2'345'000'000), "out/a/robot_summary.joined-2345ms.json");
  EXPECT_EQ(app::netem_summary_path("out/b"), "out/b/netem_summary.json");
  EXPECT_EQ(app::operator_summary_path("out/c"), "out/c/summary.json");
}

}  // namespace
}  // namespace ddmr
