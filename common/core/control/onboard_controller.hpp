#pragma once
// The robot's pre-installed two-layer controller (docs/theory.md §4.1-§4.3) and its timing
// (§9.1):
// voltages computed at the inner rate and held constant over each inner period.
#include <cstdint>

#include "core/design/design.hpp"
#include "core/model/plant.hpp"
#include "core/control/signals.hpp"

namespace ddmr::core {

struct InnerTuning {
  double lambda01 = 100.0;  // [1/s^2] y1'' + lambda11 y1' + lambda01 y1 = lambda01 w1
  double lambda11 = 20.0;   // [1/s]
  void validate() const;    // both > 0 (a stable velocity loop)
};

// Additive measurement noise on the delayed heading used by layer 2 (psi_n5, psi_n6).
struct HeadingNoise {
  double psi5 = 0.0;  // [rad]
  double psi6 = 0.0;  // [rad/s]
};

class OnboardController {
 public:
  OnboardController(const RobotParams& robot, const InnerTuning& inner, const HeadingLayerGains& layer2);

  // Layer 2: w2 = -rho1 (psi6 + n6) - rho0 (psi5 + n5) + kappa w2_tilde.
  double heading_layer(const DelayedHeading& psi, const HeadingNoise& noise, double w2_tilde) const;

  // Layer 1 (with the paper's u2 corrected, docs/theory.md §4.2; see DecouplingLayer in
  // test_robot_model.cpp):
  // exact I/O decoupling in continuous time.
  Voltages decoupling_layer(const WheelMeasurement& m, double w1, double w2) const;

  const IoCoefficients& coefficients() const { return a_; }

 private:
  RobotParams robot_;
  InnerTuning inner_;
  HeadingLayerGains layer2_;
  IoCoefficients a_;
};

// Where layer 1 is evaluated within an inner period [t, t + h).
enum class InnerLoopScheme {
  kSampleInstant,       // at t from the measured state: O(h) error, the naive variant
  kMidpointPrediction,  // at t + h/2 from the state predicted with the robot's model: O(h^2)
};

class InnerLoop {
 public:
  // `model` is the robot's own nominal model, used only to predict half a period ahead.
  // The drives saturate at +-voltage_limit [V]; the law's voltages are clipped there.
  InnerLoop(const Plant& model, const OnboardController& controller, InnerLoopScheme scheme,
            TimeNs period, Voltages initial, double voltage_limit);

  TimeNs period() const { return period_; }
  // The instant at which the layer inputs (w1, w2) must be evaluated for step(t).
  TimeNs evaluation_time(TimeNs t) const;

  // Voltages to hold over [t, t + h) given the state measured at t and w1, w2 at
  // evaluation_time(t). Never throws.
  Voltages step(const PlantState& measured, double w1, double w2);

  const Voltages& last_voltages() const { return last_; }
  std::uint64_t saturated_steps() const { return saturated_; }  // steps with a clipped voltage

 private:
  static constexpr int kMidpointPasses = 2;
  Voltages saturate(Voltages u);
  const Plant& model_;
  const OnboardController& controller_;
  InnerLoopScheme scheme_;
  TimeNs period_;
  Voltages last_;
  double voltage_limit_;
  std::uint64_t saturated_ = 0;
};

}  // namespace ddmr::core
