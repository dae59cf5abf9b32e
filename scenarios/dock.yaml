# Docking (issue 10): drive forward to (4, 2) facing +y, then park there precisely.
# A Dubins path (forward only, radius 1 m, a slower profile), the paper's law while it moves
# (k0 2, k1 4 /s), then a hand-over to the heading-bounded shuffle law (issue 18; strokes behind
# the goal: direction forward) once it has stopped; 4 rad/s bandwidth torque gains, projection,
# initial estimates at the nominals (given 20 % above robot.*), the paper's disturbance scaled by 1/10.
# The options (issue 18 settings beside the issue-10 ones) and their measurements:
# docs/parking.md (scripts/make_parking.sh).
# Other poses: --set reference.goal=[x, y, theta] and --set initial_state.x_m=... (the start).
# The goal section is the ideal-model target: within 1 cm and 0.01 rad over the last 2 s
# (the run ends 20 s after the reference stops).
name: dock
duration_s: auto  # the rest time + 18 s + goal.window_s: 20 s after the stop
reference:
  type: maneuver
  planner: dubins
  goal: [4, 2, pi/2]
  turning_radius_m: 1
  max_speed_m_per_s: 0.3
  max_accel_m_per_s2: 0.25
  max_lateral_accel_m_per_s2: 0.5
  max_jerk_m_per_s3: 0.5
initial_state: {x_m: 0, y_m: 0, theta_rad: 0, v_m_per_s: 0, w_rad_per_s: 0}
velocity_controller:
  type: paper
  k0_per_s: 2  # issue 18: 1 before (the corridor)
  k1_per_s: 5  # issue 18: 1.5, then 4 (park_garage on the tug, nominals 30 % low: 5.7 cm off the path)
  epsilon: 1/3
  gamma: 0.5
  t0_s: 0
  final_approach: polar
  handover: {delay_s: 0, blend_s: 2}
  # the heading-bounded shuffle (docs/derivation.md section 17): never more than 0.18 rad
  # from the goal heading; lateral error beyond the 3 mm band (lateral_tolerance_m) removed by
  # strokes along the goal axis, which fade out over the next 3 mm (regularization_m) and stop
  polar: {k_rho_per_s: 2, k_alpha_per_s: 4, regularization_m: 0.003, direction: forward, max_heading_rad: 0.18, shuffle_period_s: 5, lateral_tolerance_m: 0.003}
torque_controller:
  adaptive: true
  bandwidth_rad_per_s: 4  # issue 18: 2 before
  nominal_mass_kg: 12  # 20 % above robot.mass_kg, as a user would know it
  nominal_yaw_inertia_kg_m2: 6
  gamma: [0.1, 0.1]
  p: [0.3, 0.3, 0.3]
  e: [[0, 3, 0], [-3, 0, 0], [0, 0, 0]]
  f: [[1, 0, 1], [0, 1, 1]]
  theta_hat0: [12, 6]  # issue 18: the nominals (0 before)
  tau_m_hat0: [0, 0, 0]
  projection: {enabled: true, mass_kg: [0, 36], yaw_inertia_kg_m2: [0, 18]}
robot: {mass_kg: 10, yaw_inertia_kg_m2: 5, wheel_radius_m: 0.1, half_track_m: 0.25}
disturbance: {enabled: true, amplitude: 0.1, frequency_rad_per_s: 3, offset: 1, transient_gain: 1}
goal: {position_tolerance_m: 0.01, heading_tolerance_rad: 0.01, window_s: 2, corridor_m: 0.05, max_swing_rad: 0.2}
