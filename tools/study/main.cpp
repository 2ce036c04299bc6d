// ddmr-study: a Monte Carlo study and a one-at-a-time sensitivity sweep of the in-process
// loop (core::simulate), on every core.
//
//   scenario.yaml + --vary KEY=uniform:LO:HI|normal:MEAN:SD ... --samples N --seed S
//     -> DIR/samples.csv (the draws and the metrics per sample), DIR/summary.json
//        (percentiles, unstable count), DIR/worst_<1..3>.csv (err_y2 of the worst samples)
//   --sensitivity PERCENT -> DIR/sensitivity.csv (plant_error of +-PERCENT per parameter)
//   --plot -> tools/plot_study.py DIR (docs/robustness.md, "Studies")
#include <fmt/core.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <exception>
#include <fstream>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "app/node_app.hpp"
#include "app/summary_json.hpp"
#include "core/base/config_error.hpp"
#include "core/config/scenario_yaml.hpp"
#include "core/model/robot_params.hpp"
#include "core/record/csv_writer.hpp"
#include "study.hpp"

namespace {

using namespace ddmr;
using study::RunMetrics;

// The metrics of samples.csv and summary.json, by column name.
struct MetricColumn {
  const char* name;
  double RunMetrics::*member;
};
const std::vector<MetricColumn>& metric_columns() {
  static const std::vector<MetricColumn> columns = {
      {"max_abs_err_y2", &RunMetrics::max_abs_err_y2}, {"max_abs_err_y1", &RunMetrics::max_abs_err_y1},
      {"settling_time", &RunMetrics::settling_time},   {"overshoot", &RunMetrics::overshoot},
      {"peak_voltage", &RunMetrics::peak_voltage},     {"peak_current", &RunMetrics::peak_current},
      {"growth_rate", &RunMetrics::growth_rate},       {"saturated_steps", &RunMetrics::saturated_steps},
  };
  return columns;
}

// A progress bar on stderr, redrawn as tasks finish (from any worker).
class Progress {
 public:
  Progress(bool enabled, std::string what, std::size_t total)
      : enabled_(enabled), what_(std::move(what)), total_(total) {}
  void done_one() {
    if (!enabled_) return;
    std::lock_guard<std::mutex> lock(mutex_);
    ++done_;
    const int width = 30;
    const auto filled = static_cast<int>(width * done_ / std::max<std::size_t>(total_, 1));
    fmt::print(stderr, "\r  {} [{}{}] {}/{}", what_, std::string(filled, '#'), std::string(width - filled, '.'), done_,
               total_);
    if (done_ == total_) fmt::print(stderr, "\n");
  }

