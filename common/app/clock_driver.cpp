#include "app/clock_driver.hpp"

#include <stdexcept>

#include "app/node_app.hpp"
#include "app/realtime.hpp"
#include "app/steady_clock.hpp"

namespace ddmr::app {

std::uint64_t run_lockstep(core::PeriodicNode& node, const NodeTransport& io, std::chrono::nanoseconds stall) {
  core::LockstepStepper steps(node);
  io.drain(std::nullopt);
  while (!stop_requested() && !steps.advance()) {
    io.drain(std::nullopt);  // what came meanwhile
    if (steps.ready()) continue;
    steps.before_wait();
    if (!io.wait(stall) && !stop_requested()) {
      throw std::runtime_error("lockstep stalled at t = " + std::to_string(core::to_seconds(steps.next_step())) +
                               " s: " + io.describe_stall());
    }
    io.drain(std::nullopt);
  }
  return steps.waits();
}

core::LoopTiming::Report run_realtime(core::PeriodicNode& node, core::TimeNs epoch, const NodeTransport& io,
                                      const RealtimeOptions& realtime, const ReportEvent& report) {
  core::LoopTiming timing(node.period());
  OverrunGuard guard("the loop has been behind its deadlines");
  raise_loop_thread(realtime);
  prefault_stack();
  const core::TimeNs spin = realtime.spin();
  for (core::TimeNs t = node.first_step(); t < node.end() && !stop_requested(); t += node.period()) {
    sleep_then_spin_until(epoch + t, spin);
    const core::TimeNs woke = steady_now();
    const bool missed = timing.record(woke - (epoch + t));
    if (guard.check(woke, missed)) report(guard.event(t));
    io.drain(steady_now() - epoch);
    node.begin_step(t);
    node.end_step(t);
  }
  return timing.report();
}

}  // namespace ddmr::app
