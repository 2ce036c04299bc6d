# Stability chart (docs/theory.md §7, docs/performance.md "The τ sweep"): the paper's loop at rest, its
# delayed-heading history perturbed by 0.01 rad, run for 30 s. Beyond tau_max the
# unstable mode is hidden from r, so only such a disturbance reveals it. Sweep the delay with
#   ddmr-sim --scenario deploy/scenarios/stability.yaml --sweep-tau 0:0.8:0.01
# Values not given here take the defaults of the paper scenario.
name: stability

design:
  chi1: 1.42662                     # [1/s], paper
  chi2: 217.2061                    # [1/s], paper
  chi3: 676.2171                    # [1/s^2], paper
  k2: 0.1                           # [s], paper

reference_model:
  time_constants: [0.04, 0.05, 0.06]  # [s], paper

links:
  tau_up: 0.55                      # [s] a single run: beyond tau_max = 0.5 s (needs --force)
  tau_down: 0.0                     # [s]

rates:
  record: 100                       # [Hz] enough for a 2 s oscillation, keeps files small

commands:                           # no steps: the robot holds the operating point
  linear_velocity: []
  heading: []

disturbance:
  heading_history_offset: 0.01      # [rad] phi on [-tau, 0] differs from phi(0)

duration: 30.0                      # [s] the reference fits used 30 s runs
output: out/stability