 private:
  bool enabled_;
  std::string what_;
  std::size_t total_;
  std::size_t done_ = 0;
  std::mutex mutex_;
};

// Runs task(i) for i in [0, n) on `threads` workers, each taking the next index. The
// first exception a task throws is rethrown here once every worker has stopped.
void run_parallel(std::size_t n, unsigned threads, const std::function<void(std::size_t)>& task, Progress& progress) {
  std::atomic<std::size_t> next{0};
  std::exception_ptr failure;
  std::mutex failure_mutex;
  auto worker = [&] {
    for (std::size_t i; (i = next.fetch_add(1)) < n;) {
      try {
        task(i);
      } catch (...) {
        std::lock_guard<std::mutex> lock(failure_mutex);
        if (!failure) failure = std::current_exception();
        next = n;  // stop handing out work
      }
      progress.done_one();
    }
  };
  std::vector<std::thread> pool;
  for (unsigned t = 0; t < std::max(1u, threads); ++t) pool.emplace_back(worker);
  for (std::thread& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
}

std::string text(double v) { return study::value_text(v); }

// A CSV of text cells: sensitivity.csv names its parameters, and each value is written in
// its shortest round-trip form (core::CsvWriter takes doubles only).
class TextCsv {
 public:
  TextCsv(const std::string& path, const std::vector<std::string>& header) : path_(path), out_(path) {
    if (!out_) throw std::runtime_error("cannot write " + path);
    row(header);
  }
  void row(const std::vector<std::string>& cells) {
    for (std::size_t i = 0; i < cells.size(); ++i) out_ << (i ? "," : "") << cells[i];
    out_ << '\n';
  }
  void close() {
    out_.close();
    if (!out_) throw std::runtime_error("cannot write " + path_);
  }

 private:
  std::string path_;
  std::ofstream out_;
};

struct SampleResult {
  std::vector<double> values;
  bool valid = false;  // false: a drawn value broke its key's rule; not run
  std::string invalid_reason;
  RunMetrics metrics;
};

// The worst samples by max |y2 - y_m| (a non-finite run first), ties by index: the same
// set whatever order the samples finish in.
struct WorstTrace {
  std::size_t sample;
  double badness;
  std::vector<double> time, err_y2;
};
bool worse(const WorstTrace& a, const WorstTrace& b) {
  return a.badness != b.badness ? a.badness > b.badness : a.sample < b.sample;
}

nlohmann::json json_number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

std::string describe(const study::VarySpec& s) {
  return s.kind == study::VarySpec::Kind::kUniform ? "uniform:" + text(s.a) + ":" + text(s.b)
                                                   : "normal:" + text(s.a) + ":" + text(s.b);
}

// Runs tools/plot_study.py on DIR; its own messages (matplotlib missing, say) pass through.
int run_plot_script(const std::string& dir) {
  const std::string script = DDMR_PLOT_STUDY_SCRIPT;
  std::fflush(stdout);  // our lines before the script's
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("cannot start /usr/bin/python3");
  if (pid == 0) {
    execl("/usr/bin/python3", "python3", script.c_str(), dir.c_str(), static_cast<char*>(nullptr));
    std::fprintf(stderr, "ddmr-study: cannot run /usr/bin/python3 %s\n", script.c_str());
    _exit(127);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 1;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"ddmr-study: Monte Carlo studies and sensitivity sweeps of the loop, in process (no DDS)"};
  std::string scenario_path;
  std::vector<std::string> overrides;
  std::vector<std::string> varies;
  std::string output;
  std::size_t samples = 0;
  std::uint64_t seed = 1;
  unsigned threads = std::max(1u, std::thread::hardware_concurrency());
  double sensitivity_percent = 0.0;
  study::MetricOptions metric_options;
  bool plot = false;
  bool quiet = false;
  bool progress_forced = false;
  app.add_option("--scenario", scenario_path, "scenario YAML file")->required();
  app.add_option("--set", overrides, "override one value, KEY=VALUE (dotted key, e.g. links.tau_up=0.45)");
  app.add_option("--vary", varies,
                 "vary one numeric key per sample, KEY=uniform:LO:HI or KEY=normal:MEAN:SD "
                 "(e.g. plant_error.chassis_mass=uniform:-0.05:0.05); repeatable");
  app.add_option("--samples", samples, "number of samples");
  app.add_option("--seed", seed, "study seed: sample i draws from its own stream of (seed, i)");
  app.add_option("--output", output, "output folder")->required();
  app.add_option("--threads", threads,
                 "worker threads (default: one per hardware thread); results do not depend on it");
  app.add_option("--sensitivity", sensitivity_percent,
                 "one-at-a-time sweep: plant_error of +PERCENT and -PERCENT per robot parameter "
                 "(only the plant_error keys of --vary, if any)");
  app.add_option("--settle-band", metric_options.settle_band, "settling: |y2 - y_m| stays below this [rad]");
  app.add_option("--fit-start", metric_options.fit_start, "fit the decay rate of y2 - y_m from this time on [s]");
  app.add_option("--fit-floor", metric_options.fit_floor, "ignore |y2 - y_m| below this in the fit [rad]");
  app.add_flag("--plot", plot, "plot the study with tools/plot_study.py (needs matplotlib)");
  app.add_flag("--quiet", quiet, "no progress bar");
  app.add_flag("--progress", progress_forced, "show the progress bar even when stderr is not a terminal");
  if (const std::optional<int> done = app::parse_command_line(app, argc, argv, "ddmr-study")) return *done;

  try {
    // Configuration phase: every error names what is wrong and exits 2.
    core::Scenario base = core::load_scenario(scenario_path);
    app::apply_set_options(base, overrides);
    base.output = output;
    base.validate();
    std::vector<study::VarySpec> specs;
    std::set<std::string> keys;
    for (const std::string& v : varies) {
      try {
        specs.push_back(study::parse_vary(v));
      } catch (const std::invalid_argument& e) {
        throw core::ConfigError("--vary", e.what());
      }
      if (!keys.insert(specs.back().key).second) {
        throw core::ConfigError("--vary", "key " + specs.back().key + " given twice");
      }
      // The scenario's own check of the key and its rules, at the distribution's centre.
      core::Scenario probe = base;
      core::apply_override(probe, specs.back().key, study::value_text(specs.back().centre()));
    }
    const bool sensitivity = app.count("--sensitivity") > 0;
    if (sensitivity && !(sensitivity_percent > 0.0 && sensitivity_percent < 100.0)) {
      throw core::ConfigError("--sensitivity",
                              "must be a percentage in (0, 100) (got " + text(sensitivity_percent) + ")");
    }
    if (samples == 0 && !sensitivity) {
      throw core::ConfigError("--samples", "must be >= 1 (or give --sensitivity)");
    }
    if (samples > 0 && specs.empty()) throw core::ConfigError("--vary", "a study needs at least one --vary");
    if (samples > 1000000)
      throw core::ConfigError("--samples", "at most 1000000 (got " + std::to_string(samples) + ")");
    if (!(metric_options.settle_band > 0.0 && std::isfinite(metric_options.settle_band))) {
      throw core::ConfigError("--settle-band",
                              "must be a finite error > 0 rad (got " + text(metric_options.settle_band) + ")");
    }
    if (!(metric_options.fit_start >= 0.0 && metric_options.fit_start < base.duration)) {
      throw core::ConfigError("--fit-start", "must be a time in [0, duration = " + text(base.duration) + " s) (got " +
                                                 text(metric_options.fit_start) + ")");
    }
    if (!(metric_options.fit_floor > 0.0 && std::isfinite(metric_options.fit_floor))) {
      throw core::ConfigError("--fit-floor",
                              "must be a finite error > 0 rad (got " + text(metric_options.fit_floor) + ")");
    }
    if (threads < 1 || threads > 1024)
      throw core::ConfigError("--threads", "must be in [1, 1024] (got " + std::to_string(threads) + ")");
    core::require_writable_folder(output, "--output");
    {
      std::ofstream resolved(output + "/scenario.yaml");
      resolved << core::to_yaml(base);
    }
    const bool show_progress = !quiet && (progress_forced || isatty(STDERR_FILENO));

    if (samples > 0) {
      std::vector<SampleResult> results(samples);
      std::vector<WorstTrace> worst;
      std::mutex worst_mutex;
      const std::size_t kWorst = 3;
      Progress bar(show_progress, "samples", samples);
      run_parallel(
          samples, threads,
          [&](std::size_t i) {
            SampleResult& r = results[i];
            r.values = study::draw_sample(specs, seed, i);
            core::Scenario s;
            try {
              s = study::sample_scenario(base, specs, r.values);
            } catch (const core::ConfigError& e) {
              r.invalid_reason = e.what();
              return;
            }
            WorstTrace trace{i, 0.0, {}, {}};
            r.metrics = study::run_and_measure(s, metric_options, &trace.time, &trace.err_y2);
            r.valid = true;
            trace.badness =
                r.metrics.all_finite && std::isfinite(r.metrics.max_abs_err_y2) ? r.metrics.max_abs_err_y2 : INFINITY;
            std::lock_guard<std::mutex> lock(worst_mutex);
            worst.push_back(std::move(trace));
            std::sort(worst.begin(), worst.end(), worse);
            if (worst.size() > kWorst) worst.resize(kWorst);
          },
          bar);

      std::vector<std::string> header{"sample"};
      for (const auto& s : specs) header.push_back(s.key);
      header.push_back("valid");
      for (const auto& c : metric_columns()) header.push_back(c.name);
      header.push_back("stable");
      TextCsv csv(output + "/samples.csv", header);
      std::size_t unstable = 0, invalid = 0;
      nlohmann::json invalid_samples = nlohmann::json::array();
      for (std::size_t i = 0; i < samples; ++i) {
        const SampleResult& r = results[i];
        std::vector<std::string> cells{std::to_string(i)};
        for (double v : r.values) cells.push_back(text(v));
        cells.push_back(r.valid ? "1" : "0");
        for (const auto& c : metric_columns()) cells.push_back(r.valid ? text(r.metrics.*c.member) : "nan");
        cells.push_back(r.valid ? (r.metrics.stable ? "1" : "0") : "nan");
        csv.row(cells);
        if (!r.valid) {
          ++invalid;
          invalid_samples.push_back({{"sample", i}, {"error", r.invalid_reason}});
        } else if (!r.metrics.stable) {
          ++unstable;
        }
      }
      csv.close();

      nlohmann::json j;
      j["scenario"] = base.name;
      j["samples"] = samples;
      j["seed"] = seed;
      j["valid"] = samples - invalid;
      j["unstable"] = unstable;
      j["invalid"] = invalid;
      j["invalid_samples"] = invalid_samples;
      j["settle_band"] = metric_options.settle_band;
      j["fit_start"] = metric_options.fit_start;
      j["fit_floor"] = metric_options.fit_floor;
      for (const auto& s : specs) j["vary"].push_back({{"key", s.key}, {"distribution", describe(s)}});
      // Percentiles over the valid samples whose figure exists (finite); "missing" counts
      // the others (a run that did not settle, a fit with too few points, ...).
      for (const auto& c : metric_columns()) {
        std::vector<double> v;
        for (const SampleResult& r : results) {
          if (r.valid && std::isfinite(r.metrics.*c.member)) v.push_back(r.metrics.*c.member);
        }
        j["metrics"][c.name] = {{"p5", json_number(study::percentile(v, 5))},
                                {"p50", json_number(study::percentile(v, 50))},
                                {"p95", json_number(study::percentile(v, 95))},
                                {"max", json_number(study::percentile(v, 100))},
                                {"count", v.size()},
                                {"missing", samples - invalid - v.size()}};
      }
      j["worst"] = nlohmann::json::array();
      for (std::size_t k = 0; k < worst.size(); ++k) {
        const std::string name = "worst_" + std::to_string(k + 1) + ".csv";
        TextCsv trace(output + "/" + name, {"time", "err_y2"});
        for (std::size_t n = 0; n < worst[k].time.size(); ++n)
          trace.row({text(worst[k].time[n]), text(worst[k].err_y2[n])});
        trace.close();
        j["worst"].push_back({{"file", name},
                              {"sample", worst[k].sample},
                              {"max_abs_err_y2", json_number(results[worst[k].sample].metrics.max_abs_err_y2)}});
      }
      app::write_json_file(output + "/summary.json", j);

      fmt::print("ddmr-study: {} samples of {} (seed {}): {} unstable, {} not run (a drawn value broke a rule)\n",
                 samples, base.name, seed, unstable, invalid);
      for (const auto& c : metric_columns()) {
        const auto& m = j["metrics"][c.name];
        auto show = [](const nlohmann::json& v) {
          return v.is_null() ? std::string("-") : fmt::format("{:.4g}", v.get<double>());
        };
        fmt::print("  {:<15} p5 {:>10}  p50 {:>10}  p95 {:>10}  max {:>10}\n", c.name, show(m["p5"]), show(m["p50"]),
                   show(m["p95"]), show(m["max"]));
      }
      for (const auto& bad : invalid_samples) {
        fmt::print("warning: sample {} not run: {}\n", bad["sample"].get<std::size_t>(),
                   bad["error"].get<std::string>());
      }
      fmt::print("  wrote {}/samples.csv, summary.json, worst_*.csv, scenario.yaml\n", output);
    }

    if (sensitivity) {
      // The robot's parameters, or only the plant_error keys of --vary.
      std::vector<std::string> params;
      const std::string prefix = "plant_error.";
      std::set<std::string> robot_keys;
      for (const auto& f : core::robot_param_fields()) robot_keys.insert(prefix + f.name);
      if (specs.empty()) {
        for (const auto& f : core::robot_param_fields()) params.push_back(prefix + f.name);
      } else {
        for (const auto& s : specs) {
          if (robot_keys.count(s.key) > 0) {
            params.push_back(s.key);
          } else {
            fmt::print("note: --sensitivity skips {}: it perturbs plant_error keys only\n", s.key);
          }
        }
        if (params.empty()) throw core::ConfigError("--sensitivity", "no --vary key is a plant_error key");
      }
      struct Case {
        std::string parameter;
        double error;
        RunMetrics metrics;
      };
      std::vector<Case> cases{{"nominal", 0.0, {}}};
      for (const std::string& p : params) {
        cases.push_back({p, sensitivity_percent / 100.0, {}});
        cases.push_back({p, -sensitivity_percent / 100.0, {}});
      }
      Progress bar(show_progress, "sensitivity", cases.size());
      run_parallel(
          cases.size(), threads,
          [&](std::size_t i) {
            core::Scenario s = base;
            // Alone: this one error, the scenario's other values as they are.
            if (cases[i].parameter != "nominal") core::apply_override(s, cases[i].parameter, text(cases[i].error));
            cases[i].metrics = study::run_and_measure(s, metric_options);
          },
          bar);
      TextCsv csv(output + "/sensitivity.csv",
                  {"parameter", "error", "max_abs_err_y2", "growth_rate", "stable", "saturated_steps"});
      fmt::print("ddmr-study: sensitivity to +-{} % plant error, one parameter at a time\n", text(sensitivity_percent));
      fmt::print("  {:<36} {:>8} {:>14} {:>12} {:>10}\n", "parameter", "error", "max|y2-y_m|", "rate [1/s]",
                 "saturated");
      for (const Case& c : cases) {
        csv.row({c.parameter, text(c.error), text(c.metrics.max_abs_err_y2), text(c.metrics.growth_rate),
                 c.metrics.stable ? "1" : "0", text(c.metrics.saturated_steps)});
        fmt::print("  {:<36} {:>+8.4f} {:>14.4e} {:>12.5f} {:>10.0f}{}\n", c.parameter, c.error,
                   c.metrics.max_abs_err_y2, c.metrics.growth_rate, c.metrics.saturated_steps,
                   c.metrics.stable ? "" : "   NOT STABLE");
      }
      csv.close();
      fmt::print("  wrote {}/sensitivity.csv\n", output);
    }

    if (plot) {
      const int rc = run_plot_script(output);
      if (rc != 0) {
        std::fprintf(stderr, "ddmr-study: error: tools/plot_study.py failed (exit %d); the study's files are written\n",
                     rc);
        return 1;
      }
    }
    return 0;
  } catch (const core::ConfigError& e) {
    std::fprintf(stderr, "ddmr-study: configuration error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ddmr-study: error: %s\n", e.what());
    return 1;
  }
}
