#pragma once
// Design synthesis: the (chi1, chi2, chi3, k2) that make a disturbance die out fastest at
// a required delay tau_req, within the design's rules, a delay margin and optional caps.
//
// Model matching makes the command response H_m whatever the design, so the design only
// decides the delay tolerance (tau_max), the decay of a disturbance (the rightmost root of
// p_a(s, e^{-s tau})), the gains and so the voltages a disturbance costs.
//
// The objective uses the factorisation p_a = (s + chi1) q(s), q = s^2 + chi2 s + chi3 e^{-s tau}:
// the decay at tau is min(chi1, decay of q), and tau_max depends on (chi2, chi3) alone.
// Every design returned is checked on the whole p_a by analyse_stability.
#include <array>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/design/design.hpp"

namespace ddmr::core {

// One searched parameter: its interval and its coarse grid.
struct SearchRange {
  double lo = 0.0, hi = 0.0;
  bool log_spaced = false;  // grid and refinement steps in log(value); needs lo > 0
  int points = 2;           // coarse grid points (>= 2; 1 when lo == hi)

  // Throws ConfigError(name, rule).
  void validate(const std::string& name) const;
  std::vector<double> grid() const;  // ascending, lo and hi included
};

// The searched region. Defaults bracket the paper's design (chi1 1.43, chi2 217, chi3 676,
// k2 0.1) by one to two decades each way; docs/design-synthesis.md gives the reasons.
struct SearchRegion {
  SearchRange chi1{0.1, 30.0, true, 13};      // [1/s]
  SearchRange chi2{10.0, 1000.0, true, 21};   // [1/s]
  SearchRange chi3{10.0, 100000.0, true, 25}; // [1/s^2]
  SearchRange k2{0.0, 1.0, false, 11};        // [s]
  // k2 does not enter p_a (it moves k1, eta0 and the layer-2 gains only): among designs
  // of equal decay the one with k2 nearest this value wins, so a free k2 stays the paper's.
  double k2_anchor = 0.1;  // [s]

  void validate() const;
};

// The derived gains a cap may limit (absolute values).
enum class GainName { kK1, kK2, kLambda02, kLambda12, kRho0, kRho1, kKappa };
inline constexpr std::array<GainName, 7> kAllGains = {GainName::kK1,       GainName::kK2,  GainName::kLambda02,
                                                      GainName::kLambda12, GainName::kRho0, GainName::kRho1,
                                                      GainName::kKappa};
const char* to_string(GainName g);  // "k1", "lambda02", ...
// Throws ConfigError(field, ...) listing the valid names.
GainName parse_gain_name(const std::string& name, const std::string& field);
double gain_value(const DesignGains& g, GainName name);

struct SynthesisRequirement {
  double tau = 0.3;     // [s] tau_req, the loop delay the design must serve
  double margin = 0.1;  // [-] tau_max >= tau (1 + margin)
  std::vector<std::pair<GainName, double>> max_gain;  // |gain| <= cap
  std::optional<double> max_voltage;                  // [V] peak |V| of the scenario's run

  void validate() const;  // ConfigError naming the option
};

struct SynthesisOptions {
  int refine_starts = 4;               // best grid cells refined (distinct (chi2, chi3))
  bool refine = true;                  // false: the coarse grid alone
  double refine_min_step = 1e-6;       // stop when every step is below this fraction of its axis
  int max_evaluations = 20000;         // refinement evaluations (each a root search)
  int voltage_budget = 30;             // at most this many simulations
};

// The peak voltage of a candidate (the tool runs the scenario's simulation with it).
using PeakVoltageFn = std::function<double(const DesignParams&)>;

struct Candidate {
  DesignParams design;
  double decay = 0.0;    // [1/s] -Re(rightmost root of p_a) at tau_req
  double tau_max = 0.0;  // [s] closed form
  std::optional<double> peak_voltage;  // [V] when simulated
};

struct SynthesisResult {
  bool found = false;
  Candidate best;                  // when found
  StabilityReport stability;       // of best at tau_req, on the whole p_a (analyse_stability)
  Candidate best_of_grid;          // the coarse grid's best (when any grid point is feasible)
  std::string binding;             // when not found: one line naming the binding constraint
  long grid_points = 0;            // coarse grid size
  long grid_feasible = 0;          // points meeting every constraint but the voltage
  long evaluations = 0;            // root searches (grid and refinement)
  long root_failures = 0;          // points left out: the root finder could not certify q
  int simulations = 0;             // peak-voltage runs
};

// Deterministic: the same inputs give the same result, bit for bit.
SynthesisResult synthesise(const SearchRegion& region, const SynthesisRequirement& req,
                           const SynthesisOptions& options = {}, const PeakVoltageFn& peak_voltage = {});

// -Re of the rightmost root of q(s) = s^2 + chi2 s + chi3 e^{-s tau} [1/s].
double quadratic_factor_decay(double chi2, double chi3, double tau);

// The bound on the quadratic factor's decay. For a given chi2 the fastest q has a double
// real root at -x* (chi3 tunes it), x* = ((tau chi2 + 2) - sqrt(tau^2 chi2^2 + 4)) / (2 tau),
// which stays below 1/tau and tends to it as chi2 grows (the derivation is in synthesis.cpp).
double double_root_decay(double chi2, double tau);  // x* [1/s]
double double_root_chi3(double chi2, double tau);   // the chi3 giving it [1/s^2]

// The loop delay a netem_samples.csv asks for: per link the q-quantile (nearest rank,
// the smallest delay at least a fraction q of the delivered samples do not exceed).
// Throws std::invalid_argument when `delays` is empty or q is outside (0, 1).
double delay_quantile(std::vector<double> delays, double q);

// The design as a scenario's `design:` section (17 significant digits: it loads back equal).
std::string design_yaml_section(const DesignParams& d);

}  // namespace ddmr::core
