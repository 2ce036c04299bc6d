// Benchmark: how many times faster than real time the in-process simulator runs the
// paper scenario (target: >= 200x). Prints one line per repetition and the median.
//   build/bench/bench_sim_speed [scenario.yaml] [repetitions]
#include <fmt/format.h>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "core/config/scenario_yaml.hpp"
#include "core/nodes/simulation.hpp"

int main(int argc, char** argv) {
  const std::string path = argc > 1 ? argv[1] : DDMR_SOURCE_DIR "/deploy/scenarios/paper.yaml";
  const int reps = argc > 2 ? std::atoi(argv[2]) : 5;
  try {
    const ddmr::core::Scenario scenario = ddmr::core::load_scenario(path);
    std::vector<double> ratios;
    for (int i = 0; i < reps; ++i) {
      // Recording into memory is part of the run (the CSV file is not: that is I/O).
      std::vector<ddmr::core::RecordRow> rows;
      // Reserved up front: page faults of a growing buffer are not the simulator's cost.
      rows.reserve(static_cast<std::size_t>(scenario.duration * scenario.rates.record) + 2);
      ddmr::core::SimulationHooks hooks;
      hooks.on_record = [&rows](const ddmr::core::RecordRow& r) { rows.push_back(r); };
      const auto start = std::chrono::steady_clock::now();
      const ddmr::core::SimulationSummary s = ddmr::core::simulate(scenario, hooks);
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      ratios.push_back(s.duration / wall);
      fmt::print("run {}: {:.3f} s simulated in {:.4f} s wall: {:.0f}x real time ({} rows)\n", i + 1, s.duration, wall,
                 s.duration / wall, rows.size());
    }
    std::sort(ratios.begin(), ratios.end());
    fmt::print("median: {:.0f}x real time (target >= 200x)\n", ratios[ratios.size() / 2]);
  } catch (const std::exception& e) {
    fmt::print(stderr, "bench_sim_speed: {}\n", e.what());
    return 1;
  }
  return 0;
}
