#pragma once
// The real-time clock of the processes: CLOCK_MONOTONIC in nanoseconds, shared by
// every process on one host (across hosts it must be synchronised, e.g. by PTP).
// Only the nodes read it; the core receives times as arguments.
#include <time.h>

#include <cerrno>

#include "core/base/time.hpp"

namespace ddmr::app {

inline core::TimeNs steady_now() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<core::TimeNs>(ts.tv_sec) * core::kNsPerSecond + ts.tv_nsec;
}

// Sleeps until the absolute instant `deadline` (no drift from relative sleeps).
inline void sleep_until(core::TimeNs deadline) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(deadline / core::kNsPerSecond);
  ts.tv_nsec = static_cast<long>(deadline % core::kNsPerSecond);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

// Sleeps until `spin` before `deadline`, then spins to it: the timer's wake-up latency
// (tens to hundreds of us) is absorbed up to `spin`, at the cost of that much CPU.
inline void sleep_then_spin_until(core::TimeNs deadline, core::TimeNs spin) {
  sleep_until(deadline - spin);
  while (steady_now() < deadline) {
  }
}

}  // namespace ddmr::app
