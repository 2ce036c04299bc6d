// bench_timer_floor: the host's timer floor with timestamps, for bench/run.sh.
// cyclictest says how late a 1 kHz sleeper wakes, but not when: a late release of the
// netem can then only be set beside the run's worst wake-up. This probe runs beside a
// run, one thread per CPU (each pinned, SCHED_FIFO at --priority where permitted, memory
// locked), sleeps to absolute deadlines on CLOCK_MONOTONIC (the steady clock every
// process of the host shares, the netem's too), and keeps every wake-up later than
// --threshold-us with its deadline. At the end (--duration, or SIGINT/SIGTERM) it prints
// one JSON object: per thread the wake-ups, p99 and max lateness [us]; and the stalls,
// [cpu, deadline_ns, lateness_ns], in deadline order per thread.
//   bench_timer_floor [--duration S] [--interval-us US] [--priority P] [--threshold-us T]
#include <fmt/format.h>
#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <unistd.h>

#include "app/node_app.hpp"
#include "core/link/loop_timing.hpp"

namespace {

using ddmr::core::TimeNs;

struct FloorOptions {
  double duration = 10.0;        // [s]
  std::uint32_t interval_us = 1000;
  int priority = 80;             // SCHED_FIFO; 0: the normal scheduler
  std::uint32_t threshold_us = 500;
};

struct Stall {
  TimeNs deadline;  // [ns] CLOCK_MONOTONIC
  TimeNs lateness;  // [ns]
};

struct ThreadResult {
  int cpu = 0;
  ddmr::core::LatencyStats lateness;
  std::vector<Stall> stalls;
  std::string scheduler;
};

TimeNs monotonic_ns() {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
  return static_cast<TimeNs>(t.tv_sec) * 1'000'000'000 + t.tv_nsec;
}

timespec to_timespec(TimeNs ns) {
  return timespec{static_cast<time_t>(ns / 1'000'000'000), static_cast<long>(ns % 1'000'000'000)};
}

// Pins the calling thread to `cpu` and, if asked and permitted, puts it on SCHED_FIFO.
// Returns the scheduler it runs on, as a word for the report.
std::string place_thread(int cpu, int priority) {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  if (pthread_setaffinity_np(pthread_self(), sizeof set, &set) != 0) {
    throw std::runtime_error(fmt::format("cannot pin a thread to CPU {}", cpu));
  }
  if (priority <= 0) return "SCHED_OTHER";
  sched_param p{};
  p.sched_priority = priority;
  if (pthread_setschedparam(pthread_self(), SCHED_FIFO, &p) != 0) return "SCHED_OTHER (SCHED_FIFO not permitted)";
  return fmt::format("SCHED_FIFO {}", priority);
}

void measure(ThreadResult& r, const FloorOptions& o, TimeNs end, const std::atomic<bool>& failed) {
  r.scheduler = place_thread(r.cpu, o.priority);
  const TimeNs interval = static_cast<TimeNs>(o.interval_us) * 1000;
  const TimeNs threshold = static_cast<TimeNs>(o.threshold_us) * 1000;
  TimeNs deadline = monotonic_ns() + interval;
  while (deadline < end && !ddmr::app::stop_requested() && !failed.load()) {
    const timespec at = to_timespec(deadline);
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &at, nullptr) == EINTR) {
    }
    const TimeNs lateness = monotonic_ns() - deadline;
    r.lateness.add(lateness);
    // Preallocated (below): a stall is kept without a heap allocation; past the room
    // the stalls are still counted in the statistics.
    if (lateness >= threshold && r.stalls.size() < r.stalls.capacity()) r.stalls.push_back({deadline, lateness});
    // The next deadline after a long stall is the next one still ahead, as cyclictest
    // does: the missed ones are one stall, not many.
    deadline += interval;
    const TimeNs now = monotonic_ns();
    if (deadline <= now) deadline += ((now - deadline) / interval + 1) * interval;
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App cli{"bench_timer_floor: timestamped timer wake-ups, one thread per CPU"};
  FloorOptions o;
  cli.add_option("--duration", o.duration, "how long to measure [s] (SIGINT/SIGTERM end it sooner)")
      ->check(CLI::Range(0.01, 86400.0));
  cli.add_option("--interval-us", o.interval_us, "sleep period [us]")->check(CLI::Range(100u, 1'000'000u));
  cli.add_option("--priority", o.priority, "SCHED_FIFO priority, 0 for the normal scheduler")->check(CLI::Range(0, 99));
  cli.add_option("--threshold-us", o.threshold_us, "keep every wake-up at least this late [us]")
      ->check(CLI::Range(1u, 10'000'000u));
  CLI11_PARSE(cli, argc, argv);
  try {
    ddmr::app::install_stop_handlers();
    if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
      std::fprintf(stderr, "bench_timer_floor: memory not locked (%s)\n", std::strerror(errno));
    }
    const long cpus = sysconf(_SC_NPROCESSORS_ONLN);
    if (cpus < 1) throw std::runtime_error("cannot count the CPUs");
    std::vector<ThreadResult> results(static_cast<std::size_t>(cpus));
    const auto wakeups = static_cast<std::size_t>(o.duration * 1e6 / o.interval_us) + 1;
    for (std::size_t i = 0; i < results.size(); ++i) {
      results[i].cpu = static_cast<int>(i);
      results[i].lateness.prepare();
      results[i].stalls.reserve(std::min<std::size_t>(wakeups, 100'000));
    }
    const TimeNs end = monotonic_ns() + static_cast<TimeNs>(o.duration * 1e9);
    std::atomic<bool> failed{false};
    std::vector<std::string> errors(results.size());
    std::vector<std::thread> threads;
    for (std::size_t i = 0; i < results.size(); ++i) {
      threads.emplace_back([&, i] {
        try {
          measure(results[i], o, end, failed);
        } catch (const std::exception& e) {
          errors[i] = e.what();
          failed.store(true);
        }
      });
    }
    for (auto& t : threads) t.join();
    for (const auto& e : errors) {
      if (!e.empty()) throw std::runtime_error(e);
    }
    if (o.priority > 0 && results[0].scheduler.rfind("SCHED_FIFO", 0) != 0) {
      std::fprintf(stderr, "bench_timer_floor: SCHED_FIFO %d not permitted here: measured on the normal scheduler\n",
                   o.priority);
    }

    std::string threads_json, stalls_json;
    for (const auto& r : results) {
      threads_json += fmt::format(
          "{}{{\"cpu\": {}, \"scheduler\": \"{}\", \"wakeups\": {}, \"p99_us\": {:.1f}, \"max_us\": {:.1f}}}",
          threads_json.empty() ? "" : ", ", r.cpu, r.scheduler, r.lateness.count(),
          static_cast<double>(r.lateness.p99()) / 1e3, static_cast<double>(r.lateness.max()) / 1e3);
      for (const auto& s : r.stalls) {
        stalls_json += fmt::format("{}[{}, {}, {}]", stalls_json.empty() ? "" : ", ", r.cpu, s.deadline, s.lateness);
      }
    }
    fmt::print("{{\"interval_us\": {}, \"threshold_us\": {}, \"threads\": [{}], \"stalls\": [{}]}}\n", o.interval_us,
               o.threshold_us, threads_json, stalls_json);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_timer_floor: %s\n", e.what());
    return 1;
  }
}
