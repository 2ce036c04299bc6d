#include "core/config/run_timing.hpp"

namespace ddmr::core {

RunTiming resolve_timing(const Scenario& s) {
  RunTiming t;
  t.inner = period_from_rate(s.rates.inner, "rates.inner");
  t.sensor = period_from_rate(s.rates.sensor, "rates.sensor");
  t.outer = period_from_rate(s.rates.outer, "rates.operator");
  t.record = period_from_rate(s.rates.record, "rates.record");
  t.end = seconds_to_ns(s.duration, "duration");
  t.tau_up = seconds_to_ns(s.links.tau_up, "links.tau_up");
  t.tau_down = seconds_to_ns(s.links.tau_down, "links.tau_down");
  t.tau = seconds_to_ns(s.links.total(), "links.tau_up");
  t.release_lead = seconds_to_ns(s.run.release_lead, "run.release_lead");
  t.start_delay = seconds_to_ns(s.run.start_delay, "run.start_delay");
  t.discovery_timeout = seconds_to_ns(s.run.discovery_timeout, "run.discovery_timeout");
  t.reengage_time = seconds_to_ns(s.safety.reengage_time, "safety.reengage_time");
  return t;
}

}  // namespace ddmr::core
