#pragma once
// The hardened real-time path of the three processes (docs/realtime.md): the process's
// threads on SCHED_FIFO and, if asked, on one CPU; its memory locked and its heap kept
// (no page fault and no return of memory to the kernel in the loop); and the loops'
// wake-up as a sleep to just before the deadline, then a spin to it. Lockstep runs
// none of it (it has no deadlines).
#include <optional>
#include <string>

#include "core/base/time.hpp"
#include "core/link/loop_timing.hpp"
#include "core/nodes/messages.hpp"

namespace CLI {
class App;
}

namespace ddmr::app {

struct RealtimeOptions {
  // SCHED_FIFO priority of every thread of the process (Fast DDS's receive threads
  // inherit it: a delivery must not wait behind a busy normal process either); 0: the
  // normal scheduler. Below the kernel's threaded interrupts (50).
  int priority = 20;
  std::optional<int> cpu;  // pin every thread to this CPU; none: any CPU
  // [us] how long before each deadline a loop stops sleeping and spins: it absorbs the
  // timer's wake-up latency up to that much, at that much CPU per period. 50: as good as
  // 100 or 200 in the measurements of docs/performance.md ("Real-time path"), at half the
  // CPU or less. 0: sleep only.
  int spin_us = 50;
  bool lock_memory = true;  // mlockall(MCL_CURRENT | MCL_FUTURE)
  // How many SCHED_FIFO priorities the loop's own thread (the robot's and operator's
  // periodic loop, the netem's release loop) runs above the rest of its process, Fast
  // DDS's threads: the middleware's timer thread (a heartbeat every 10 ms per writer, and
  // a sort of its whole timer list after each) then never holds up a deadline, while its
  // deliveries still come before any normal process. 0: the loop at --rt-priority too.
  int loop_boost = 1;

  // ConfigError naming the flag: priority in [0, 99], cpu an online CPU, spin in
  // [0, 100000] us, loop boost in [0, 99 - priority].
  void validate() const;
  core::TimeNs spin() const { return static_cast<core::TimeNs>(spin_us) * 1000; }
};

// Registers --rt-priority, --cpu, --spin-us, --loop-boost and --no-mlock.
void add_realtime_options(CLI::App& app, RealtimeOptions& options);

// What was applied; what was asked but not permitted was warned about (one line each).
struct RealtimeState {
  bool fifo = false;
  bool pinned = false;
  bool memory_locked = false;
};

// Validates `options` (ConfigError), then, in a real-time run only, applies them to the
// calling process: call it before any thread is started (the DDS participant's threads
// inherit the scheduler and the CPU). `node` names the process in the log lines.
RealtimeState enter_realtime(const RealtimeOptions& options, bool realtime, const char* node);

// Touches `bytes` of the calling thread's stack, so that the loop's deepest calls find
// their pages present (and, with the memory locked, kept).
void prefault_stack(std::size_t bytes = 256 * 1024);

// On SCHED_FIFO: the calling thread, a real-time loop, `options.loop_boost` priorities
// above the process's other threads (which stay where enter_realtime put them). Returns
// the loop's SCHED_FIFO priority then, 0 when the thread is not on SCHED_FIFO.
int raise_loop_thread(const RealtimeOptions& options);

// `spin` must be below the loop's `period` (ConfigError "--spin-us" otherwise).
void check_spin(const RealtimeOptions& options, core::TimeNs period);

// How long a loop on SCHED_FIFO may stay behind its deadlines without a pause before its
// process goes back to the normal scheduler (core::SustainedOverrun): long enough that a
// host stall (tens of ms here) never trips it, short enough that an overloaded node
// gives its core back within a second instead of hanging the host.
inline constexpr core::TimeNs kOverrunLimit = 1'000'000'000;  // [ns]

// If the calling thread is on SCHED_FIFO: every thread of the process onto the normal
// scheduler. Returns the threads moved (0 when the process was not on SCHED_FIFO). The
// run goes on, late but not starving the host; OverrunGuard says so.
int leave_fifo();

// A real-time loop's guard against owning its core: core::SustainedOverrun's rule over
// kOverrunLimit, then leave_fifo, once, and the warning event (kind "loop_overrun") that
// says what fell behind and what was done:
//   OverrunGuard guard("the loop has been behind its deadlines");
//   if (guard.check(woke, missed)) report(guard.event(t));
class OverrunGuard {
 public:
  explicit OverrunGuard(std::string what);  // what fell behind, for the event's text
  // At each wake-up: the steady time and whether the loop is behind. True once, when it
  // has been behind for kOverrunLimit: the process has then left SCHED_FIFO.
  bool check(core::TimeNs now, bool behind);
  // The event for a record whose run time is `t` (after check() said true).
  core::Event event(core::TimeNs t) const;

 private:
  core::SustainedOverrun rule_;
  std::string what_;
  int moved_ = 0;  // threads leave_fifo moved
};

}  // namespace ddmr::app
