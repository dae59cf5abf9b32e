# circle on a robot as it is built (issue 17): the paper's circle and gains, with a stated
# sensing and actuation profile and the settings recommended for it (docs/robustness.md).
# Profile: pose fused from 4096-count wheel encoders and 1 mm / 0.2 deg localisation fixes at
# 50 Hz, velocities from the encoders, 5 ms latency, a 10 ms motor lag, Coulomb 0.1 N m and
# viscous 0.02 N m s friction per wheel; control at 1 kHz. The nominal mass and inertia are
# given 20 % high (12 kg, 6 kg m^2 against the true 10 kg, 5 kg m^2).
# Settings (each beyond the paper; docs/derivation.md sections 14-16):
#   control.estimator_update: exact_hold (the internal model advanced exactly over a period)
#   torque_controller.wheel_friction (Coulomb with a smooth sign, viscous, per wheel)
#   torque_controller.robust: sigma leakage toward the nominal, an excitation gate, and the
#     regressor's velocity low-passed so that its noise is not the noise in e
#   projection of M_hat, I_hat onto [5, 30] kg x [2.5, 15] kg m^2 (a physically plausible range)
#   velocity_controller.max_feedback_*: bounded commands from far starts
# 10 minutes (the drift window); --set duration_s=3600 for the hour of docs/robustness.md.
name: field_circle
duration_s: 600
output_dt_s: 0.1
reference: {type: circle, center_x_m: 0, center_y_m: 0, radius_m: 5, speed_m_per_s: 1, direction: ccw, theta0_rad: 0}
initial_state: {x_m: 0, y_m: 0, theta_rad: 0, v_m_per_s: 0, w_rad_per_s: 0}
velocity_controller:
  type: paper
  k0_per_s: 4
  k1_per_s: 4
  epsilon: 1/3
  gamma: 0.5
  t0_s: 0
  max_feedback_speed_m_per_s: 2
  max_feedback_turn_rate_rad_per_s: 2
torque_controller:
  adaptive: true
  wheel_friction: {enabled: true, sign_smoothing_rad_per_s: 0.1}
  kp: [10, 8]
  gamma: [1, 1, 4, 400]
  p: [1, 1, 1]
  e: [[0, 3, 0], [-3, 0, 0], [0, 0, 0]]
  f: [[1, 0, 1], [0, 1, 1]]
  theta_hat0: [12, 6, 0, 0]
  tau_m_hat0: [0, 0, 0]
  projection: {enabled: true, mass_kg: [5, 30], yaw_inertia_kg_m2: [2.5, 15]}
  robust:
    leakage: sigma
    sigma_per_s: 0.02
    theta0: [12, 6, 0, 0]
    excitation_threshold: [0.05, 0.05]
    regressor_velocity_time_constant_s: 0.02
robot: {mass_kg: 10, yaw_inertia_kg_m2: 5, wheel_radius_m: 0.1, half_track_m: 0.25}
disturbance: {enabled: true, amplitude: 1, frequency_rad_per_s: 3, offset: 10, transient_gain: 10}
control: {rate_hz: 1000, estimator_update: exact_hold, latency_s: 0.005}
sensing:
  seed: 0
  pose: fused
  velocity: encoders
  encoders: {counts_per_rev: 4096}
  localization: {rate_hz: 50, position_sd_m: 0.001, heading_sd_rad: 0.0034906585}
actuator: {time_constant_s: 0.01, coulomb_friction_n_m: 0.1, viscous_friction_n_m_s: 0.02}
goal: {position_tolerance_m: 0.005, heading_tolerance_rad: 0.01, window_s: 5}
