# Paper Case 3: parallel parking, a = 5 m, b = 4 m, c = 0.1 rad/s (Fig. 5); rest after pi/(2c).
name: parallel
duration_s: 40
reference: {type: parallel_parking, a_m: 5, b_m: 4, c_rad_per_s: 0.1}
initial_state: {x_m: 10, y_m: 8, theta_rad: pi, v_m_per_s: 0, w_rad_per_s: 0}
velocity_controller:
  type: paper
  k0_per_s: 0.4
  k1_per_s: 1.5
  epsilon: 1/3
  gamma: 0.5
  t0_s: 0
torque_controller:
  adaptive: true
  kp: [20, 5]
  gamma: [1, 1]
  p: [1, 1, 1]
  e: [[0, 3, 0], [-3, 0, 0], [0, 0, 0]]
  f: [[1, 0, 1], [0, 1, 1]]
  theta_hat0: [0, 0]
  tau_m_hat0: [0, 0, 0]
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
