# Parallel parking into a slot (issue 18): reverse into a gap between two parked boxes, with a
# kerb behind it, ending at (0, -0.6) facing +x. The footprint is the default 0.4 m x 0.54 m
# outline (the robot is wider than long); the gap is 1.6 x its larger side, 0.864 m: with a gap
# of 1.6 x its length along the lane (0.64 m) the robot cannot turn inside it and keep 5 cm from
# the boxes (its corners are 0.336 m from the axle; docs/parking.md), and the planner finds no
# path. The parked robot has 23 cm at each end and 13 cm to the kerb. The manoeuvre is planned
# around the obstacles (docs/parking.md): the exact Reeds-Shepp path when it keeps
# reference.min_clearance_m = 5 cm from every obstacle, else OMPL's RRT* in the Reeds-Shepp
# space with a fixed seed. Tracked by the park_parallel controller: the paper's law while it
# moves, then the heading-bounded shuffle (final approach in reverse) once it has stopped;
# 4 rad/s bandwidth torque gains, projection, initial estimates at the nominals (given 20 %
# above robot.*), the paper's disturbance scaled by 1/10.
# The goal section: within 1 cm and 0.01 rad over the last 2 s, 5 cm corridor, 0.2 rad swing.
name: park_slot
duration_s: auto  # the rest time + 18 s + goal.window_s: 20 s after the stop
reference:
  type: maneuver
  planner: reeds_shepp
  goal: [0, -0.6, 0]
  turning_radius_m: 0.3
  max_speed_m_per_s: 0.2
  max_accel_m_per_s2: 0.2
  max_lateral_accel_m_per_s2: 0.3
  max_jerk_m_per_s3: 0.5
  min_clearance_m: 0.05
obstacles:
  - {center: [-0.832, -0.6], size: [0.8, 0.54], yaw_rad: 0}  # the parked box behind the slot
  - {center: [0.832, -0.6], size: [0.8, 0.54], yaw_rad: 0}   # the parked box ahead of it
  - {center: [0, -1.1], size: [3, 0.2], yaw_rad: 0}          # the kerb, its face at y = -1
initial_state: {x_m: 0.9, y_m: 0.1, theta_rad: 0, v_m_per_s: 0, w_rad_per_s: 0}
velocity_controller:
  type: paper
  k0_per_s: 2  # issue 18: 0.4 before (the corridor)
  k1_per_s: 5  # issue 18: 1.5, then 4 (park_garage on the tug, nominals 30 % low: 5.7 cm off the path)
  epsilon: 1/3
  gamma: 0.5
  t0_s: 0
  final_approach: polar
  handover: {delay_s: 0, blend_s: 2}
  # the heading-bounded shuffle (docs/derivation.md section 17): never more than 0.18 rad
  # from the goal heading; lateral error beyond the 3 mm band (lateral_tolerance_m) removed by
  # strokes along the goal axis, which fade out over the next 3 mm (regularization_m) and stop
  polar: {k_rho_per_s: 2, k_alpha_per_s: 4, regularization_m: 0.003, direction: reverse, max_heading_rad: 0.18, shuffle_period_s: 5, lateral_tolerance_m: 0.003}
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
