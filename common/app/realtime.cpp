#include "app/realtime.hpp"

#include <linux/capability.h>
#include <malloc.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <dirent.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <string>
#include <utility>

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "core/base/config_error.hpp"

namespace ddmr::app {

namespace {

volatile char g_stack_sink = 0;  // what prefault_stack reads back, so that its writes stay

bool has_capability(int cap) {
  __user_cap_header_struct header{_LINUX_CAPABILITY_VERSION_3, 0};
  __user_cap_data_struct data[2]{};
  if (syscall(SYS_capget, &header, data) != 0) return false;
  return (data[cap / 32].effective & (1u << (cap % 32))) != 0;
}

// mlockall(MCL_FUTURE) makes every later mapping count against RLIMIT_MEMLOCK: without
// CAP_IPC_LOCK and a finite limit, a later allocation (a DDS thread's stack) would fail.
// Locking is only attempted where it cannot turn into such a failure.
bool may_lock_everything() {
  rlimit limit{};
  if (getrlimit(RLIMIT_MEMLOCK, &limit) == 0 && limit.rlim_cur == RLIM_INFINITY) return true;
  return has_capability(CAP_IPC_LOCK);
}

}  // namespace

void RealtimeOptions::validate() const {
  if (priority < 0 || priority > 99) {
    throw core::ConfigError("--rt-priority", "must be a SCHED_FIFO priority in [1, 99], or 0 for the normal "
                                             "scheduler (got " + std::to_string(priority) + ")");
  }
  if (cpu) {
    const long online = sysconf(_SC_NPROCESSORS_ONLN);
    if (*cpu < 0 || *cpu >= online || *cpu >= CPU_SETSIZE) {
      throw core::ConfigError("--cpu", "must be an online CPU in [0, " + std::to_string(online - 1) + "] (got " +
                                           std::to_string(*cpu) + ")");
    }
  }
  if (spin_us < 0 || spin_us > 100'000) {
    throw core::ConfigError("--spin-us", "must be in [0, 100000] us (got " + std::to_string(spin_us) + ")");
  }
  if (loop_boost < 0 || priority + loop_boost > 99) {
    throw core::ConfigError("--loop-boost", "must be in [0, " + std::to_string(99 - priority) +
                                                "] (the loop's priority --rt-priority + boost at most 99; got " +
                                                std::to_string(loop_boost) + ")");
  }
}

void check_spin(const RealtimeOptions& o, core::TimeNs period) {
  if (o.spin() >= period) {
    throw core::ConfigError("--spin-us", "must be below the loop period (" + std::to_string(period / 1000) +
                                             " us; got " + std::to_string(o.spin_us) + " us)");
  }
}

void add_realtime_options(CLI::App& app, RealtimeOptions& o) {
  app.add_option("--rt-priority", o.priority,
                 "real time: SCHED_FIFO priority of the process's threads, 1-99; 0: the normal scheduler")
      ->capture_default_str();
  app.add_option("--cpu", o.cpu, "real time: pin the process's threads to this CPU (default: any)");
  app.add_option("--spin-us", o.spin_us, "real time: the loop sleeps until this long before each deadline, then spins")
      ->capture_default_str();
  app.add_option("--loop-boost", o.loop_boost,
                 "real time: the loop's thread this many SCHED_FIFO priorities above the process's DDS threads")
      ->capture_default_str();
  app.add_flag("--no-mlock{false}", o.lock_memory, "real time: do not lock the process's memory (mlockall)");
}

RealtimeState enter_realtime(const RealtimeOptions& o, bool realtime, const char* node) {
  o.validate();
  RealtimeState state;
  if (!realtime) return state;

  if (o.lock_memory) {
    if (!may_lock_everything()) {
      spdlog::warn("{}: memory not locked: needs CAP_IPC_LOCK or an unlimited RLIMIT_MEMLOCK (ulimit -l unlimited); "
                   "page faults may delay the loop", node);
    } else if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
      spdlog::warn("{}: memory not locked: mlockall failed ({}); page faults may delay the loop", node,
                   std::strerror(errno));
    } else {
      state.memory_locked = true;
    }
    // Freed heap stays with the process (no trim, no mmap'd chunks): memory once faulted
    // in is reused, never returned and faulted in again.
    mallopt(M_TRIM_THRESHOLD, -1);
    mallopt(M_MMAP_MAX, 0);
  }

