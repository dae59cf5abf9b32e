"""nhtrack.Plant: a sampled-data loop written in Python with the step API's controllers around
the library's plant, actuators and sensors is simulate()'s loop; write_run makes its trace a
run directory that the command's replay, compare and animate read."""
import json
import os
import shutil
import threading

import numpy as np
import pytest

import nhtrack
from conftest import run_cli

# the step API's loop below advances the estimates by Euler: the library's loop with
# control.estimator_update: euler (exact_hold is the default since issue 30; the Controller,
# tests/python/test_controller.py, runs either)
BASE = {"control.rate_hz": 1000, "duration_s": 10.0, "control.estimator_update": "euler"}
# every sensing and actuator model at once, seeded
SENSED = {
    **BASE,
    "sensing.seed": 7,
    "sensing.pose": "fused",
    "sensing.velocity": "encoders",
    "sensing.encoders.counts_per_rev": 4096,
    "sensing.encoders.velocity_filter_time_constant_s": 0.002,
    "sensing.localization.rate_hz": 50,
    "sensing.localization.position_sd_m": 0.001,
    "sensing.localization.heading_sd_rad": 0.0035,
    "sensing.localization.latency_s": 0.0123,
    "sensing.noise.position_sd_m": 0.0005,
    "sensing.noise.velocity_relative_sd": 0.01,
    "control.latency_s": 0.0025,
    "actuator.time_constant_s": 0.01,
    "actuator.coulomb_friction_n_m": 0.05,
    "actuator.viscous_friction_n_m_s": 0.01,
    "actuator.torque_resolution_n_m": 0.001,
}


def own_loop(sc, plant, record=False):
    """The sampled-data loop of src/sim/sampled.cpp written with the step API: the velocity law
    and (18)-(20) on the measurement, saturation at the plant's limit, the estimates advanced by
    an Euler step over the period (control.estimator_update: euler), the command held."""
    ref, vel, tq, robot = (sc.reference(), sc.velocity_controller(), sc.torque_controller(),
                           sc.robot())
    freeze = sc.to_dict()["actuator_limits"]["freeze_adaptation_when_saturated"]
    assert sc.to_dict()["control"]["estimator_update"] == "euler"
    rate, dur = sc.to_dict()["control"]["rate_hz"], sc.duration_s
    th = np.concatenate((tq.theta_hat0, np.zeros(4 - tq.num_params)))
    tm = np.array(tq.tau_m_hat0)
    rows = []
    m = plant.measurement
    while True:
        t = m.t_s
        r = ref.sample(t)
        cmd = vel.compute(t, m.pose, m.velocity, r)
        out = tq.compute(m.velocity, cmd, th, tm)
        sat, tau_bar, wheels = robot.saturate(out.tau_bar, plant.torque_limit_n_m)
        th_dot, tm_dot = out.theta_hat_dot, out.tau_m_hat_dot
        if sat and freeze:
            th_dot, tm_dot = np.zeros(4), np.zeros(3)
        if record:
            q = plant.truth
            rows.append((t, q.pose.x, q.pose.y, q.pose.theta, q.velocity.v, q.velocity.w,
                         cmd.v, cmd.w, wheels.right_n_m, wheels.left_n_m, *th[:tq.num_params],
                         *tm, float(sat), m.pose.x, m.pose.y, m.pose.theta))
        if plant.done:
            break
        h = min((plant.k + 1) / rate, dur) - t
        th = tq.clamp_to_box(th + h * th_dot)
        tm = tm + h * tm_dot
        m = plant.step(wheels)
    final = np.concatenate(([plant.truth.pose.x, plant.truth.pose.y, plant.truth.pose.theta,
                             plant.truth.velocity.v, plant.truth.velocity.w], th, tm))
    return final, rows


def trace_dict(rows, num_params=2):
    names = ["t_s", "x_m", "y_m", "theta_rad", "v_m_per_s", "w_rad_per_s", "v_star_m_per_s",
             "w_star_rad_per_s", "tau_right_n_m", "tau_left_n_m", "M_hat_kg", "I_hat_kg_m2",
             *(["b_v_hat_n_s_per_m", "b_w_hat_n_m_s"] if num_params == 4 else []),
             "tau_m_hat_0", "tau_m_hat_1", "tau_m_hat_2", "saturated", "x_believed_m",
             "y_believed_m", "theta_believed_rad"]
    a = np.array(rows)
    return {n: a[:, i] for i, n in enumerate(names)}


