#pragma once
// What the three processes share outside the control core: their command line, the
// scenario as overridden by it, clean SIGINT/SIGTERM shutdown and the error phases
// (configuration errors exit 2 with one line; anything else exits 1 with one line).
#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "app/realtime.hpp"
#include "core/config/scenario.hpp"

namespace CLI {
class App;
}

namespace ddmr::app {

struct NodeOptions {
  std::string scenario_path;
  std::vector<std::string> overrides;  // KEY=VALUE
  std::optional<double> duration;      // [s]
  std::optional<int> domain_id;
  std::optional<std::string> clock;    // realtime | lockstep
  std::optional<std::string> output;
  std::optional<std::uint32_t> robot_id;
  std::string dds_profiles;            // empty: DDMR_DDS_PROFILES or the default
  std::string dds_participant;         // participant profile; empty: DDMR_DDS_PARTICIPANT or by clock
  std::string security_dir;            // DDS-Security credentials folder; empty: DDMR_SECURITY or none
  std::string security_level;          // auth | sign | encrypt; empty: DDMR_SECURITY_LEVEL or encrypt
  bool quiet = false;
  RealtimeOptions realtime;            // --rt-priority, --cpu, --spin-us, --no-mlock
};

// Registers the options every node has on `app` (--scenario, --set, --duration,
// --domain, --clock, --robot-id, --output, --dds-profiles, --dds-participant, --security,
// --security-level, --quiet, and the real-time ones of add_realtime_options).
void add_node_options(CLI::App& app, NodeOptions& options);

// Each --set KEY=VALUE, in order (ConfigError "--set" for an item without '=', the
// scenario's own error for a bad key or value).
void apply_set_options(core::Scenario& scenario, const std::vector<std::string>& key_values);

// The scenario file with the command line applied and validated (ConfigError on bad input).
core::Scenario resolve_scenario(const NodeOptions& options);

// A netem's robots: the --scenario one, then one per file of `more` (--serve), each with
// the same command-line overrides. They must share the clock; their robot ids and
// output folders must differ (ConfigError otherwise).
std::vector<core::Scenario> resolve_scenarios(const NodeOptions& options, const std::vector<std::string>& more);

// How long a node waits for its peers, or for the next lockstep marker, before it gives up.
std::chrono::nanoseconds discovery_timeout(const core::Scenario& scenario);

// Installs SIGINT/SIGTERM handlers; stop_requested() turns true on either.
void install_stop_handlers();
bool stop_requested();
const std::atomic<bool>& stop_flag();

// Calls `wake` once a stop is requested, from a thread of its own (a signal handler may
// not take the locks a wake-up needs). Declare it after what `wake` touches, so that it
// is joined before that is destroyed.
class StopWatch {
 public:
  explicit StopWatch(std::function<void()> wake);
  ~StopWatch();
  StopWatch(const StopWatch&) = delete;
  StopWatch& operator=(const StopWatch&) = delete;

 private:
  std::atomic<bool> done_{false};
  std::thread thread_;
};

// Parses the command line into `app`. Returns nullopt when it parsed; else the exit code:
// 0 after printing --help, 2 after printing a bad command line as one line "NAME: what"
// (without CLI11's "Run with --help for more information.": every error of ours is one line).
std::optional<int> parse_command_line(CLI::App& app, int argc, char** argv, const char* name);

// Runs a node's main body with the error phases: returns its exit code.
// `name` prefixes every message ("robot: configuration error: links.tau_up: ...").
int run_node(const char* name, int argc, char** argv, const std::string& description,
             const std::function<void(CLI::App&)>& add_options, const std::function<int()>& body);

}  // namespace ddmr::app
