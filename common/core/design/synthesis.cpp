#include "core/design/synthesis.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>

#include "core/base/config_error.hpp"

namespace ddmr::core {

namespace {

std::string number(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

}  // namespace

void SearchRange::validate(const std::string& name) const {
  require(std::isfinite(lo) && std::isfinite(hi) && lo <= hi, name, "must be an interval LO:HI with LO <= HI",
          number(lo) + ":" + number(hi));
  require(!log_spaced || lo > 0.0, name, "a log-spaced range must have LO > 0", lo);
  require(points >= 1 && points <= 1000, name, "must have 1 to 1000 grid points", points);
  require(points >= 2 || lo == hi, name, "needs at least 2 grid points unless LO == HI", points);
}

std::vector<double> SearchRange::grid() const {
  if (points == 1 || lo == hi) return {lo};
  std::vector<double> g(static_cast<std::size_t>(points));
  for (int i = 0; i < points; ++i) {
    const double f = static_cast<double>(i) / (points - 1);
    g[static_cast<std::size_t>(i)] =
        log_spaced ? std::exp(std::log(lo) + f * (std::log(hi) - std::log(lo))) : lo + f * (hi - lo);
  }
  g.back() = hi;  // exactly, whatever the rounding
  return g;
}

void SearchRegion::validate() const {
  chi1.validate("chi1");
  chi2.validate("chi2");
  chi3.validate("chi3");
  k2.validate("k2");
  require(chi1.lo > 0.0 && chi2.lo > 0.0 && chi3.lo > 0.0, "chi", "chi1, chi2 and chi3 must be searched above 0",
          std::min({chi1.lo, chi2.lo, chi3.lo}));
  require(std::isfinite(k2_anchor), "k2_anchor", "must be finite", k2_anchor);
}

const char* to_string(GainName g) {
  switch (g) {
    case GainName::kK1: return "k1";
    case GainName::kK2: return "k2";
    case GainName::kLambda02: return "lambda02";
    case GainName::kLambda12: return "lambda12";
    case GainName::kRho0: return "rho0";
    case GainName::kRho1: return "rho1";
    case GainName::kKappa: return "kappa";
  }
  return "?";
}

GainName parse_gain_name(const std::string& name, const std::string& field) {
  std::string valid;
  for (GainName g : kAllGains) {
    if (name == to_string(g)) return g;
    valid += valid.empty() ? "" : ", ";
    valid += to_string(g);
  }
  throw ConfigError(field, "unknown gain '" + name + "' (valid: " + valid + ")");
}

double gain_value(const DesignGains& g, GainName name) {
  switch (name) {
    case GainName::kK1: return g.k1;
    case GainName::kK2: return g.k2;
    case GainName::kLambda02: return g.layer2.lambda02;
    case GainName::kLambda12: return g.layer2.lambda12;
    case GainName::kRho0: return g.layer2.rho0;
    case GainName::kRho1: return g.layer2.rho1;
    case GainName::kKappa: return g.layer2.kappa;
  }
  return std::numeric_limits<double>::quiet_NaN();
}

void SynthesisRequirement::validate() const {
  require(std::isfinite(tau) && tau > 0.0, "tau", "the required delay must be a finite number > 0 s", tau);
  require(std::isfinite(margin) && margin >= 0.0, "margin", "must be a finite number >= 0", margin);
  for (const auto& [g, cap] : max_gain) {
    require(std::isfinite(cap) && cap > 0.0, std::string("max-gain ") + to_string(g), "must be a finite cap > 0",
            cap);
  }
  if (max_voltage) {
    require(std::isfinite(*max_voltage) && *max_voltage > 0.0, "max-voltage", "must be a finite voltage > 0 V",
            *max_voltage);
  }
}

double quadratic_factor_decay(double chi2, double chi3, double tau) {
  const QuasiPolynomial q(Polynomial({0.0, chi2, 1.0}), Polynomial({chi3}), tau);
  return -q.rightmost_root().real();
}

// Why no design decays faster than 1/tau_req. A real root s = -x of q satisfies
// chi3 e^{x tau} = x (chi2 - x): the exponential must touch the parabola. Raising chi3 pushes
// the slower real root left until the two real roots merge (tangency, q = q' = 0) and leave
// the axis as a pair whose real part moves right again, so the fastest q for a given chi2 has
// the double root: with q' = 0, tau x (chi2 - x) = chi2 - 2 x, whose smaller solution is
// x* below. x* < 1/tau for every chi2 since sqrt(tau^2 chi2^2 + 4) > tau chi2, and x* -> 1/tau
// as chi2 -> infinity: then q / chi2 -> s + (chi3/chi2) e^{-s tau}, the first-order delayed
// loop, whose rightmost root W0(-a tau)/tau (Lambert W, a = chi3/chi2) has a real part
// >= -1/tau, with equality only at a tau = 1/e. The delay, not a gain, sets the limit:
// tests/unit/test_synthesis.cpp checks it on the root finder.
double double_root_decay(double chi2, double tau) {
  const double b = tau * chi2 + 2.0;
  // (b - sqrt(b^2 - 4 tau chi2)) / (2 tau), written without the cancellation for large chi2.
  return 2.0 * chi2 / (b + std::sqrt(tau * tau * chi2 * chi2 + 4.0));
}

double double_root_chi3(double chi2, double tau) {
  const double x = double_root_decay(chi2, tau);
  return x * (chi2 - x) * std::exp(-x * tau);
}

double delay_quantile(std::vector<double> delays, double q) {
  if (delays.empty()) throw std::invalid_argument("no delivered samples");
  if (!(q > 0.0 && q < 1.0)) throw std::invalid_argument("the quantile must lie in (0, 1)");
  std::sort(delays.begin(), delays.end());
  const auto n = static_cast<double>(delays.size());
  const auto rank = static_cast<std::size_t>(std::ceil(q * n));  // 1-based nearest rank
  return delays[std::clamp<std::size_t>(rank, 1, delays.size()) - 1];
}

std::string design_yaml_section(const DesignParams& d) {
  std::ostringstream s;
  s.precision(17);
  s << "design:                             # synthesised by ddmr-design\n"
    << "  chi1: " << d.chi1 << "  # [1/s]\n"
    << "  chi2: " << d.chi2 << "  # [1/s]\n"
    << "  chi3: " << d.chi3 << "  # [1/s^2]\n"
    << "  k2: " << d.k2 << "  # [s]\n";
  return s.str();
}

namespace {

// Why a candidate is refused, in the order the constraints are checked.
enum class Verdict { kFeasible, kRules, kMargin, kGainCap, kRootFailure };

struct Point {
  DesignParams d;
  double decay = -std::numeric_limits<double>::infinity();  // only when feasible
  double tau_max = 0.0;
  Verdict verdict = Verdict::kRules;
};

class Search {
 public:
  Search(const SearchRegion& region, const SynthesisRequirement& req, const SynthesisOptions& options,
         const PeakVoltageFn& peak_voltage)
      : region_(region), req_(req), options_(options), peak_voltage_(peak_voltage) {}

