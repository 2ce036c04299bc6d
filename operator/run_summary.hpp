#pragma once
// The operator's report of the run: summary.json and its console lines.
#include <optional>

#include "core/config/scenario.hpp"
#include "core/link/loop_timing.hpp"
#include "core/nodes/node_reports.hpp"
#include "recorder.hpp"

namespace ddmr::op {

void write_summary(const core::Scenario& scenario, const Recorder& recorder, const core::OperatorSummary& own,
                   double wall_seconds);

}  // namespace ddmr::op
