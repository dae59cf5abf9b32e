"""nhtrack.Controller (issue 30): a Python loop of the library's controller on nhtrack.Plant is
simulate(), bit for bit, with every option of field_circle (robust laws, wheel friction, the
exact hold, the regressor low-pass, fused sensing, latency, lag, friction) and on MuJoCo; the
state carries a run's estimates to the next; bad measurements raise InvalidInput."""
import math

import numpy as np
import pytest

import nhtrack


def loop(sc, plant, ctl):
    m = plant.measurement
    while True:
        u = ctl.update(m)
        if plant.done:
            return
        m = plant.step(u)


def final(plant, ctl):
    t = plant.truth
    s = ctl.state
    return np.array([t.pose.x, t.pose.y, t.pose.theta, t.velocity.v, t.velocity.w,
                     *s["theta_hat"], *s["tau_m_hat"]])


def summary_final(summary):
    # final_state: x, y, theta, v, w, theta_hat (4), tau_m_hat (4)
    return np.array(summary["final_state"])


@pytest.mark.parametrize("name,sets", [
    ("field_circle", {"duration_s": 20.0}),
    ("circle", {"control.rate_hz": 100, "duration_s": 10.0, "actuator_limits.wheel_torque_n_m": 2.0,
                "actuator.torque_resolution_n_m": 0.01, "control.estimator_update": "euler"}),
])
def test_python_loop_of_the_controller_is_simulate_bit_for_bit(name, sets):
    sc = nhtrack.load(name, set=sets)
    want = nhtrack.simulate(sc, trace=False).summary
    plant = nhtrack.Plant(sc)
    ctl = nhtrack.Controller(sc, plant_torque_limit_n_m=plant.torque_limit_n_m)
    loop(sc, plant, ctl)
    ref = summary_final(want)
    got = final(plant, ctl)[:len(ref)]  # 12 entries (13 with q = 4)
    assert np.array_equal(got, ref), f"differ by {np.abs(got - ref).max():.3e}"


@pytest.mark.skipif(not nhtrack.have_mujoco(), reason="built without MuJoCo")
def test_python_loop_on_mujoco_is_simulate():
    sc = nhtrack.load("circle", set={"control.rate_hz": 500, "duration_s": 2.0,
                                     "actuator.viscous_friction_n_m_s": 0.01}, plant="mujoco")
    want = nhtrack.simulate(sc, trace=False).summary
    plant = nhtrack.Plant(sc)
    ctl = nhtrack.Controller(sc, plant_torque_limit_n_m=plant.torque_limit_n_m)
    loop(sc, plant, ctl)
    ref = summary_final(want)
    assert np.array_equal(final(plant, ctl)[:len(ref)], ref)


def test_the_field_options_build_in_python():
    # issue 30: torque_controller() lacked the robot's geometry that wheel friction needs
    sc = nhtrack.load("field_circle")
    assert sc.torque_controller().num_params == 4
    ctl = nhtrack.Controller("field_circle")
    assert math.isinf(ctl.torque_limit_n_m) or ctl.torque_limit_n_m > 0


def test_state_carries_the_estimates_to_the_next_run():
    sc = nhtrack.load("field_circle", set={"duration_s": 3.0})
    plant = nhtrack.Plant(sc)
    ctl = nhtrack.Controller(sc)
    loop(sc, plant, ctl)
    s = ctl.state
    assert s["started"] and s["theta_hat"][0] != sc.torque_controller().theta_hat0[0]
    again = nhtrack.Controller(sc)
    again.set_state({"theta_hat": s["theta_hat"], "tau_m_hat": s["tau_m_hat"]})
    assert np.array_equal(again.state["theta_hat"], s["theta_hat"])
    assert not again.state["started"]  # a new run: its first update is a first one
    text = ctl.state_text
    third = nhtrack.Controller(sc)
    third.set_state_text(text)
    assert third.state_text == text
    with pytest.raises(nhtrack.InvalidInput) as e:
        third.set_state({"theta_hatt": [1, 2, 3, 4]})
    assert str(e.value) == "state.theta_hatt: theta_hatt: unknown key"


def test_bad_measurements_and_scenarios_raise_invalid_input():
    with pytest.raises(nhtrack.InvalidInput) as e:
        nhtrack.Controller("circle")  # continuous: no control rate
    assert e.value.field == "control.rate_hz"
    ctl = nhtrack.Controller("circle", set={"control.rate_hz": 100})
    m = nhtrack.Plant("circle", set={"control.rate_hz": 100}).measurement
    u = ctl.update(m)
    assert len(u) == 2 and all(math.isfinite(x) for x in u)
    with pytest.raises(nhtrack.InvalidInput) as e:
        ctl.update(m)  # the same time again
    assert e.value.field == "measurement" and "after the last update's 0 s" in str(e.value)
    with pytest.raises(nhtrack.InvalidInput) as e:
        ctl.update(object())
    assert "has no attribute t_s" in str(e.value)
