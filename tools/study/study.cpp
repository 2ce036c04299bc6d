#include "study.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <stdexcept>
#include <system_error>

#include "core/config/scenario_yaml.hpp"
#include "core/math/growth_fit.hpp"

namespace ddmr::study {
namespace {

// The whole text as one finite number, or a std::invalid_argument naming `what`.
double parse_number(const std::string& text, const std::string& what, const std::string& spec) {
  double v = 0.0;
  const char* first = text.data();
  const char* last = text.data() + text.size();
  const auto [end, ec] = std::from_chars(first, last, v);
  if (text.empty() || ec != std::errc() || end != last || !std::isfinite(v)) {
    throw std::invalid_argument(what + " must be a finite number (got '" + text + "' in '" + spec + "')");
  }
  return v;
}

std::uint64_t splitmix64(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

}  // namespace

VarySpec parse_vary(const std::string& text) {
  const std::string usage = "expected KEY=uniform:LO:HI or KEY=normal:MEAN:SD (got '" + text + "')";
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0) throw std::invalid_argument(usage);
  VarySpec spec;
  spec.key = text.substr(0, eq);
  const std::string dist = text.substr(eq + 1);
  std::vector<std::string> parts;
  for (std::size_t from = 0;;) {
    const auto colon = dist.find(':', from);
    parts.push_back(dist.substr(from, colon == std::string::npos ? std::string::npos : colon - from));
    if (colon == std::string::npos) break;
    from = colon + 1;
  }
  if (parts.size() != 3) throw std::invalid_argument(usage);
  if (parts[0] == "uniform") {
    spec.kind = VarySpec::Kind::kUniform;
    spec.a = parse_number(parts[1], "LO", text);
    spec.b = parse_number(parts[2], "HI", text);
    if (!(spec.a < spec.b)) throw std::invalid_argument("uniform needs LO < HI (got '" + text + "')");
  } else if (parts[0] == "normal") {
    spec.kind = VarySpec::Kind::kNormal;
    spec.a = parse_number(parts[1], "MEAN", text);
    spec.b = parse_number(parts[2], "SD", text);
    if (!(spec.b > 0.0)) throw std::invalid_argument("normal needs SD > 0 (got '" + text + "')");
  } else {
    throw std::invalid_argument("unknown distribution '" + parts[0] + "': uniform or normal (got '" + text + "')");
  }
  // Text keys take any value (the run's name and folder): nothing to sample there.
  if (spec.key == "name" || spec.key == "output") {
    throw std::invalid_argument(spec.key + " is not a numeric key (got '" + text + "')");
  }
  return spec;
}

SampleStream::SampleStream(std::uint64_t seed, std::uint64_t sample_index) {
  // Two rounds of mixing so that neighbouring seeds and indices give unrelated streams.
  std::uint64_t s = seed;
  const std::uint64_t a = splitmix64(s);
  std::uint64_t t = a ^ (sample_index * 0xD1B54A32D192ED03ULL);
  state_ = splitmix64(t);
}

std::uint64_t SampleStream::next() { return splitmix64(state_); }

double SampleStream::uniform01() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

double SampleStream::draw(const VarySpec& spec) {
  if (spec.kind == VarySpec::Kind::kUniform) return spec.a + (spec.b - spec.a) * uniform01();
  // Box-Muller, one normal per two uniforms (1 - u in (0, 1]: log is finite).
  const double u1 = 1.0 - uniform01();
  const double u2 = uniform01();
  const double z = std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
  return spec.a + spec.b * z;
}

std::vector<double> draw_sample(const std::vector<VarySpec>& specs, std::uint64_t seed, std::uint64_t index) {
  SampleStream stream(seed, index);
  std::vector<double> values;
  values.reserve(specs.size());
  for (const VarySpec& spec : specs) values.push_back(stream.draw(spec));
  return values;
}

std::string value_text(double v) {
  char buf[64];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  return ec == std::errc() ? std::string(buf, end) : std::string("nan");
}

core::Scenario sample_scenario(const core::Scenario& base, const std::vector<VarySpec>& specs,
                               const std::vector<double>& values) {
  core::Scenario s = base;
  for (std::size_t i = 0; i < specs.size(); ++i) core::apply_override(s, specs[i].key, value_text(values[i]));
  return s;
}

HeadingStep first_heading_step(const core::Scenario& scenario) {
  HeadingStep step;
  double before = scenario.operating_point.heading;
  const auto& steps = scenario.commands.heading.steps;
  for (std::size_t i = 0; i < steps.size(); ++i) {
    if (steps[i].value != before) {
      step.at = steps[i].at;
      step.from = before;
      step.to = steps[i].value;
      if (i + 1 < steps.size()) step.end = steps[i + 1].at;
      return step;
    }
    before = steps[i].value;
  }
  step.from = step.to = before;
  return step;
}

MetricRecorder::MetricRecorder(const core::Scenario& scenario, const MetricOptions& options)
    : options_(options), step_(first_heading_step(scenario)) {
  const auto rows = static_cast<std::size_t>(scenario.duration * scenario.rates.record) + 2;
  time_.reserve(rows);
  err_y2_.reserve(rows);
}

void MetricRecorder::add(const core::RecordRow& row) {
  if (!any_row_) settled_from_ = row.time;
  any_row_ = true;
  time_.push_back(row.time);
  err_y2_.push_back(row.err_y2);
  // A NaN error counts as outside the band: it did not settle.
  if (!(std::abs(row.err_y2) < options_.settle_band)) {
    outside_at_end_ = true;
  } else if (outside_at_end_) {
    outside_at_end_ = false;
    settled_from_ = row.time;
  }
  const double size = step_.size();
  if (size != 0.0 && row.time >= step_.at && row.time < step_.end) {
    const double past = (row.y2 - step_.to) * (size > 0.0 ? 1.0 : -1.0) / std::abs(size);
    if (past > overshoot_) overshoot_ = past;
  }
}

RunMetrics MetricRecorder::finish(const core::SimulationSummary& summary) const {
  RunMetrics m;
  m.max_abs_err_y2 = summary.max_abs_err_y2;
  m.max_abs_err_y1 = summary.max_abs_err_y1;
  m.peak_voltage = summary.peak_voltage;
  m.peak_current = summary.peak_current;
  m.saturated_steps = static_cast<double>(summary.saturated_steps);
  m.all_finite = summary.all_finite;
  m.settling_time = (any_row_ && !outside_at_end_) ? settled_from_ : kNaN;
  m.overshoot = step_.size() != 0.0 ? overshoot_ : kNaN;
  const core::GrowthFit fit = core::fit_growth_rate(time_, err_y2_, options_.fit_start, options_.fit_floor);
  m.growth_rate = fit.ok ? fit.rate : kNaN;
  double tail = 0.0;
  for (std::size_t i = 0; i < time_.size(); ++i) {
    if (time_[i] >= options_.fit_start)
      tail = std::max(tail, std::isfinite(err_y2_[i]) ? std::abs(err_y2_[i]) : INFINITY);
  }
  m.tail_max_abs_err_y2 = tail;
  m.stable = m.all_finite && ((fit.ok && fit.rate < 0.0) || tail < options_.fit_floor);
  return m;
}

RunMetrics run_and_measure(const core::Scenario& scenario, const MetricOptions& options, std::vector<double>* time,
                           std::vector<double>* err_y2) {
  MetricRecorder recorder(scenario, options);
  core::SimulationHooks hooks;
  hooks.on_record = [&recorder](const core::RecordRow& row) { recorder.add(row); };
  const core::SimulationSummary summary = core::simulate(scenario, hooks);
  const RunMetrics m = recorder.finish(summary);
  if (time != nullptr) *time = recorder.time();
  if (err_y2 != nullptr) *err_y2 = recorder.err_y2();
  return m;
}

double percentile(std::vector<double> values, double q) {
  if (values.empty()) return kNaN;
  std::sort(values.begin(), values.end());
  const double pos = q / 100.0 * static_cast<double>(values.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, values.size() - 1);
  return values[lo] + (pos - static_cast<double>(lo)) * (values[hi] - values[lo]);
}

}  // namespace ddmr::study
