#pragma once
// The loop delay a recorded network asks for: from a netem_samples.csv (time, link, fate,
// network_delay; link 0 uplink, 1 loopback, 2 downlink; fate 0 delivered), the q-quantile
// of the delivered uplink delays plus that of the delivered downlink delays.
#include <string>

namespace ddmr::design_tool {

struct LoopDelay {
  double uplink = 0.0, downlink = 0.0;  // [s] the per-link quantiles
  long uplink_samples = 0, downlink_samples = 0;  // delivered rows used
  double total() const { return uplink + downlink; }
};

// Throws core::ConfigError("--netem-samples", ...) naming the file (and line) for a
// missing or unreadable file, a wrong header, a row that is not four finite numbers, or a
// link without delivered samples.
LoopDelay loop_delay_quantile(const std::string& path, double q);

}  // namespace ddmr::design_tool
