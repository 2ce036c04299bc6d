#pragma once
// The one clock driver of the robot and the operator: it runs a node core
// (core::PeriodicNode) on the steady clock, with absolute deadlines from the run's
// epoch, or in lockstep, where each step runs once its inputs are promised.
#include <chrono>
#include <functional>
#include <optional>
#include <string>

#include "app/realtime.hpp"
#include "core/base/time.hpp"
#include "core/link/lockstep.hpp"
#include "core/link/loop_timing.hpp"
#include "core/nodes/messages.hpp"

namespace ddmr::app {

// What the node's transport offers the driver.
struct NodeTransport {
  // Everything received so far into the core. `now`: the run's time (real time), or
  // nullopt (lockstep).
  std::function<void(std::optional<core::TimeNs> now)> drain;
  // Blocks until something arrives or a stop is requested; false at the timeout.
  std::function<bool(std::chrono::nanoseconds timeout)> wait;
  // What the node has of its upstreams, for a stall message: "the netem's markers did
  // not come within run.discovery_timeout (...)".
  std::function<std::string()> describe_stall;
};

// Lockstep to the node's end (or a stop). Throws std::runtime_error when no input came
// within `stall`. Returns how often the node waited.
std::uint64_t run_lockstep(core::PeriodicNode& node, const NodeTransport& io, std::chrono::nanoseconds stall);

// How a node reports an event of its loop (logged and published, as its core's are).
using ReportEvent = std::function<void(const core::Event&)>;

// Real time: step t runs at epoch + t [steady clock ns], from the node's first step to
// its end (or a stop), on the calling thread raised above its process's other threads
// (raise_loop_thread); each wake-up sleeps to realtime.spin() before it, then spins. A loop behind
// its deadlines for kOverrunLimit without a pause leaves SCHED_FIFO (leave_fifo) and
// reports it once (OverrunGuard, kind "loop_overrun"). Returns how late each step woke up.
core::LoopTiming::Report run_realtime(core::PeriodicNode& node, core::TimeNs epoch, const NodeTransport& io,
                                      const RealtimeOptions& realtime, const ReportEvent& report);

}  // namespace ddmr::app
