# Bay parking (issue 18): reverse into a bay between two boxes, ending at (0, -1) facing +y
# (nose out). The robot's footprint is the default 0.4 m x 0.54 m outline; the bay is its
# width + 2 x 15 cm = 0.84 m wide (the boxes' inner faces at x = -0.42 and x = 0.42). The
# manoeuvre is planned around the obstacles (OMPL's RRT* in the Reeds-Shepp space, fixed seed,
# reference.min_clearance_m = 5 cm from every obstacle; docs/parking.md), then tracked by the
# park_garage controller: the paper's law while it moves, a hand-over to the polar law (final
# approach in reverse) once it has stopped, torque gains from a 2 rad/s bandwidth on the
# nominal mass and inertia, zero initial estimates, projection, the paper's disturbance scaled
# by 1/10.
# The goal section: within 1 cm and 0.01 rad over the last 2 s, 5 cm corridor, 0.2 rad swing.
name: park_bay
duration_s: auto  # the rest time + 18 s + goal.window_s: 20 s after the stop
reference:
  type: maneuver
  planner: reeds_shepp
  goal: [0, -1, pi/2]
  turning_radius_m: 0.5
  max_speed_m_per_s: 0.3
  max_accel_m_per_s2: 0.3
  max_lateral_accel_m_per_s2: 0.3
  max_jerk_m_per_s3: 0.5
  min_clearance_m: 0.05
obstacles:
  - {center: [-0.82, -1], size: [0.8, 0.9], yaw_rad: 0}  # the box left of the bay
  - {center: [0.82, -1], size: [0.8, 0.9], yaw_rad: 0}   # the box right of it
initial_state: {x_m: -1.5, y_m: 0.2, theta_rad: 0, v_m_per_s: 0, w_rad_per_s: 0}
velocity_controller:
  type: paper
  k0_per_s: 0.4
  k1_per_s: 1.5
  epsilon: 1/3
  gamma: 0.5
  t0_s: 0
  final_approach: polar
  handover: {delay_s: 0, blend_s: 4}
  polar: {k_rho_per_s: 0.4, k_alpha_per_s: 0.6, h: 2, regularization_m: 0.01, direction: reverse}
torque_controller:
  adaptive: true
  bandwidth_rad_per_s: 2
  nominal_mass_kg: 10
  nominal_yaw_inertia_kg_m2: 5
  gamma: [0.1, 0.1]
  p: [0.3, 0.3, 0.3]
  e: [[0, 3, 0], [-3, 0, 0], [0, 0, 0]]
  f: [[1, 0, 1], [0, 1, 1]]
  theta_hat0: [0, 0]
  tau_m_hat0: [0, 0, 0]
  projection: {enabled: true, mass_kg: [0, 30], yaw_inertia_kg_m2: [0, 15]}
robot: {mass_kg: 10, yaw_inertia_kg_m2: 5, wheel_radius_m: 0.1, half_track_m: 0.25}
disturbance: {enabled: true, amplitude: 0.1, frequency_rad_per_s: 3, offset: 1, transient_gain: 1}
goal: {position_tolerance_m: 0.01, heading_tolerance_rad: 0.01, window_s: 2, corridor_m: 0.05, max_swing_rad: 0.2}
