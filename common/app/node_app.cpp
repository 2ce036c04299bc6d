#include <fmt/format.h>
#include "app/node_app.hpp"

#include <sys/prctl.h>

#include <csignal>
#include <set>
#include <cstdio>

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "core/config/run_timing.hpp"
#include "core/config/scenario_yaml.hpp"
#include "core/base/config_error.hpp"

namespace ddmr::app {

namespace {
std::atomic<bool> g_stop{false};
extern "C" void on_stop_signal(int) { g_stop.store(true); }
}  // namespace

std::vector<core::Scenario> resolve_scenarios(const NodeOptions& options, const std::vector<std::string>& more) {
  std::vector<core::Scenario> out{resolve_scenario(options)};
  if (!more.empty() && options.robot_id) {
    throw core::ConfigError("--robot-id", "cannot be combined with --serve: each scenario names its robot_id");
  }
  if (!more.empty() && options.output) {
    throw core::ConfigError("--output", "cannot be combined with --serve: each scenario names its output folder");
  }
  std::set<std::uint32_t> ids{out.front().run.robot_id};
  std::set<std::string> outputs{out.front().output};
  for (const std::string& path : more) {
    NodeOptions o = options;
    o.scenario_path = path;
    core::Scenario s = resolve_scenario(o);
    if (s.run.clock != out.front().run.clock) {
      throw core::ConfigError("run.clock", path + " runs on another clock than " + options.scenario_path);
    }
    if (!ids.insert(s.run.robot_id).second) {
      throw core::ConfigError("run.robot_id", path + " serves robot_id " + std::to_string(s.run.robot_id) +
                                                  ", which another scenario of this netem serves already");
    }
    if (!outputs.insert(s.output).second) {
      throw core::ConfigError("output", path + " writes to " + s.output + ", as another scenario of this netem");
    }
    out.push_back(std::move(s));
  }
  return out;
}

std::chrono::nanoseconds discovery_timeout(const core::Scenario& s) {
  return std::chrono::nanoseconds(core::resolve_timing(s).discovery_timeout);
}

void install_stop_handlers() {
  struct sigaction action {};
  action.sa_handler = on_stop_signal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

bool stop_requested() { return g_stop.load(); }
const std::atomic<bool>& stop_flag() { return g_stop; }

StopWatch::StopWatch(std::function<void()> wake)
    : thread_([this, wake = std::move(wake)] {
        // Polling every 20 ms bounds the reaction to a stop and costs nothing measurable.
        while (!done_.load()) {
          if (g_stop.load()) {
            wake();
            return;
          }
          std::this_thread::sleep_for(std::chrono::milliseconds(20));
        }
      }) {}

StopWatch::~StopWatch() {
  done_.store(true);
  thread_.join();
}

void add_node_options(CLI::App& app, NodeOptions& o) {
  app.add_option("--scenario", o.scenario_path, "scenario YAML file (the same for all three processes)")->required();
  app.add_option("--set", o.overrides, "override one value, KEY=VALUE (e.g. links.tau_up=0.45)");
  app.add_option("--duration", o.duration, "run time [s] (simulated in lockstep), overrides the scenario");
  app.add_option("--domain", o.domain_id, "DDS domain id (else DDMR_DOMAIN_ID, else run.domain_id)");  // see dds::resolve_domain_id
  app.add_option("--clock", o.clock, "realtime | lockstep (overrides run.clock)");
  app.add_option("--robot-id", o.robot_id, "robot id keying every topic (overrides run.robot_id)");
  app.add_option("--output", o.output, "output folder (overrides the scenario)");
  app.add_option("--dds-profiles", o.dds_profiles, "Fast DDS XML profiles (else DDMR_DDS_PROFILES, else deploy/dds)");
  app.add_option("--dds-participant", o.dds_participant,
                 "participant profile of the profiles file (else DDMR_DDS_PARTICIPANT, else ddmr_default in lockstep, "
                 "ddmr_udp_loopback in real time)");
  app.add_option("--security", o.security_dir,
                 "DDS-Security: this process's credentials folder (deploy/security/make-credentials.sh; else "
                 "DDMR_SECURITY, else plain DDS)");
  app.add_option("--security-level", o.security_level,
                 "auth | sign | encrypt: what protects the traffic besides authentication and access control (else "
                 "DDMR_SECURITY_LEVEL, else encrypt)");
  app.add_flag("--quiet", o.quiet, "log warnings and errors only");
  add_realtime_options(app, o.realtime);
}

void apply_set_options(core::Scenario& s, const std::vector<std::string>& key_values) {
  std::vector<std::pair<std::string, std::string>> overrides;
  for (const std::string& kv : key_values) {
    const auto eq = kv.find('=');
    if (eq == std::string::npos) throw core::ConfigError("--set", "expected KEY=VALUE (got '" + kv + "')");
    overrides.emplace_back(kv.substr(0, eq), kv.substr(eq + 1));
  }
  core::apply_overrides(s, overrides);
}

core::Scenario resolve_scenario(const NodeOptions& o) {
  core::Scenario s = core::load_scenario(o.scenario_path);
  apply_set_options(s, o.overrides);
  if (o.duration) core::apply_override(s, "duration", std::to_string(*o.duration));
  if (o.clock) core::apply_override(s, "run.clock", *o.clock);
  if (o.robot_id) core::apply_override(s, "run.robot_id", std::to_string(*o.robot_id));
  if (o.output) s.output = *o.output;
  s.validate();
  return s;
}

std::optional<int> parse_command_line(CLI::App& app, int argc, char** argv, const char* name) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) {
      app.exit(e);
      return 0;
    }
    fmt::print(stderr, "{}: {}\n", name, e.what());
    return 2;
  }
  return std::nullopt;
}

int run_node(const char* name, int argc, char** argv, const std::string& description,
             const std::function<void(CLI::App&)>& add_options, const std::function<int()>& body) {
  CLI::App app{description};
  add_options(app);
  if (const std::optional<int> done = parse_command_line(app, argc, argv, name)) return *done;
  install_stop_handlers();
  // Linux lets a timed sleep of a normal thread end up to 50 us late (timer slack), to
  // batch wake-ups; a 1 kHz loop with absolute deadlines wants them on time. 1 us.
  prctl(PR_SET_TIMERSLACK, 1000UL, 0UL, 0UL, 0UL);
  try {
    return body();
  } catch (const core::ConfigError& e) {
    fmt::print(stderr, "{}: configuration error: {}\n", name, e.what());
    return 2;
  } catch (const std::exception& e) {
    if (stop_requested()) {  // a wait cut short by SIGINT/SIGTERM: a clean stop, not a fault
      fmt::print(stderr, "{}: stopped on request\n", name);
      return 130;
    }
    fmt::print(stderr, "{}: error: {}\n", name, e.what());
    return 1;
  }
}

}  // namespace ddmr::app
