# park_parallel on a robot as it is built (issue 17): the same manoeuvre, kinematic gains, final
# approach, torque bandwidth and goal as park_parallel, with the sensing and actuation profile
# of field_circle (pose fused from 4096-count encoders and 1 mm / 0.2 deg fixes at 50 Hz, 5 ms latency, 10 ms motor lag,
# Coulomb 0.1 N m and viscous 0.02 N m s per wheel, 1 kHz) and the recommended settings:
# exact_hold, wheel friction in the regressor, sigma leakage toward the nominal (given 20 %
# high), the decorrelated regressor velocity, projection, and estimates starting at the
# nominal instead of 0. Within 1 cm and 0.01 rad over the last 2 s. docs/robustness.md.
name: field_park
duration_s: auto  # the rest time + 18 s + goal.window_s: 20 s after the stop
output_dt_s: 0.01
reference:
  type: maneuver
  planner: reeds_shepp
  goal: [0, -1.5, 0]
  turning_radius_m: 1
  max_speed_m_per_s: 0.4
  max_accel_m_per_s2: 0.3
  max_lateral_accel_m_per_s2: 0.5
  max_jerk_m_per_s3: 0.5
initial_state: {x_m: 0, y_m: 0, theta_rad: 0, v_m_per_s: 0, w_rad_per_s: 0}
velocity_controller:
  type: paper
  k0_per_s: 2  # park_parallel's issue-18 gains and final approach (0.4, 1.5 and the polar law before)
  k1_per_s: 5
  epsilon: 1/3
  gamma: 0.5
  t0_s: 0
  final_approach: polar
  handover: {delay_s: 0, blend_s: 2}
  # the heading-bounded shuffle (docs/derivation.md section 17), as in park_parallel: the polar
  # law swung 2.3 rad after the stop on the tug (docs/parking.md)
  polar: {k_rho_per_s: 2, k_alpha_per_s: 4, regularization_m: 0.003, direction: reverse, max_heading_rad: 0.18, shuffle_period_s: 5, lateral_tolerance_m: 0.003}
torque_controller:
  adaptive: true
  wheel_friction: {enabled: true, sign_smoothing_rad_per_s: 0.1}
  bandwidth_rad_per_s: 4  # as park_parallel (2 before issue 18)
  nominal_mass_kg: 12
  nominal_yaw_inertia_kg_m2: 6
  gamma: [0.1, 0.1, 0.4, 40]
  p: [0.3, 0.3, 0.3]
  e: [[0, 3, 0], [-3, 0, 0], [0, 0, 0]]
  f: [[1, 0, 1], [0, 1, 1]]
  theta_hat0: [12, 6, 0, 0]
  tau_m_hat0: [0, 0, 0]
  projection: {enabled: true, mass_kg: [5, 30], yaw_inertia_kg_m2: [2.5, 15]}
  robust: {leakage: sigma, sigma_per_s: 0.02, theta0: [12, 6, 0, 0], regressor_velocity_time_constant_s: 0.02}
robot: {mass_kg: 10, yaw_inertia_kg_m2: 5, wheel_radius_m: 0.1, half_track_m: 0.25}
disturbance: {enabled: true, amplitude: 0.1, frequency_rad_per_s: 3, offset: 1, transient_gain: 1}
goal: {position_tolerance_m: 0.01, heading_tolerance_rad: 0.01, window_s: 2, corridor_m: 0.05, max_swing_rad: 0.2}
control: {rate_hz: 1000, estimator_update: exact_hold, latency_s: 0.005}
sensing:
  seed: 0
  pose: fused
  velocity: encoders
  encoders: {counts_per_rev: 4096}
  localization: {rate_hz: 50, position_sd_m: 0.001, heading_sd_rad: 0.0034906585}
actuator: {time_constant_s: 0.01, coulomb_friction_n_m: 0.1, viscous_friction_n_m_s: 0.02}