def compare_final(sets, tol):
    sc = nhtrack.load("circle", set=sets)
    want = nhtrack.simulate(sc)
    plant = nhtrack.Plant(sc)
    got, _ = own_loop(sc, plant)
    diff = np.abs(got - np.array(want.summary["final_state"]))
    print(f"max |Python loop - simulate()| over the 12 final states: {diff.max():.3e}")
    assert diff.max() <= tol, f"final states differ by {diff.max():.3e}: {diff}"
    # the loop did track, adapt and (with sensing) read something else than the truth
    assert abs(got[0]) + abs(got[1]) > 1.0 and got[5] != sc.torque_controller().theta_hat0[0]
    return sc, want, plant


def test_python_loop_is_simulate_with_sensing_off():
    compare_final(BASE, 1e-12)


def test_python_loop_is_simulate_with_every_seeded_model_on():
    sc, want, plant = compare_final(SENSED, 0.0)  # same seed, same numbers: bit for bit
    m = plant.measurement
    assert m.encoder_counts is not None and all(isinstance(c, int) for c in m.encoder_counts)
    q = 2 * np.pi / 4096
    assert np.allclose(np.array(m.encoder_angles_rad) / q, m.encoder_counts, atol=1e-6)
    assert m.pose != plant.truth.pose  # the controller read the fused estimate, not the truth
    # what the library's loop believed at its end is what the Python loop read
    e = nhtrack.tracking_error(m.pose, sc.reference().sample(m.t_s))
    assert abs(np.hypot(e.x_e, e.y_e) - want.summary["believed"]["final_position_error_m"]) < 1e-15


def test_a_different_seed_gives_different_numbers():
    sc = nhtrack.load("circle", set={**SENSED, "duration_s": 1.0})
    a, _ = own_loop(sc, nhtrack.Plant(sc))
    b, _ = own_loop(sc, nhtrack.Plant(sc, set={"sensing.seed": 8}))
    assert np.abs(a - b).max() > 1e-9


@pytest.mark.skipif(not nhtrack.have_mujoco(), reason="built without MuJoCo")
def test_python_loop_is_simulate_on_mujoco():
    sets = {"control.rate_hz": 500, "duration_s": 2.0, "sensing.pose": "odometry",
            "sensing.encoders.counts_per_rev": 2048, "actuator.viscous_friction_n_m_s": 0.01,
            "control.estimator_update": "euler"}
    sc = nhtrack.load("circle", set=sets, plant="mujoco")
    want = nhtrack.simulate(sc)
    plant = nhtrack.Plant(sc)
    assert plant.info["type"] == "mujoco" and plant.truth.wheel_angles_rad is not None
    got, _ = own_loop(sc, plant)
    diff = np.abs(got - np.array(want.summary["final_state"]))
    print(f"MuJoCo: max |Python loop - simulate()|: {diff.max():.3e}")
    assert diff.max() == 0.0


def test_bad_arguments_raise_invalid_input_naming_the_field():
    with pytest.raises(nhtrack.InvalidInput) as e:
        nhtrack.Plant("circle")  # continuous
    assert e.value.field == "control.rate_hz"
    plant = nhtrack.Plant("circle", set={"control.rate_hz": 100, "duration_s": 0.02,
                                         "actuator_limits.wheel_torque_n_m": 20})
    assert plant.torque_limit_n_m == 20
    with pytest.raises(nhtrack.InvalidInput) as e:
        plant.step((float("nan"), 0.0))
    assert e.value.field == "wheels.right_n_m" and plant.k == 0
    with pytest.raises(nhtrack.InvalidInput) as e:
        plant.step((0.0, float("inf")))
    assert e.value.field == "wheels.left_n_m"
    with pytest.raises(TypeError):
        plant.step((1.0, 2.0, 3.0))
    plant.step(nhtrack.WheelTorques(1.0, 1.0))
    plant.step((1e9, -1e9))  # clamped to the limit
    assert plant.commanded == (plant.torque_limit_n_m, -plant.torque_limit_n_m)
    assert plant.done
    with pytest.raises(nhtrack.InvalidInput) as e:
        plant.step((0.0, 0.0))
    assert e.value.field == "step" and "duration_s" in str(e.value)
    with pytest.raises(nhtrack.InvalidInput) as e:
        nhtrack.Plant("circle", set={"control.rate_hz": 100, "sensing.noise.position_sd_m": -1})
    assert e.value.field == "sensing.noise.position_sd_m"


