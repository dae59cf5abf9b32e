"""03: the controller inside your own loop, as on a robot.

A 100 Hz loop reads a Measurement, calls nhtrack.Controller.update (the library's controller:
the velocity law (14), the torque law (18)-(20) with the estimates advanced exactly over the
period, the wheel map (22) and the limits) and applies the wheel torques for one period. The
"robot" is nhtrack.Plant: the library's plant with the scenario's sensing (odometry from
4096-count encoders) and actuators. That is exactly the library's sampled-data loop, so the
check at the end compares the two, bit for bit.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/03_own_loop.py
"""
import numpy as np

import nhtrack

SETTINGS = {"control.rate_hz": 100, "control.estimator_update": "exact_hold",
            "sensing.pose": "odometry", "sensing.encoders.counts_per_rev": 4096,
            "actuator_limits.wheel_torque_n_m": 20}
sc = nhtrack.load("circle", set=SETTINGS)
plant = nhtrack.Plant(sc)                # the robot: its truth is not the controller's business
ctl = nhtrack.Controller(sc, plant_torque_limit_n_m=plant.torque_limit_n_m)

peak_wheel_n_m = 0.0
m = plant.measurement
while True:
    wheels = ctl.update(m)               # what the motor drivers get [N m]
    peak_wheel_n_m = max(peak_wheel_n_m, abs(wheels.right_n_m), abs(wheels.left_n_m))
    if plant.done:
        break
    m = plant.step(wheels)

truth = plant.truth
e = nhtrack.tracking_error(truth.pose, sc.reference().sample(truth.t_s))
th = ctl.state["theta_hat"]
print(f"after {truth.t_s:g} s at 100 Hz: x_e = {e.x_e:.3g} m, y_e = {e.y_e:.3g} m, "
      f"theta_e = {nhtrack.wrap_angle(e.theta_e):.3g} rad; peak wheel torque {peak_wheel_n_m:.3g} N m")
print(f"estimates: M_hat = {th[0]:.3g} kg, I_hat = {th[1]:.3g} kg m^2")

# checks: it tracks, and it is the library's sampled-data run, bit for bit
assert abs(e.x_e) < 0.1 and abs(e.y_e) < 0.3 and abs(e.theta_e) < 0.2, f"did not track: {e}"
lib = np.array(nhtrack.simulate(sc, trace=False).summary["final_state"])
mine = np.array([*truth.pose, *truth.velocity, *th, *ctl.state["tau_m_hat"]])[:len(lib)]
diff = np.max(np.abs(mine - lib))
print(f"largest difference from nhtrack.simulate() with {SETTINGS}: {diff:.3g}")
assert diff == 0.0, f"own loop and library differ by {diff:.3g}"
print("check passed")
