# excitation for identification (issue 31; docs/identify.md): a reference that excites the mass,
# the yaw inertia and both wheel-friction terms, to drive on the robot and log for
# `nhtrack identify`. v(t) and w(t) are sums of three sines each with distinct frequencies
# (v: 0.31, 0.83, 1.7 rad/s, up to 0.75 m/s forward and reverse; w: 0.47, 1.13, 2.3 rad/s,
# up to 0.9 rad/s), fading to rest over the last 5 s; excite.csv is written by
# scripts/make_excite.py. At the paper's robot (10 kg, 5 kg m^2, r = 0.1 m, R = 0.25 m) by
# default, with the field sensing and actuation profile of field_circle at 100 Hz, no
# disturbance, a fixed computed-torque controller (nominal 12 kg, 6 kg m^2; no adaptation: the
# log needs tracking, not learning) with a 4 rad/s bandwidth, and wheels limited to 5 N m.
# For another robot set robot.*, the nominals and theta_hat0, and the torque limit
# (docs/identify.md has the commands for the robots it was measured on).
name: excite
duration_s: 120
output_dt_s: 0.01
reference: {type: samples, file: excite.csv}
initial_state: {x_m: 0, y_m: 0, theta_rad: 0, v_m_per_s: 0, w_rad_per_s: 0}
velocity_controller:
  type: paper
  k0_per_s: 4
  k1_per_s: 4
  epsilon: 1/3
  gamma: 0.5
  t0_s: 0
  max_feedback_speed_m_per_s: 1
  max_feedback_turn_rate_rad_per_s: 1
torque_controller:
  adaptive: false
  wheel_friction: {enabled: true, sign_smoothing_rad_per_s: 0.1}
  bandwidth_rad_per_s: 4
  nominal_mass_kg: 12
  nominal_yaw_inertia_kg_m2: 6
  theta_hat0: [12, 6, 0, 0]
robot: {mass_kg: 10, yaw_inertia_kg_m2: 5, wheel_radius_m: 0.1, half_track_m: 0.25}
control: {rate_hz: 100, estimator_update: exact_hold, latency_s: 0.005}
sensing:
  seed: 0
  pose: fused
  velocity: encoders
  encoders: {counts_per_rev: 4096}
  localization: {rate_hz: 50, position_sd_m: 0.001, heading_sd_rad: 0.0034906585}
actuator: {time_constant_s: 0.01, coulomb_friction_n_m: 0.1, viscous_friction_n_m_s: 0.02}
actuator_limits: {wheel_torque_n_m: 5}
goal: {position_tolerance_m: 0.05, heading_tolerance_rad: 0.05, window_s: 5}
