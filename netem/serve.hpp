#pragma once
// The netem's clock: it serves every robot's core in lockstep (on the sources' markers)
// or in real time (each robot on its own epoch; it sleeps until the earliest release).
#include <chrono>
#include <map>
#include <memory>

#include "app/realtime.hpp"
#include "netem_io.hpp"

namespace ddmr::netem {

using Robots = std::map<std::uint32_t, std::unique_ptr<Served>>;

// Every robot's robot and operator matched its endpoints, with one deadline for all;
// throws naming the robots whose peers are missing.
void wait_for_peers(Robots& robots, std::chrono::nanoseconds timeout, bool lockstep);
// Until every robot's sources sent their final promise; throws naming what is missing
// when nothing came within `stall`.
void serve_lockstep(Robots& robots, dds::Inbox& inbox, std::chrono::nanoseconds stall);
// Until every robot is served to its run's end; throws when a robot announced no run
// within `stall`. On the calling thread raised above the process's other threads
// (app::raise_loop_thread); each release is slept to realtime.spin() before it, then spun to.
void serve_realtime(Robots& robots, dds::Inbox& inbox, std::chrono::nanoseconds stall,
                    const app::RealtimeOptions& realtime);

}  // namespace ddmr::netem