  SynthesisResult run();

 private:
  // "a is better than b": the faster decay; at equal decay (the plateau chi1 > decay of q,
  // and a free k2) the larger chi1, then k2 nearest the anchor, then the smaller chi2 and
  // chi3 (a total order: deterministic). The larger chi1 keeps the factor (s + chi1) out of
  // the way while (chi2, chi3) climb the ridge of q's double root (with chi1 on the edge
  // chi1 = decay of q, every improvement would need three axes to move at once);
  // lower_chi1 then brings chi1 down to what the decay needs.
  bool better(const Point& a, const Point& b) const {
    const double tol = 1e-9 * std::max(1.0, std::abs(b.decay));
    if (a.decay > b.decay + tol) return true;
    if (a.decay < b.decay - tol) return false;
    if (a.d.chi1 != b.d.chi1) return a.d.chi1 > b.d.chi1;
    const double ka = std::abs(a.d.k2 - region_.k2_anchor), kb = std::abs(b.d.k2 - region_.k2_anchor);
    if (ka != kb) return ka < kb;
    if (a.d.chi2 != b.d.chi2) return a.d.chi2 < b.d.chi2;
    return a.d.chi3 < b.d.chi3;
  }

  // The cheap constraints (rules, margin, caps) and, when they hold, the decay. `q_decay`
  // caches the quadratic factor's decay, which the grid shares across chi1 and k2.
  Point evaluate(const DesignParams& d, std::optional<double>& q_decay) {
    Point p;
    p.d = d;
    try {
      d.validate();
    } catch (const ConfigError&) {
      return p;  // kRules
    }
    p.tau_max = tau_max(d);
    largest_tau_max_ = std::max(largest_tau_max_, p.tau_max);
    if (!(p.tau_max >= req_.tau * (1.0 + req_.margin))) {
      p.verdict = Verdict::kMargin;
      return p;
    }
    const DesignGains g = derive_gains(d);
    bool capped = false;
    for (std::size_t i = 0; i < req_.max_gain.size(); ++i) {
      const double v = std::abs(gain_value(g, req_.max_gain[i].first));
      smallest_gain_[i] = std::min(smallest_gain_[i], v);
      if (!(v <= req_.max_gain[i].second)) {
        ++refused_by_cap_[i];
        capped = true;
      }
    }
    if (capped) {
      p.verdict = Verdict::kGainCap;
      return p;
    }
    if (!q_decay) {
      ++evaluations_;
      try {
        q_decay = quadratic_factor_decay(d.chi2, d.chi3, req_.tau);
      } catch (const std::runtime_error&) {
        // The root finder could not certify this q (near-multiple roots): the point is
        // left out and counted (SynthesisResult::root_failures), never guessed.
        ++root_failures_;
        p.verdict = Verdict::kRootFailure;
        return p;
      }
    }
    p.decay = std::min(d.chi1, *q_decay);
    p.verdict = Verdict::kFeasible;
    return p;
  }

