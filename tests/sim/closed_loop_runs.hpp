#pragma once
// What the closed-loop tests share: the paper scenario and a run that keeps its rows.
#include <vector>

#include "core/config/scenario_yaml.hpp"
#include "core/nodes/simulation.hpp"
#include "core/record/run_recorder.hpp"

namespace ddmr::core::testing_runs {

inline Scenario paper() { return load_scenario(DDMR_SOURCE_DIR "/deploy/scenarios/paper.yaml"); }

// Every recorded row of the run; its summary too when asked.
inline std::vector<RecordRow> run(const Scenario& s, SimulationSummary* summary = nullptr) {
  std::vector<RecordRow> rows;
  SimulationHooks hooks;
  hooks.on_record = [&rows](const RecordRow& r) { rows.push_back(r); };
  const SimulationSummary out = simulate(s, hooks);
  if (summary) *summary = out;
  return rows;
}

}  // namespace ddmr::core::testing_runs
