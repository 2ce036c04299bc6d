#pragma once
// The operator's delay-dependent model-matching design (docs/theory.md §6):
// from (chi1, chi2, chi3, k2) to every gain both sides of the network need.
#include "core/math/quasi_polynomial.hpp"

namespace ddmr::core {

struct DesignParams {
  double chi1 = 1.42662;   // [1/s] root -chi1 of p_a
  double chi2 = 217.2061;  // [1/s] of s^2 + chi2 s + z chi3
  double chi3 = 676.2171;  // [1/s^2]
  double k2 = 0.1;         // [s] outer-layer gain on psi6 (phi' delayed)

  // Throws ConfigError naming the field and the constraint it violates (docs/theory.md §6.2).
  void validate() const;
};

// Layer-2 tuning of the robot: both sides derive it from the same DesignParams.
struct HeadingLayerGains {
  double lambda02;  // [1/s^2]
  double lambda12;  // [1/s]
  double rho0;      // [-]
  double rho1;      // [s]
  double kappa;     // [-]
};

struct DesignGains {
  double mu0, eta0, eta1;  // paper's intermediate parameters
  double k1;               // [-] outer-layer gain on psi5 (phi delayed)
  double k2;               // [s]
  double c;                // precompensator scale (1 - k2 chi1)/(chi1 chi3) [s^3]
  HeadingLayerGains layer2;
};

// Validates and derives. Deterministic: the robot and the operator compare results.
DesignGains derive_gains(const DesignParams& d);

// p_a(s, z) = (s + chi1)(s^2 + chi2 s + z chi3) = p0(s) + z p1(s).
Polynomial characteristic_p0(const DesignParams& d);
Polynomial characteristic_p1(const DesignParams& d);

// tau_max in closed form: the largest stable delay (docs/theory.md §7, which compares it
// with the exact delay margin).
double tau_max(const DesignParams& d);

// How far a delay is from instability: the exact delay margin of p_a and the rightmost
// root of p_a(s, exp(-s tau)).
struct StabilityReport {
  double tau;             // [s] the delay analysed
  double tau_max;         // [s] tau_max(d), the closed form
  DelayMargin margin;     // exact, from the imaginary-axis crossings
  Complex rightmost_root; // [1/s]
};
StabilityReport analyse_stability(const DesignParams& d, double tau);

}  // namespace ddmr::core
