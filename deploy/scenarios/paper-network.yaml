# The paper scenario (deploy/scenarios/paper.yaml) over an emulated network, for the
# three processes in real time: tau = 0.3 s as in the paper, split as tau_up = 0.295 s,
# tau_down = 0.005 s (real time cannot deliver a command at the instant it is computed),
# and a jittery uplink and loop-back with 1 % loss that the playout turns into exactly tau.
# The heading then equals y_m(t - tau_down).
name: paper-network

design:
  chi1: 1.42662                     # [1/s], paper
  chi2: 217.2061                    # [1/s], paper
  chi3: 676.2171                    # [1/s^2], paper
  k2: 0.1                           # [s], paper

reference_model:
  time_constants: [0.04, 0.05, 0.06]  # [s], paper

links:
  tau_up: 0.295                     # [s] hold of heading samples robot -> operator
  tau_down: 0.005                   # [s] hold of commands operator -> robot
  uplink:                           # raw network delay 20-250 ms, as a WAN might
    delay: 0.135                    # [s] mean
    jitter: 0.115                   # [s] half-width (uniform)
    loss_model: bernoulli
    loss: 0.01                      # [-] 1 % of the samples lost
  loopback:
    delay: 0.135
    jitter: 0.115
    loss_model: bernoulli
    loss: 0.01
  downlink:                         # commands: a short, clean hop
    delay: 0.001                    # [s]
  seed: 1

# The model-based holds (docs/holds.md): each receiver moves its newest sample on through
# the heading channel instead of extrapolating it. They keep the heading exact when a
# burst of samples arrives late at the netem, which the host's timer stalls cause now
# and then (docs/realtime.md); the polynomial holds of paper.yaml then miss a step of r.
schemes:
  loopback_hold: model
  downlink_hold: model
  uplink_hold: model

commands:                           # the paper's steps, at 0.5 s
  linear_velocity:
    - {at: 0.0, value: 0.5}
    - {at: 0.5, value: 0.55}
  heading:
    - {at: 0.0, value: 1.0}
    - {at: 0.5, value: 1.2}

run:
  clock: realtime

duration: 4.0                       # [s]
output: out/paper-network