  if (o.cpu) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(*o.cpu, &set);
    if (sched_setaffinity(0, sizeof set, &set) != 0) {
      spdlog::warn("{}: not pinned to CPU {}: sched_setaffinity failed ({}); running on any CPU", node, *o.cpu,
                   std::strerror(errno));
    } else {
      state.pinned = true;
    }
  }

  if (o.priority > 0) {
    sched_param param{};
    param.sched_priority = o.priority;
    if (sched_setscheduler(0, SCHED_FIFO, &param) != 0) {
      spdlog::warn("{}: SCHED_FIFO priority {} not permitted ({}; needs CAP_SYS_NICE or ulimit -r >= {}); running on "
                   "the normal scheduler", node, o.priority, std::strerror(errno), o.priority);
    } else {
      state.fifo = true;
    }
  }
  prefault_stack();
  spdlog::info("{}: real time: {}, {}, memory {}, spin {} us, loop boost {}", node,
               state.fifo ? "SCHED_FIFO " + std::to_string(o.priority) : std::string("normal scheduler"),
               state.pinned ? "CPU " + std::to_string(*o.cpu) : std::string("any CPU"),
               state.memory_locked ? "locked" : "not locked", o.spin_us, o.loop_boost);
  return state;
}

int raise_loop_thread(const RealtimeOptions& o) {
  // sched_* with pid 0 act on the calling thread alone (Linux), and read the kernel's
  // value: glibc's pthread_getschedparam may answer from a cache that sched_setscheduler
  // (enter_realtime, leave_fifo) does not update.
  sched_param param{};
  if (sched_getscheduler(0) != SCHED_FIFO || sched_getparam(0, &param) != 0) return 0;
  if (o.loop_boost == 0) return param.sched_priority;
  const int process_priority = param.sched_priority;
  param.sched_priority = process_priority + o.loop_boost;
  if (sched_setscheduler(0, SCHED_FIFO, &param) != 0) {
    spdlog::warn("the loop's thread stays at SCHED_FIFO {} with the process's other threads: priority {} "
                 "(--loop-boost {}) not permitted ({}); running on", process_priority, param.sched_priority,
                 o.loop_boost, std::strerror(errno));
    return process_priority;
  }
  return param.sched_priority;
}

int leave_fifo() {
  if (sched_getscheduler(0) != SCHED_FIFO) return 0;
  int moved = 0;
  const sched_param normal{};  // priority 0, as SCHED_OTHER requires
  if (DIR* tasks = opendir("/proc/self/task")) {
    while (const dirent* entry = readdir(tasks)) {
      const long tid = std::strtol(entry->d_name, nullptr, 10);
      if (tid > 0 && sched_setscheduler(static_cast<pid_t>(tid), SCHED_OTHER, &normal) == 0) ++moved;
    }
    closedir(tasks);
  }
  if (moved == 0 && sched_setscheduler(0, SCHED_OTHER, &normal) == 0) moved = 1;  // no /proc: this thread at least
  return moved;
}

OverrunGuard::OverrunGuard(std::string what) : rule_(kOverrunLimit), what_(std::move(what)) {}

bool OverrunGuard::check(core::TimeNs now, bool behind) {
  if (!rule_.update(now, behind)) return false;
  moved_ = leave_fifo();
  return true;
}

core::Event OverrunGuard::event(core::TimeNs t) const {
  std::string text = what_ + " for " + std::to_string(kOverrunLimit / 1'000'000) + " ms without a pause";
  text += moved_ > 0 ? "; " + std::to_string(moved_) +
                           " thread(s) back on the normal scheduler, so that the host keeps its core"
                     : " (on the normal scheduler already)";
  return core::Event{t, core::Severity::kWarning, "loop_overrun", text};
}

void prefault_stack(std::size_t bytes) {
  constexpr std::size_t kChunk = 16 * 1024;
  volatile char chunk[kChunk];
  for (std::size_t i = 0; i < kChunk; i += 4096) chunk[i] = 0;
  if (bytes > kChunk) prefault_stack(bytes - kChunk);
  g_stack_sink = chunk[0];  // after the call: the frame stays (no tail call), so the next chunk is deeper
}

}  // namespace ddmr::app
