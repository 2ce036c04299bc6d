#include "core/design/design.hpp"

#include <cmath>

#include "core/base/config_error.hpp"

namespace ddmr::core {

void DesignParams::validate() const {
  for (auto [v, name] : {std::pair{chi1, "chi1"}, std::pair{chi2, "chi2"}, std::pair{chi3, "chi3"}}) {
    require(std::isfinite(v) && v > 0.0, name, "must be a finite number > 0", v);
  }
  require(std::isfinite(k2), "k2", "must be a finite number", k2);
  require(chi3 < chi2 * chi2 / 4.0, "chi3", "must satisfy chi3 < chi2^2/4 = " + std::to_string(chi2 * chi2 / 4.0),
          chi3);
  // chi1 must not coincide with a root magnitude of s^2 + chi2 s + chi3 (the two factors
  // of p_a would share a root and the parameterisation degenerates).
  const double disc = std::sqrt(chi2 * chi2 - 4.0 * chi3);
  for (double excluded : {(chi2 + disc) / 2.0, (chi2 - disc) / 2.0}) {
    require(std::abs(chi1 - excluded) > 1e-9 * std::max(1.0, excluded), "chi1",
            "must differ from (chi2 +- sqrt(chi2^2 - 4 chi3))/2 = " + std::to_string(excluded), chi1);
  }
  require(std::abs(1.0 - k2 * chi1) > 1e-12, "k2", "must satisfy k2 chi1 != 1", k2);
}

DesignGains derive_gains(const DesignParams& d) {
  d.validate();
  DesignGains g{};
  g.mu0 = d.chi1;
  g.eta1 = d.chi2;
  g.eta0 = d.chi3 / (1.0 - d.k2 * d.chi1);
  g.k1 = d.k2 * d.chi1;
  g.k2 = d.k2;
  g.c = (1.0 - d.k2 * d.chi1) / (d.chi1 * d.chi3);
  g.layer2.kappa = g.eta0 / g.eta1;
  g.layer2.lambda02 = g.eta1 * g.mu0;
  g.layer2.lambda12 = g.eta1 + g.mu0;
  g.layer2.rho0 = g.eta0 / g.eta1;
  g.layer2.rho1 = g.eta0 / (g.eta1 * g.mu0);
  return g;
}

Polynomial characteristic_p0(const DesignParams& d) {
  // (s + chi1)(s^2 + chi2 s) = s^3 + (chi1 + chi2) s^2 + chi1 chi2 s
  return Polynomial({0.0, d.chi1 * d.chi2, d.chi1 + d.chi2, 1.0});
}

Polynomial characteristic_p1(const DesignParams& d) {
  return Polynomial({d.chi3 * d.chi1, d.chi3});  // chi3 (s + chi1)
}

double tau_max(const DesignParams& d) {
  d.validate();
  const double c2 = d.chi2, c3 = d.chi3;
  const double tc = -1.0 / c2 + c2 / (2.0 * c3) + 0.5 * std::sqrt(4.0 / (c2 * c2) + c2 * c2 / (c3 * c3));
  const double a = std::sqrt(c3 / (1.0 + tc * c2));
  return 2.0 * std::atan(tc * a) / a;
}

StabilityReport analyse_stability(const DesignParams& d, double tau) {
  if (!(std::isfinite(tau) && tau >= 0.0)) throw ConfigError("tau", "must be a finite delay >= 0");
  StabilityReport r{};
  r.tau = tau;
  r.tau_max = tau_max(d);
  const Polynomial p0 = characteristic_p0(d);
  const Polynomial p1 = characteristic_p1(d);
  r.margin = delay_margin(p0, p1);
  r.rightmost_root = QuasiPolynomial(p0, p1, tau).rightmost_root();
  return r;
}

}  // namespace ddmr::core
