# An 18 kg, 0.9 kg m^2 robot (r = 0.08 m, R = 0.22 m, +-6 N m) on the field profile at 100 Hz, the
# estimates and nominals 30 % high, on the figure eight (issue 31; tests/test_estimator.cpp).
name: learn_18kg
duration_s: 600
output_dt_s: 0.1
reference:
  type: expression
  x: 2*sin(t/2)
  y: sin(t)
initial_state: {x_m: 0, y_m: 0, theta_rad: 0.4636476090008061, v_m_per_s: 0, w_rad_per_s: 0}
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
  bandwidth_rad_per_s: 2
  nominal_mass_kg: 23.4
  nominal_yaw_inertia_kg_m2: 1.17
  gamma: [1, 1, 4, 400]
  p: [1, 1, 1]
  e: [[0, 3, 0], [-3, 0, 0], [0, 0, 0]]
  f: [[1, 0, 1], [0, 1, 1]]
  theta_hat0: [23.4, 1.17, 0, 0]
  tau_m_hat0: [0, 0, 0]
  estimator: {type: gradient}
robot: {mass_kg: 18, yaw_inertia_kg_m2: 0.9, wheel_radius_m: 0.08, half_track_m: 0.22}
actuator_limits: {wheel_torque_n_m: 6}
disturbance: {enabled: false}
control: {rate_hz: 100, estimator_update: exact_hold, latency_s: 0.005}
sensing:
  seed: 0
  pose: fused
  velocity: encoders
  encoders: {counts_per_rev: 4096}
  localization: {rate_hz: 50, position_sd_m: 0.001, heading_sd_rad: 0.0034906585}
actuator: {time_constant_s: 0.01, coulomb_friction_n_m: 0.1, viscous_friction_n_m_s: 0.02}