  Point evaluate(const DesignParams& d) {
    std::optional<double> q_decay;
    return evaluate(d, q_decay);
  }

  // The voltage cap, by simulation: at most voltage_budget runs, each design once.
  bool voltage_ok(const DesignParams& d, std::optional<double>& peak) {
    if (!req_.max_voltage) return true;
    for (const auto& [done, v] : simulated_) {
      if (done.chi1 == d.chi1 && done.chi2 == d.chi2 && done.chi3 == d.chi3 && done.k2 == d.k2) {
        peak = v;
        return v <= *req_.max_voltage;
      }
    }
    if (simulations_ >= options_.voltage_budget) return false;
    ++simulations_;
    const double v = peak_voltage_(d);
    simulated_.emplace_back(d, v);
    smallest_peak_ = std::min(smallest_peak_, v);
    peak = v;
    return v <= *req_.max_voltage;
  }

  Point refine(Point start, bool with_voltage);

  // The smallest chi1 that keeps the decay: 1.001 times the decay of q, else the next factor, the
  // first that is in the region, meets the constraints and whose p_a the root finder
  // certifies (-chi1 next to a near-double root of q is three roots in a cluster). The
  // fastest design needs no faster first-order factor; a smaller chi1 lowers lambda02,
  // lambda12 and k1.
  Point lower_chi1(const Point& p, bool with_voltage) {
    std::optional<double> q_decay;
    evaluate(p.d, q_decay);
    if (!q_decay) return p;
    for (double above : {1.001, 1.01, 1.05, 1.1, 1.25, 1.5, 2.0, 3.0, 5.0, 10.0}) {
      DesignParams d = p.d;
      d.chi1 = std::max(region_.chi1.lo, above * *q_decay);
      if (!(d.chi1 < p.d.chi1)) return p;
      const Point lower = evaluate(d, q_decay);
      std::optional<double> peak;
      if (lower.verdict != Verdict::kFeasible || lower.decay < p.decay - 1e-9 * std::max(1.0, p.decay)) continue;
      try {
        analyse_stability(lower.d, req_.tau);
      } catch (const std::runtime_error&) {
        continue;
      }
      if (with_voltage && !voltage_ok(lower.d, peak)) continue;
      return lower;
    }
    return p;
  }
  std::string binding_line(long rules, long margin, long capped) const;

