#pragma once
// What each process reports at its end, as plain data: the node cores fill what they
// decide, the process adds what only its transport knows (DDS's own counters), and the
// app layer writes it to <output>/<node>_summary.json. Tests read those files, never the
// wording of a log line.
#include <algorithm>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/base/time.hpp"
#include "core/link/loop_timing.hpp"
#include "core/link/netem.hpp"
#include "core/safety/sample_screen.hpp"
#include "core/safety/watchdog.hpp"

namespace ddmr::core {

// Samples on a one-writer stream from a writer other than the one in use: counted by the
// transport, refused when it can tell writers apart (DDS-Security), used otherwise.
struct UnexpectedWriters {
  std::uint64_t samples = 0;
  bool refused = false;
};

// What the model-based holds could not rebuild exactly (docs/holds.md), each counted once;
// zero with the other holds, and in lockstep where nothing arrives late.
struct RebuildCounts {
  std::uint64_t late_samples = 0;    // samples used past the w2 their rebuild kept (real time, stalls)
  std::uint64_t late_commands = 0;   // commands first used after their base left the robot's record
  std::uint64_t foreign_models = 0;  // commands carrying a reference model of another order
};

// DDS's own view of a stream, next to the watchdog's (which acts on the stamps).
struct StreamHealth {
  std::uint64_t deadlines_missed = 0;
  std::uint64_t writers_lost = 0;   // liveliness lost
  std::uint64_t samples_lost = 0;
};

struct RobotSummary {
  std::uint32_t robot_id = 0;
  std::string clock;                      // "lockstep" | "realtime"
  std::uint64_t heading_samples_sent = 0;
  std::uint64_t telemetry_rows = 0;
  std::uint64_t telemetry_samples = 0;    // DDS samples that carried them (filled by the process)
  std::uint64_t non_finite_steps = 0;     // inner steps whose state was not finite
  std::uint64_t lockstep_waits = 0;       // times the robot waited for the netem's markers
  std::uint64_t saturated_steps = 0;      // inner steps whose voltage hit the limit
  double voltage_limit = 0.0;             // [V]
  ScreenCounts loopback_screen, downlink_screen;
  std::uint64_t foreign_loopback_headings = 0, foreign_commands = 0;  // other robot ids
  std::optional<double> joined_at;        // [s] when it joined a run in progress
  std::uint64_t ignored_before_join = 0;  // loop-back headings of the previous robot
  std::uint64_t mode_changes = 0, stops = 0, reengagements = 0;
  RobotMode final_mode = RobotMode::kClosedLoop;
  std::uint64_t config_refusals = 0;      // link or design changes refused during the run
  RebuildCounts rebuilds;                 // the loop-back and downlink model holds
  std::optional<LoopTiming::Report> loop_timing;  // real time only
  // The transport's (filled by the process).
  StreamHealth dds;                       // loop-back and command streams together
  UnexpectedWriters unexpected_loopback_headings, unexpected_commands;
};

// A robot's netem statistics: arrival minus stamp of its raw headings, on the run's
// clock (transport latency plus the clock offset between the hosts).
struct ClockOffset {
  std::uint64_t n = 0;
  TimeNs min = 0, max = 0;
  double mean = 0.0;
  void add(TimeNs d) {
    min = n == 0 ? d : std::min(min, d);
    max = n == 0 ? d : std::max(max, d);
    ++n;
    mean += (static_cast<double>(d) - mean) / static_cast<double>(n);
  }
};

// One served robot's netem report (a netem serving several robots writes one per robot,
// into that robot's output folder).
struct NetemSummary {
  std::uint32_t robot_id = 0;
  std::string clock;
  LinkStats uplink, loopback, downlink;
  // Real time: the first releases of each link that left after their gate (run time).
  std::vector<PastGateRelease> uplink_past_gate, loopback_past_gate, downlink_past_gate;
  // Real time: each link's slowest releases (run time), in scheduled order.
  std::vector<SlowRelease> uplink_slowest, loopback_slowest, downlink_slowest;
  std::optional<TimeNs> epoch;            // real time: the run's start on this host's steady clock [ns]
  ClockOffset clock_offset;               // real time only (n = 0 in lockstep)
  std::optional<double> joined_at;        // [s] when the netem joined the run in progress
  std::uint64_t foreign_samples = 0;      // in this robot's partition, naming another robot_id
  // The transport's (filled by the process).
  UnexpectedWriters unexpected_raw_headings, unexpected_raw_commands;
};

// The operator's own counters; the run's figures (errors, peaks) come from the recorder.
struct OperatorSummary {
  std::uint32_t robot_id = 0;
  std::string clock;
  ScreenCounts uplink_screen;
  std::uint64_t foreign_uplink_headings = 0;
  std::uint64_t commands_sent = 0;
  std::uint64_t commands_withheld = 0;    // while a link configuration was refused
  std::optional<double> joined_at;        // [s]
  bool forced_beyond_tau_max = false;
  RebuildCounts rebuilds;                 // the uplink model hold (late_samples only)
  std::optional<LoopTiming::Report> loop_timing;  // real time only
  // The transport's (filled by the process).
  UnexpectedWriters unexpected_uplink_headings;
};

}  // namespace ddmr::core
