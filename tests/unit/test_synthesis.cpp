// The design synthesis (common/core/design/synthesis.hpp) on small regions.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

#include "core/base/config_error.hpp"
#include "core/config/scenario_yaml.hpp"
#include "core/design/synthesis.hpp"

namespace ddmr::core {
namespace {

// A small region around the paper's design, quick enough for a unit test.
SearchRegion small_region() {
  SearchRegion r;
  r.chi1 = {0.5, 20.0, true, 7};
  r.chi2 = {50.0, 217.2061, true, 6};
  r.chi3 = {50.0, 2000.0, true, 7};
  r.k2 = {0.0, 0.3, false, 4};
  return r;
}

void expect_meets_constraints(const SynthesisResult& r, const SynthesisRequirement& req) {
  ASSERT_TRUE(r.found) << r.binding;
  const DesignParams& d = r.best.design;
  EXPECT_NO_THROW(d.validate());
  const StabilityReport st = analyse_stability(d, req.tau);
  EXPECT_GE(st.tau_max, req.tau * (1.0 + req.margin));
  // The closed form is the root finder's exact delay margin.
  EXPECT_NEAR(st.tau_max, st.margin.tau, 1e-9 * st.tau_max);
  // The decay the search optimised is the rightmost root of the whole p_a.
  EXPECT_NEAR(-st.rightmost_root.real(), r.best.decay, 1e-6 * r.best.decay);
  const DesignGains g = derive_gains(d);
  for (const auto& [name, cap] : req.max_gain) EXPECT_LE(std::abs(gain_value(g, name)), cap) << to_string(name);
}

TEST(Synthesis, a_synthesised_design_meets_every_constraint_and_its_tau_max_is_the_exact_margin) {
  SynthesisRequirement req;
  req.tau = 0.3;
  req.margin = 0.1;
  const SynthesisResult r = synthesise(small_region(), req);
  expect_meets_constraints(r, req);
  // Much faster than the paper's design at the same delay (-1.166 1/s).
  EXPECT_GT(r.best.decay, 1.166);
}

TEST(Synthesis, gain_caps_are_met_and_cost_decay) {
  SynthesisRequirement req;
  req.tau = 0.3;
  const SynthesisResult free = synthesise(small_region(), req);
  req.max_gain = {{GainName::kLambda02, 200.0}, {GainName::kK1, 0.5}};
  const SynthesisResult capped = synthesise(small_region(), req);
  expect_meets_constraints(capped, req);
  ASSERT_TRUE(free.found);
  EXPECT_LT(capped.best.decay, free.best.decay);
}

TEST(Synthesis, a_voltage_cap_is_met_by_the_injected_peak_voltage) {
  SynthesisRequirement req;
  req.tau = 0.3;
  // A stand-in for the simulator whose "voltage" grows with the gain lambda02.
  const PeakVoltageFn volts = [](const DesignParams& d) { return derive_gains(d).layer2.lambda02 / 100.0; };
  req.max_voltage = 3.0;
  SynthesisOptions options;
  const SynthesisResult r = synthesise(small_region(), req, options, volts);
  expect_meets_constraints(r, req);
  ASSERT_TRUE(r.best.peak_voltage.has_value());
  EXPECT_LE(*r.best.peak_voltage, 3.0);
  EXPECT_DOUBLE_EQ(*r.best.peak_voltage, volts(r.best.design));
  EXPECT_LE(r.simulations, options.voltage_budget);
}

TEST(Synthesis, an_impossible_delay_names_the_delay_margin) {
  SynthesisRequirement req;
  req.tau = 50.0;  // tau_max is at most about 7 s in this region
  const SynthesisResult r = synthesise(small_region(), req);
  EXPECT_FALSE(r.found);
  EXPECT_NE(r.binding.find("tau_max >= tau_req (1 + margin) = 55 s"), std::string::npos) << r.binding;
}

TEST(Synthesis, an_impossible_cap_is_named) {
  SynthesisRequirement req;
  req.tau = 0.3;
  req.max_gain = {{GainName::kLambda12, 1.0}};  // lambda12 = chi1 + chi2 >= 50.5 here
  const SynthesisResult r = synthesise(small_region(), req);
  EXPECT_FALSE(r.found);
  EXPECT_NE(r.binding.find("--max-gain lambda12=1"), std::string::npos) << r.binding;
}

TEST(Synthesis, the_search_is_deterministic) {
  SynthesisRequirement req;
  const SynthesisResult a = synthesise(small_region(), req), b = synthesise(small_region(), req);
  EXPECT_EQ(a.best.design.chi1, b.best.design.chi1);
  EXPECT_EQ(a.best.design.chi2, b.best.design.chi2);
  EXPECT_EQ(a.best.design.chi3, b.best.design.chi3);
  EXPECT_EQ(a.best.design.k2, b.best.design.k2);
}

// The refined coarse search against a fine grid of the same region (no refinement): the
// result must be within 5 % of the fine grid's best, and must not beat the bound.
TEST(Synthesis, the_refined_coarse_search_is_within_5_percent_of_a_fine_grid) {
  SynthesisRequirement req;
  req.tau = 0.3;
  const SynthesisResult coarse = synthesise(small_region(), req);
  SearchRegion fine = small_region();
  fine.chi1.points = 25;
  fine.chi2.points = 25;
  fine.chi3.points = 60;
  fine.k2.points = 2;
  SynthesisOptions grid_only;
  grid_only.refine = false;
  const SynthesisResult reference = synthesise(fine, req, grid_only);
  ASSERT_TRUE(coarse.found && reference.found);
  EXPECT_GE(coarse.best.decay, 0.95 * reference.best.decay);
  EXPECT_LE(coarse.best.decay, double_root_decay(fine.chi2.hi, req.tau) * (1.0 + 1e-6));
}

// No design passes -1/tau: for each chi2 the fastest chi3 (a fine scan on the root finder)
// gives the double real root x* of the closed form, below 1/tau and rising to it with chi2.
TEST(Synthesis, the_quadratic_factor_cannot_decay_faster_than_one_over_tau) {
  const double tau = 0.3;
  double previous = 0.0;
  for (double chi2 : {20.0, 100.0, 217.2061, 1000.0, 10000.0}) {
    const double x_star = double_root_decay(chi2, tau);
    EXPECT_LT(x_star, 1.0 / tau);
    EXPECT_GT(x_star, previous);
    previous = x_star;
    double best = 0.0;
    const double c_star = double_root_chi3(chi2, tau);
    for (int i = -200; i <= 200; ++i) {  // chi3 within a factor 2 of the double root's
      const double chi3 = c_star * std::pow(2.0, i / 200.0);
      best = std::max(best, quadratic_factor_decay(chi2, chi3, tau));
    }
    EXPECT_LE(best, x_star * (1.0 + 1e-6)) << "chi2 " << chi2;
    EXPECT_GE(best, 0.97 * x_star) << "chi2 " << chi2;
  }
  EXPECT_NEAR(double_root_decay(1e7, tau), 1.0 / tau, 1e-5);
  // And far from the double root's chi3 it is slower still.
  EXPECT_LT(quadratic_factor_decay(217.2061, 676.2171, tau), double_root_decay(217.2061, tau));
}

TEST(Synthesis, the_quantile_is_the_nearest_rank) {
  EXPECT_DOUBLE_EQ(delay_quantile({0.4, 0.1, 0.3, 0.2}, 0.5), 0.2);
  EXPECT_DOUBLE_EQ(delay_quantile({0.4, 0.1, 0.3, 0.2}, 0.99), 0.4);
  EXPECT_DOUBLE_EQ(delay_quantile({0.4, 0.1, 0.3, 0.2}, 0.26), 0.2);
  EXPECT_THROW(delay_quantile({}, 0.5), std::invalid_argument);
  EXPECT_THROW(delay_quantile({0.1}, 1.0), std::invalid_argument);
  EXPECT_THROW(delay_quantile({0.1}, 0.0), std::invalid_argument);
}

TEST(Synthesis, bad_requirements_and_regions_are_configuration_errors) {
  SynthesisRequirement req;
  req.tau = 0.0;
  EXPECT_THROW(synthesise(small_region(), req), ConfigError);
  req.tau = 0.3;
  SearchRegion r = small_region();
  r.chi2.lo = -1.0;
  EXPECT_THROW(synthesise(r, req), ConfigError);
  EXPECT_THROW(parse_gain_name("lambda99", "--max-gain"), ConfigError);
}

TEST(Synthesis, the_design_section_loads_back_equal_through_the_scenario_loader) {
  std::ifstream in(std::string(DDMR_SOURCE_DIR) + "/deploy/scenarios/paper.yaml");
  std::stringstream text;
  text << in.rdbuf();
  std::string yaml = text.str();
  // Cut the paper's design section (from "design:" to the next blank line), put ours in.
  const auto from = yaml.find("\ndesign:");
  const auto to = yaml.find("\n\n", from + 1);
  ASSERT_NE(from, std::string::npos);
  const DesignParams d{3.3255400000000001, 1000.0 / 3.0, 1222.1812345678901, 0.123456789};
  yaml = yaml.substr(0, from + 1) + design_yaml_section(d) + yaml.substr(to + 1);
  const Scenario s = parse_scenario(yaml, "spliced");
  EXPECT_EQ(s.design.chi1, d.chi1);
  EXPECT_EQ(s.design.chi2, d.chi2);
  EXPECT_EQ(s.design.chi3, d.chi3);
  EXPECT_EQ(s.design.k2, d.k2);
}

}  // namespace
}  // namespace ddmr::core
