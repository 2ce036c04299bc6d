#pragma once
// Every period and delay of a run in whole nanoseconds, derived once from the scenario
// (which speaks in Hz and seconds) and handed to every component that needs one.
#include "core/base/time.hpp"
#include "core/config/scenario.hpp"

namespace ddmr::core {

struct RunTiming {
  TimeNs inner = 0;         // robot layers 1+2 (rates.inner)
  TimeNs sensor = 0;        // heading samples (rates.sensor)
  TimeNs outer = 0;         // operator ticks (rates.operator)
  TimeNs record = 0;        // rows of the records (rates.record)
  TimeNs end = 0;           // the run's duration
  TimeNs tau_up = 0;        // hold of the uplink
  TimeNs tau_down = 0;      // hold of the downlink
  TimeNs tau = 0;           // hold of the loop-back: tau_up + tau_down
  TimeNs release_lead = 0;  // real time: the netem releases this long before stamp + hold
  TimeNs start_delay = 0;   // real time: from the robot's announcement to t = 0
  TimeNs discovery_timeout = 0;  // how long a process waits for its peers or a marker
  TimeNs reengage_time = 0;  // the safe mode's bumpless transfer time constant
};

// Throws ConfigError naming the field when a period or delay is not a whole number of ns.
RunTiming resolve_timing(const Scenario& scenario);

}  // namespace ddmr::core