def test_the_plant_owns_its_scenario_and_threads_run_plants_in_parallel():
    sc = nhtrack.load("circle", set={**SENSED, "duration_s": 0.5})
    want, _ = own_loop(sc, nhtrack.Plant(sc))
    plants = [nhtrack.Plant(sc) for _ in range(3)]
    del sc  # the plants copied it
    import gc
    gc.collect()
    results = [None] * 3

    def go(i):
        results[i], _ = own_loop(plants[i].scenario, plants[i])

    threads = [threading.Thread(target=go, args=(i,)) for i in range(3)]
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    for r in results:
        assert np.array_equal(r, want)


def test_write_run_makes_a_run_directory_for_replay_compare_and_animate(cli, tmp_path):
    sets = {**SENSED, "duration_s": 4.0}
    sc = nhtrack.load("circle", set=sets)
    plant = nhtrack.Plant(sc)
    _, rows = own_loop(sc, plant, record=True)
    own = tmp_path / "own"
    nhtrack.write_run(own, sc, trace_dict(rows), plant=plant)
    summ = json.loads((own / "summary.json").read_text())
    want = nhtrack.simulate(sc).summary
    # the outcome judged on the true pose, as the library's own run of the same loop
    assert summ["outcome"] == want["outcome"] and summ["integrator"]["name"] == "own_loop"
    assert summ["final_state"] == want["final_state"]
    assert abs(summ["convergence"]["final_position_error_m"]
               - want["convergence"]["final_position_error_m"]) < 1e-12
    assert abs(summ["believed"]["final_position_error_m"]
               - want["believed"]["final_position_error_m"]) < 1e-12
    header = (own / "trace.csv").read_text().splitlines()[0].split(",")
    assert header[-3:] == ["x_believed_m", "y_believed_m", "theta_believed_rad"]

    # the command reads it: replay, compare against the library's run, animate
    run_cli(cli, ["run", "circle", *[a for k, v in sets.items() for a in ("--set", f"{k}={v}")],
                  "--out", str(tmp_path / "lib"), "--no-figure", "--no-replay"], tmp_path)
    run_cli(cli, ["replay", str(own)], tmp_path)
    html = (own / "replay.html").read_text()
    assert '"xb":[' in html  # the believed pose, drawn as the "believed" ghost
    assert '"outcome":"' + want["outcome"] + '"' in html
    run_cli(cli, ["compare", str(own), str(tmp_path / "lib"), "--out", str(tmp_path / "cmp")],
            tmp_path)
    assert any((tmp_path / "cmp").iterdir())
    if shutil.which("ffmpeg"):
        run_cli(cli, ["animate", str(own), "--out", str(tmp_path / "own.gif"), "--fps", "5",
                      "--speed", "4", "--size", "320x180"], tmp_path)
        assert os.path.getsize(tmp_path / "own.gif") > 1000


def test_write_run_bad_input_names_the_field_and_writes_nothing(tmp_path):
    sc = nhtrack.load("circle", set=BASE)
    t = np.linspace(0, 1, 11)
    good = {k: np.zeros(11) for k in ["x_m", "y_m", "theta_rad", "v_m_per_s", "w_rad_per_s",
                                      "tau_right_n_m", "tau_left_n_m"]}
    good["t_s"] = t
    cases = [
        ({k: v for k, v in good.items() if k != "y_m"}, "trace.y_m"),
        ({**good, "x_mm": t}, "trace.x_mm"),
        ({**good, "v_m_per_s": t[:5]}, "trace.v_m_per_s"),
        ({**good, "t_s": t[::-1]}, "trace.t_s"),
        ({**good, "x_believed_m": t}, "trace.x_believed_m"),
    ]
    for trace, field in cases:
        with pytest.raises(nhtrack.InvalidInput) as e:
            nhtrack.write_run(tmp_path / "bad", sc, trace)
        assert e.value.field == field, str(e.value)
        assert not (tmp_path / "bad").exists()
    nhtrack.write_run(tmp_path / "ok", sc, good)  # the minimal columns are enough
    cols = (tmp_path / "ok" / "trace.csv").read_text().splitlines()[0].split(",")
    assert cols == nhtrack.trace_columns(2)
