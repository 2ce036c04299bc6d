#pragma once
// ddmr-study's logic, without I/O: the --vary distributions, each sample's own random
// stream, the per-run metrics and their percentiles. The runs are core::simulate(), in
// process; nothing here knows threads, files or the terminal.
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "core/config/scenario.hpp"
#include "core/nodes/simulation.hpp"

namespace ddmr::study {

// One --vary KEY=uniform:LO:HI | KEY=normal:MEAN:SD.
struct VarySpec {
  enum class Kind { kUniform, kNormal };
  std::string key;  // a dotted scenario key, as --set takes it
  Kind kind = Kind::kUniform;
  double a = 0.0;  // LO or MEAN
  double b = 0.0;  // HI or SD
  double centre() const { return kind == Kind::kUniform ? 0.5 * (a + b) : a; }
};
// Throws std::invalid_argument with the rule (the caller names the option).
VarySpec parse_vary(const std::string& text);

// A sample's draws: a splitmix64 stream seeded from (study seed, sample index) alone,
// so a sample draws the same values whichever thread runs it and however many do.
// Uniform and normal (Box-Muller) are computed here rather than by <random>'s
// distributions, whose output the standard leaves to each library.
class SampleStream {
 public:
  SampleStream(std::uint64_t seed, std::uint64_t sample_index);
  std::uint64_t next();
  double uniform01();  // [0, 1), 53 bits
  double draw(const VarySpec& spec);

 private:
  std::uint64_t state_;
};

// The values a sample draws, in the order of `specs`.
std::vector<double> draw_sample(const std::vector<VarySpec>& specs, std::uint64_t seed, std::uint64_t index);

// Applies the drawn values to a copy of `base` (core::apply_override: ConfigError when a
// value breaks a rule of its key, e.g. a negative noise.heading_std).
core::Scenario sample_scenario(const core::Scenario& base, const std::vector<VarySpec>& specs,
                               const std::vector<double>& values);

// The value as apply_override reads it back exactly (shortest round trip).
std::string value_text(double v);

struct MetricOptions {
  double settle_band = 1e-3;  // [rad] settling: |y2 - y_m| stays below this
  double fit_start = 2.0;     // [s] the decay rate is fitted from here on
  double fit_floor = 1e-9;    // [rad] below this the error is round-off, not a mode
};

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// What one run measured. NaN where a figure does not exist (see the fields).
struct RunMetrics {
  double max_abs_err_y2 = kNaN;       // [rad] max |y2 - y_m|
  double max_abs_err_y1 = kNaN;       // [m/s] max |y1 - y1_model|
  double settling_time = kNaN;        // [s] first time after which |y2 - y_m| < band; NaN: not settled by the end
  double overshoot = kNaN;            // [-] max(0, y2 past the first heading step's target) / |step|; NaN: no step
  double peak_voltage = kNaN;         // [V]
  double peak_current = kNaN;         // [A]
  double growth_rate = kNaN;          // [1/s] fitted to y2 - y_m from fit_start; NaN: too few points above the floor
  double saturated_steps = kNaN;      // [-] inner steps clipped at safety.voltage_limit (the loop was not linear)
  double tail_max_abs_err_y2 = kNaN;  // [rad] max |y2 - y_m| from fit_start on
  bool all_finite = false;
  bool stable = false;  // finite, and the fitted rate < 0 or the error below the floor from fit_start on
};

// The first change of the heading command (value != the one before it, the operating
// point before the first step): its time and size. None: size 0.
struct HeadingStep {
  double at = 0.0;
  double from = 0.0;
  double to = 0.0;
  double end = std::numeric_limits<double>::infinity();  // the next heading step's time
  double size() const { return to - from; }
};
HeadingStep first_heading_step(const core::Scenario& scenario);

// Accumulates the record rows of one run (core::SimulationHooks::on_record).
class MetricRecorder {
 public:
  MetricRecorder(const core::Scenario& scenario, const MetricOptions& options);
  void add(const core::RecordRow& row);
  RunMetrics finish(const core::SimulationSummary& summary) const;
  const std::vector<double>& time() const { return time_; }
  const std::vector<double>& err_y2() const { return err_y2_; }

 private:
  MetricOptions options_;
  HeadingStep step_;
  std::vector<double> time_, err_y2_;
  double settled_from_ = 0.0;    // the row after the latest one outside the band
  bool outside_at_end_ = false;  // the latest row was outside the band: not settled (yet)
  bool any_row_ = false;
  double overshoot_ = 0.0;
};

// Runs one scenario and measures it; the err_y2 trace is returned in `time`/`err_y2`
// when they are not null.
RunMetrics run_and_measure(const core::Scenario& scenario, const MetricOptions& options,
                           std::vector<double>* time = nullptr, std::vector<double>* err_y2 = nullptr);

// The q-th percentile (0..100) of the values, by linear interpolation between order
// statistics (numpy's default); NaN for no values. `values` need not be sorted.
double percentile(std::vector<double> values, double q);

}  // namespace ddmr::study