  const SearchRegion& region_;
  const SynthesisRequirement& req_;
  const SynthesisOptions& options_;
  const PeakVoltageFn& peak_voltage_;
  long evaluations_ = 0;
  long root_failures_ = 0;
  int simulations_ = 0;
  double largest_tau_max_ = 0.0;
  double smallest_peak_ = std::numeric_limits<double>::infinity();
  std::vector<long> refused_by_cap_;   // per req_.max_gain entry
  std::vector<double> smallest_gain_;  // per cap: smallest |gain| among points meeting rules and margin
  std::vector<std::pair<DesignParams, double>> simulated_;
};

// Pattern search in (log chi1, log chi2, log chi3, k2), the grid's coordinates: the first
// improving move along an axis, else along a diagonal of two axes, is taken; with none,
// every step halves. Steps
// start at the grid spacing, so it refines within the cell the grid found.
Point Search::refine(Point start, bool with_voltage) {
  const SearchRange* axes[4] = {&region_.chi1, &region_.chi2, &region_.chi3, &region_.k2};
  auto to_u = [&](int i, double v) { return axes[i]->log_spaced ? std::log(v) : v; };
  auto from_u = [&](int i, double u) { return axes[i]->log_spaced ? std::exp(u) : u; };
  auto field = [](DesignParams& d, int i) -> double& {
    return i == 0 ? d.chi1 : i == 1 ? d.chi2 : i == 2 ? d.chi3 : d.k2;
  };
  double step[4], span[4];
  for (int i = 0; i < 4; ++i) {
    span[i] = to_u(i, axes[i]->hi) - to_u(i, axes[i]->lo);
    step[i] = span[i] / std::max(1, axes[i]->points - 1);
  }
  Point best = start;
  long used = 0;
  // Takes d if it is feasible, better and (when asked) under the voltage cap.
  auto try_move = [&](const DesignParams& d) {
    ++used;
    const Point p = evaluate(d);
    std::optional<double> peak;
    if (p.verdict != Verdict::kFeasible || !better(p, best)) return false;
    if (with_voltage && !voltage_ok(p.d, peak)) return false;
    best = p;
    return true;
  };
  while (used < options_.max_evaluations) {
    bool moved = false;
    for (int i = 0; i < 4 && !moved; ++i) {
      if (span[i] == 0.0 || step[i] < options_.refine_min_step * span[i]) continue;
      for (double dir : {+1.0, -1.0}) {
        DesignParams d = best.d;
        const double u0 = to_u(i, field(d, i));
        const double u = std::clamp(u0 + dir * step[i], to_u(i, axes[i]->lo), to_u(i, axes[i]->hi));
        if (u == u0) continue;
        field(d, i) = from_u(i, u);
        if ((moved = try_move(d))) break;
      }
    }
    // Then the diagonals of each pair of axes: the best designs lie on a ridge (the double
    // root of q, chi3 about chi2 / (e tau)) that moves along one axis alone cannot climb.
    for (int i = 0; i < 4 && !moved; ++i) {
      for (int j = i + 1; j < 4 && !moved; ++j) {
        if (span[i] == 0.0 || span[j] == 0.0) continue;
        if (step[i] < options_.refine_min_step * span[i] && step[j] < options_.refine_min_step * span[j]) continue;
        for (const auto& [si, sj] : {std::pair{1.0, 1.0}, std::pair{-1.0, -1.0}, std::pair{1.0, -1.0},
                                      std::pair{-1.0, 1.0}}) {
          if (used >= options_.max_evaluations) break;
          // Equal steps on both axes: the ridge has slope ~1 in (log chi2, log chi3).
          const double delta = std::min(step[i], step[j]);
          DesignParams d = best.d;
          const double ui = std::clamp(to_u(i, field(d, i)) + si * delta, to_u(i, axes[i]->lo), to_u(i, axes[i]->hi));
          const double uj = std::clamp(to_u(j, field(d, j)) + sj * delta, to_u(j, axes[j]->lo), to_u(j, axes[j]->hi));
          field(d, i) = from_u(i, ui);
          field(d, j) = from_u(j, uj);
          if ((moved = try_move(d))) break;
        }
      }
    }
    if (!moved) {
      bool any = false;
      for (int i = 0; i < 4; ++i) {
        step[i] *= 0.5;
        any = any || (span[i] > 0.0 && step[i] >= options_.refine_min_step * span[i]);
      }
      if (!any) break;
    }
  }
  return best;
}

std::string Search::binding_line(long rules, long margin, long capped) const {
  const long total = rules + margin + capped;
  std::ostringstream s;
  s.precision(6);
  s << "no design in the searched region: ";
  if (rules == total) {
    s << "all " << total << " grid points break the design's rules (DesignParams::validate, e.g. chi3 < chi2^2/4)";
  } else if (capped == 0) {
    s << "tau_max >= tau_req (1 + margin) = " << req_.tau * (1.0 + req_.margin)
      << " s fails at every grid point (largest tau_max there " << largest_tau_max_ << " s)";
  } else {
    // The cap that refused the most of the points the rules and the margin let through.
    std::size_t worst = 0;
    for (std::size_t i = 1; i < refused_by_cap_.size(); ++i) {
      if (refused_by_cap_[i] > refused_by_cap_[worst]) worst = i;
    }
    s << "--max-gain " << to_string(req_.max_gain[worst].first) << "=" << req_.max_gain[worst].second << " refuses "
      << refused_by_cap_[worst] << " of the " << capped
      << " grid points that meet the rules and the delay margin but not every cap (smallest |"
      << to_string(req_.max_gain[worst].first) << "| among them " << smallest_gain_[worst] << ")";
  }
  return s.str();
}

SynthesisResult Search::run() {
  region_.validate();
  req_.validate();
  if (req_.max_voltage && !peak_voltage_) {
    throw std::invalid_argument("synthesise: a voltage cap needs a peak-voltage function");
  }
  refused_by_cap_.assign(req_.max_gain.size(), 0);
  smallest_gain_.assign(req_.max_gain.size(), std::numeric_limits<double>::infinity());

  SynthesisResult result;
  const std::vector<double> g1 = region_.chi1.grid(), g2 = region_.chi2.grid(), g3 = region_.chi3.grid(),
                            gk = region_.k2.grid();
  // The coarse grid: per (chi2, chi3) cell its best (chi1, k2); the cells are the starts.
  std::vector<Point> cells;
  long rules = 0, margin = 0, capped = 0;
  for (double chi2 : g2) {
    for (double chi3 : g3) {
      std::optional<double> q_decay;
      std::optional<Point> cell;
      for (double chi1 : g1) {
        for (double k2 : gk) {
          ++result.grid_points;
          const Point p = evaluate(DesignParams{chi1, chi2, chi3, k2}, q_decay);
          switch (p.verdict) {
            case Verdict::kRules: ++rules; break;
            case Verdict::kMargin: ++margin; break;
            case Verdict::kGainCap: ++capped; break;
            case Verdict::kRootFailure: break;
            case Verdict::kFeasible:
              ++result.grid_feasible;
              if (!cell || better(p, *cell)) cell = p;
              break;
          }
        }
      }
      if (cell) cells.push_back(*cell);
    }
  }
  auto to_candidate = [](const Point& p) { return Candidate{p.d, p.decay, p.tau_max, std::nullopt}; };
  if (cells.empty()) {
    result.binding = binding_line(rules, margin, capped);
    result.evaluations = evaluations_;
    result.root_failures = root_failures_;
    return result;
  }
  std::sort(cells.begin(), cells.end(), [&](const Point& a, const Point& b) { return better(a, b); });
  result.best_of_grid = to_candidate(cells.front());

  // Refinement from the best few cells, the voltage aside (it costs a simulation).
  std::vector<Point> finalists;
  if (options_.refine) {
    const std::size_t starts = std::min(cells.size(), static_cast<std::size_t>(std::max(1, options_.refine_starts)));
    for (std::size_t i = 0; i < starts; ++i) finalists.push_back(refine(cells[i], false));
    std::sort(finalists.begin(), finalists.end(), [&](const Point& a, const Point& b) { return better(a, b); });
  }
  finalists.insert(finalists.end(), cells.begin(), cells.end());

  // The voltage cap on the finalists in order; the first that passes is refined further
  // with the cap among the constraints (one simulation per improving move).
  std::optional<Point> chosen;
  std::optional<double> chosen_peak;
  for (std::size_t i = 0; i < finalists.size(); ++i) {
    Point f = lower_chi1(finalists[i], false);
    std::optional<double> peak;
    if (!voltage_ok(f.d, peak)) {
      if (simulations_ >= options_.voltage_budget) break;
      continue;
    }
    if (i > 0 && req_.max_voltage && options_.refine) f = lower_chi1(refine(f, true), true);
    try {
      result.stability = analyse_stability(f.d, req_.tau);
    } catch (const std::runtime_error&) {
      ++root_failures_;  // the whole p_a not certified: the next finalist
      continue;
    }
    voltage_ok(f.d, peak);  // cached: it passed when it was accepted
    chosen = f;
    chosen_peak = peak;
    break;
  }
  result.evaluations = evaluations_;
  result.root_failures = root_failures_;
  result.simulations = simulations_;
  if (!chosen) {
    std::ostringstream s;
    s.precision(6);
    if (req_.max_voltage) {
      s << "no design in the searched region: --max-voltage " << *req_.max_voltage << " V is exceeded by all "
        << simulations_ << " best designs simulated (smallest peak " << smallest_peak_ << " V)";
    } else {
      s << "no design in the searched region: the root finder could not certify p_a for any of the "
        << finalists.size() << " finalists";
    }
    result.binding = s.str();
    return result;
  }
  result.found = true;
  result.best = to_candidate(*chosen);  // result.stability: its whole p_a, certified above
  result.best.peak_voltage = chosen_peak;
  return result;
}

}  // namespace

SynthesisResult synthesise(const SearchRegion& region, const SynthesisRequirement& req,
                           const SynthesisOptions& options, const PeakVoltageFn& peak_voltage) {
  return Search(region, req, options, peak_voltage).run();
}

}  // namespace ddmr::core
