#pragma once
// What the robot does when the data of its remote loop fails (issue: faults), driven by
// the Watchdog:
//
//  - closed_loop, grace: layer 2 on the delayed heading and the received commands (in
//    grace they are extrapolated, as in every gap).
//  - stopping: w1 ramps to 0 at stop_deceleration; the heading is held by a law of its
//    own on the undelayed on-board odometry heading, w2 = held - r1 phi' - r0 phi. With
//    layer 1's y2''' + lambda12 y2'' + lambda02 y2' = lambda02 w2 that is the loop
//    s^3 + lambda12 s^2 + lambda02 (1 + r1) s + lambda02 r0, placed at
//    (s + p)^2 (s + lambda12 - 2p) with p = heading_hold_rate: stable whatever the
//    design (the design's own layer 2 need not be stable without the outer layer, e.g.
//    k2 chi1 > 1 makes rho0 < 0), and independent of the network.
//  - stopped: the same with w1 = 0.
//
// Bumpless switching. Entering the stop, the held heading command is chosen so that w2
// does not jump. Re-engaging, the difference between the safe and the closed-loop (w1,
// w2) at that instant is added to the closed-loop ones and decays as
// exp(-(t - t_engage) / reengage_time). So (w1, w2) are continuous at every switch, and
// the layer-1 voltages, a continuous function of them and the measured state, step no
// more than they do from one inner period to the next in closed loop.
#include <optional>

#include "core/design/design.hpp"
#include "core/safety/sample_screen.hpp"
#include "core/base/time.hpp"
#include "core/safety/watchdog.hpp"

namespace ddmr::core {

// What keeps the robot safe when data or drives misbehave (YAML section "safety").
struct SafetyParams {
  double voltage_limit = 24.0;     // [V] the drives saturate at +-this (the paper has none; real drives do)
  ScreenParams screen;             // which received samples never reach the control law
  WatchdogParams watchdog;         // when stale data leaves closed loop, and when it is back
  double stop_deceleration = 1.0;  // [m/s^2] ramp of w1 to 0 in the controlled stop
  double reengage_time = 0.2;      // [s] decay time of the safe-to-closed-loop difference at re-engagement
  double heading_hold_rate = 2.0;  // [1/s] p, the double pole of the stop's heading loop; < lambda12 / 2
  void validate() const;
};

// The stop's heading law for layer-2 gains `layer2` (docs/theory.md §10); throws
// ConfigError("safety.heading_hold_rate") unless 0 < p < lambda12 / 2.
struct HoldGains {
  double r0, r1;  // w2 = held - r1 phi' - r0 phi
};
HoldGains hold_gains(const SafetyParams& params, const HeadingLayerGains& layer2);

class SafeMode {
 public:
  // `initial` as for the Watchdog: kStopping for a robot that joins a run in progress.
  SafeMode(const SafetyParams& params, const HeadingLayerGains& layer2, RobotMode initial = RobotMode::kClosedLoop,
           TimeNs start = 0);

  struct Inputs {
    double w1;        // [m/s] the closed-loop velocity command (received, held)
    double w2;        // [rad] layer 2's closed-loop output (delayed heading, received w2_tilde)
    double v;         // [m/s] on-board odometry: linear velocity now
    double phi;       // [rad] on-board odometry: heading now
    double phi_rate;  // [rad/s]
    Lateness late;    // of the loop's inputs
    const std::string* refusal = nullptr;  // see Watchdog::update
  };
  struct Output {
    double w1, w2;  // the layer-1 inputs to use
    std::optional<Watchdog::Transition> transition;
  };
  // One inner step at t (increasing).
  Output step(TimeNs t, const Inputs& in);

  RobotMode mode() const { return watchdog_.mode(); }

 private:
  void enter_stop(const Inputs& in);

  SafetyParams params_;
  HoldGains hold_;
  Watchdog watchdog_;
  bool started_ = false;
  TimeNs last_t_ = 0;
  double last_w1_ = 0.0, last_w2_ = 0.0;  // the previous step's output
  double stop_w1_ = 0.0;                  // [m/s] the stop ramp's w1
  double held_ = 0.0;                     // kappa w2_tilde held in the stop
  TimeNs engaged_at_ = 0;                 // last re-engagement
  double offset_w1_ = 0.0, offset_w2_ = 0.0;  // safe - closed loop at engaged_at_
};

}  // namespace ddmr::core
