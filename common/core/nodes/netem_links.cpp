#include "core/nodes/netem_links.hpp"

#include "core/config/run_timing.hpp"

#include <algorithm>
#include <cstdio>

#include "core/base/config_error.hpp"

namespace ddmr::core {

namespace {
// Independent streams per link from one scenario seed (SplitMix64 mixing).
std::uint64_t link_seed(std::uint64_t seed, std::uint64_t link) {
  std::uint64_t x = seed + 0x9E3779B97F4A7C15ull * (link + 1);
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// `earlier`: how long before the scenario's lead this link goes out (kLinkStagger's share).
LinkParams link_params(const Scenario& s, const ImpairmentParams& impairment, TimeNs hold, std::uint64_t index,
                       TimeNs earlier) {
  LinkParams p;
  p.hold = hold;
  // A lead longer than the hold would release before the sample exists.
  p.release_lead = std::min(resolve_timing(s).release_lead + earlier, hold);
  p.impairment = impairment;
  p.seed = link_seed(s.links.seed, index);
  return p;
}

TimeNs stagger(const Scenario& s) { return s.run.clock == ClockMode::kRealTime ? kLinkStagger : 0; }

template <typename Payload>
PlayoutBuffer<Payload> make_buffer(const LinkParams& p, const char* name) {
  try {
    return PlayoutBuffer<Payload>(p);
  } catch (const ConfigError& e) {
    // LinkParams names "impairment.<field>"; the scenario calls it links.<link>.<field>.
    std::string field = e.field();
    const std::string prefix = "impairment.";
    if (field.compare(0, prefix.size(), prefix) == 0) field = field.substr(prefix.size());
    throw ConfigError(std::string("links.") + name + "." + field, e.rule());
  }
}
}  // namespace

NetemLinks::NetemLinks(const Scenario& s)
    : NetemLinks(s, resolve_timing(s)) {}

NetemLinks::NetemLinks(const Scenario& s, const RunTiming& timing)
    : uplink_hold_(timing.tau_up),
      loopback_hold_(timing.tau),
      downlink_hold_(timing.tau_down),
      uplink_(make_buffer<HeadingSample>(link_params(s, s.links.uplink, uplink_hold_, 0, 2 * stagger(s)), "uplink")),
      loopback_(
          make_buffer<HeadingSample>(link_params(s, s.links.loopback, loopback_hold_, 1, stagger(s)), "loopback")),
      downlink_(make_buffer<CommandMessage>(link_params(s, s.links.downlink, downlink_hold_, 2, 0), "downlink")) {}

std::string NetemLinks::describe(const ImpairmentParams& p, TimeNs hold) {
  char buffer[256];
  std::string out;
  std::snprintf(buffer, sizeof buffer, "hold %.6g s; delay %.6g s", to_seconds(hold), p.delay);
  out = buffer;
  if (p.jitter > 0.0) {
    std::snprintf(buffer, sizeof buffer, " jitter %.6g s %s (correlation %.3g)", p.jitter, to_string(p.distribution),
                  p.delay_correlation);
    out += buffer;
  }
  if (p.loss_model != LossModel::kNone) {
    out += std::string("; loss ") + to_string(p.loss_model);
    if (p.loss_model == LossModel::kBernoulli) {
      std::snprintf(buffer, sizeof buffer, " %.4g %%", 100.0 * p.loss);
      out += buffer;
    }
  }
  if (p.duplicate > 0.0) {
    std::snprintf(buffer, sizeof buffer, "; duplicate %.4g %%", 100.0 * p.duplicate);
    out += buffer;
  }
  if (p.reorder > 0.0) {
    std::snprintf(buffer, sizeof buffer, "; reorder %.4g %%", 100.0 * p.reorder);
    out += buffer;
  }
  for (const LinkEpisode& e : p.episodes) {
    if (e.kind == LinkEpisode::Kind::kOutage) {
      std::snprintf(buffer, sizeof buffer, "; outage %.6g-%.6g s", e.start, e.start + e.duration);
    } else {
      std::snprintf(buffer, sizeof buffer, "; +%.6g s delay %.6g-%.6g s", e.extra_delay, e.start,
                    e.start + e.duration);
    }
    out += buffer;
  }
  return out;
}

std::optional<TimeNs> NetemLinks::next_release() const {
  std::optional<TimeNs> earliest;
  for (const std::optional<TimeNs>& next : {uplink_.next_release(), loopback_.next_release(), downlink_.next_release()}) {
    if (next && (!earliest || *next < *earliest)) earliest = next;
  }
  return earliest;
}

ServeSchedule::ServeSchedule(TimeNs run_end, TimeNs serve_end, TimeNs stats_period)
    : run_end_(run_end), serve_end_(serve_end), stats_period_(stats_period), next_stats_(stats_period) {
  if (stats_period <= 0) throw ConfigError("stats_period", "must be > 0 ns");
  if (serve_end < run_end) throw ConfigError("serve_end", "must be >= run_end");
}

std::optional<TimeNs> ServeSchedule::next_wake(TimeNs t, std::optional<TimeNs> next_release) const {
  if (served(t)) return std::nullopt;
  TimeNs wake = std::min(next_stats_, serve_end_);
  if (next_release) wake = std::min(wake, *next_release);
  return wake;
}

bool ServeSchedule::stats_due(TimeNs t) {
  if (t < next_stats_) return false;
  const bool due = next_stats_ < run_end_;
  while (next_stats_ <= t) next_stats_ += stats_period_;
  return due;
}

}  // namespace ddmr::core
