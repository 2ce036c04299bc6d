# The paper scenario: delay-dependent exact model matching of the
# heading over a link with tau = tau_up + tau_down = 0.3 s, excited by the paper's
# steps of +10 % in w1 and +20 % in r.
# "paper": the paper's value. "default": the project's default (a Pioneer-class robot,
# or a sampled-data remedy of docs/theory.md §9), where the paper
# gives no value.
name: paper

robot:                              # every value: default
  wheel_radius: 0.0975              # r_W [m]
  half_track: 0.165                 # b_W [m], half the distance between the wheels
  chassis_mass: 9.0                 # m_c [kg]
  wheel_mass: 0.5                   # m_w [kg], one wheel with its motor
  com_offset: 0.05                  # d [m], chassis centre of mass ahead of the axle
  chassis_inertia: 0.15             # I_c [kg m^2]
  wheel_axle_inertia: 0.0025        # I_w [kg m^2], about the axle
  wheel_diameter_inertia: 0.0012    # I_m [kg m^2], about a wheel diameter
  armature_resistance: 0.71         # R_a [Ohm]
  armature_inductance: 0.00066      # L_a [H] (0.66 mH)
  torque_constant: 0.45             # K_t [N m/A]
  back_emf_constant: 0.45           # K_b [V s/rad]
  viscous_friction: 0.01            # beta [N m s/rad]

inner_loop:                         # velocity loop: double pole at -10 s^-1
  lambda01: 100.0                   # [1/s^2], default
  lambda11: 20.0                    # [1/s], default

design:
  chi1: 1.42662                     # [1/s], paper
  chi2: 217.2061                    # [1/s], paper
  chi3: 676.2171                    # [1/s^2], paper
  k2: 0.1                           # [s], paper

reference_model:                    # H_m(s) = 1/((0.04 s + 1)(0.05 s + 1)(0.06 s + 1)), paper
  time_constants: [0.04, 0.05, 0.06]  # [s], paper
  gain: 1.0                         # [-] DC gain, paper

links:
  tau_up: 0.3                       # [s] heading samples robot -> operator, default
  tau_down: 0.0                     # [s] commands operator -> robot, default

rates:
  inner: 10000                      # [Hz] robot layers 1+2, default
  sensor: 1000                      # [Hz] heading samples, default
  operator: 1000                    # [Hz] operator commands, default
  record: 1000                      # [Hz] CSV rows, default
  plant_substeps: 2                 # [-] RK4 substeps per inner period (tracking as with 16; docs/performance.md)

schemes:                            # sampled-data remedies (docs/theory.md §9)
  inner_loop: midpoint_prediction   # layer 1 at the state predicted half a period ahead
  command_hold: second_order        # w~2 extrapolated with its rate and acceleration
  heading_hold: second_order        # delayed heading likewise

operating_point:                    # the robot rests here before the steps
  linear_velocity: 0.5              # y1_bar [m/s], default
  heading: 1.0                      # y2_bar [rad], default

# The paper's steps u_s(t), put at 0.5 s so the plot shows the rest before them.
commands:
  linear_velocity:                  # w1 = y1_bar (1 + 0.1 u_s(t - 0.5)) [m/s], paper
    - {at: 0.0, value: 0.5}         # [s], [m/s]: the operating point
    - {at: 0.5, value: 0.55}        # [s], [m/s]: +10 %
  heading:                          # r = y2_bar (1 + 0.2 u_s(t - 0.5)) [rad], paper
    - {at: 0.0, value: 1.0}         # [s], [rad]: the operating point
    - {at: 0.5, value: 1.2}         # [s], [rad]: +20 %

disturbance:                        # none in the paper scenario
  heading_history_offset: 0.0       # [rad]
  torque_pulses: []                 # list of {start [s], duration [s], left [N m], right [N m]}

noise:                              # none in the paper scenario
  heading_std: 0.0                  # [rad]
  heading_rate_std: 0.0             # [rad/s]
  seed: 1                           # [-]

duration: 4.0                       # [s] simulated time
output: out/paper                   # folder of the run's results
