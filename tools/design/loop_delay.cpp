#include "loop_delay.hpp"

#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "core/base/config_error.hpp"
#include "core/design/synthesis.hpp"

namespace ddmr::design_tool {

LoopDelay loop_delay_quantile(const std::string& path, double q) {
  const std::string field = "--netem-samples";
  std::ifstream in(path);
  if (!in) throw core::ConfigError(field, "cannot read " + path);
  std::string line;
  if (!std::getline(in, line)) throw core::ConfigError(field, path + " is empty");
  if (!line.empty() && line.back() == '\r') line.pop_back();
  if (line != "time,link,fate,network_delay") {
    throw core::ConfigError(field, path + " line 1: expected the header 'time,link,fate,network_delay' (got '" +
                                       line.substr(0, 60) + "')");
  }
  std::vector<double> up, down;
  long number = 1;
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    double v[4];
    std::istringstream row(line);
    std::string cell;
    int n = 0;
    bool ok = true;
    while (ok && std::getline(row, cell, ',')) {
      std::size_t used = 0;
      try {
        if (n < 4) v[n] = std::stod(cell, &used);
      } catch (const std::exception&) {
        ok = false;
      }
      ok = ok && n < 4 && used == cell.size() && std::isfinite(v[n]);
      ++n;
    }
    if (!ok || n != 4) {
      throw core::ConfigError(field, path + " line " + std::to_string(number) +
                                         ": expected four finite numbers time,link,fate,network_delay (got '" +
                                         line.substr(0, 60) + "')");
    }
    if (v[1] != 0.0 && v[1] != 1.0 && v[1] != 2.0) {
      throw core::ConfigError(field, path + " line " + std::to_string(number) + ": link must be 0, 1 or 2");
    }
    if (v[2] != 0.0) continue;  // lost, late or a duplicate offer: not a delivered delay
    if (v[3] < 0.0) {
      throw core::ConfigError(field, path + " line " + std::to_string(number) + ": a negative network_delay");
    }
    if (v[1] == 0.0) up.push_back(v[3]);
    if (v[1] == 2.0) down.push_back(v[3]);
  }
  if (up.empty() || down.empty()) {
    throw core::ConfigError(field, path + ": no delivered " + std::string(up.empty() ? "uplink (link 0)" : "downlink (link 2)") +
                                       " samples (fate 0): the loop delay needs both links");
  }
  LoopDelay d;
  d.uplink_samples = static_cast<long>(up.size());
  d.downlink_samples = static_cast<long>(down.size());
  d.uplink = core::delay_quantile(std::move(up), q);
  d.downlink = core::delay_quantile(std::move(down), q);
  return d;
}

}  // namespace ddmr::design_tool
