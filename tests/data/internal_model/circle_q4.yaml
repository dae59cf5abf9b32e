# The built-in circle with a q = 4 internal model (oscillator and two loads) and a non-diagonal P: scripts/compare_builds.sh
name: circle_q4
duration_s: 30
reference: {type: circle, center_x_m: 0, center_y_m: 0, radius_m: 5, speed_m_per_s: 1, direction: ccw, theta0_rad: 0}
initial_state: {x_m: 0, y_m: 0, theta_rad: 0, v_m_per_s: 0, w_rad_per_s: 0}
velocity_controller:
  type: paper
  k0_per_s: 4
  k1_per_s: 4
  epsilon: 1/3
  gamma: 0.5
  t0_s: 0
torque_controller:
  adaptive: true
  kp: [10, 8]
  gamma: [1, 1]
  p: [[1.5, 0, 0, 0], [0, 1.5, 0, 0], [0, 0, 1, 0.3], [0, 0, 0.3, 1]]
  e: [[0, 3, 0, 0], [-3, 0, 0, 0], [0, 0, -0.1, 0], [0, 0, 0, -0.2]]
  f: [[1, 0, 1, 0], [0, 1, 0, 1]]
  theta_hat0: [0, 0]
  tau_m_hat0: [0, 0, 0, 0]
robot:
  mass_kg: 10
  yaw_inertia_kg_m2: 5
  wheel_radius_m: 0.1
  half_track_m: 0.25
disturbance:
  enabled: true
  amplitude: 1
  frequency_rad_per_s: 3
  offset: 10
  transient_gain: 10
