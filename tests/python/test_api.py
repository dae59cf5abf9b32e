"""The Python API: scenarios, the step API against closed forms, errors, plot and pandas."""
import math
import os
import sys

import numpy as np
import pytest

import nhtrack
from conftest import SOURCE_DIR

PIECEWISE = """
name: pw
duration_s: 12
reference:
  type: piecewise
  pieces:
    - {type: line, duration_s: 3, x0_m: 0, y0_m: 0, heading_rad: 0, speed_m_per_s: 1}
    - {type: arc, duration_s: pi, center_x_m: 3, center_y_m: 2, radius_m: 2, speed_m_per_s: 1,
       direction: ccw, theta0_rad: 0}
    - {type: hold, x_m: 5, y_m: 2, theta_rad: pi/2}
initial_state: {x_m: 0, y_m: 0, theta_rad: 0, v_m_per_s: 0, w_rad_per_s: 0}
"""


def test_scenarios_are_the_builtin_files():
    names = nhtrack.scenarios()
    assert {"line", "garage", "parallel", "circle", "regulation"} <= set(names)
    for n in names:
        assert nhtrack.load(n).name == n


def test_to_yaml_round_trips_and_to_dict_has_its_keys():
    sc = nhtrack.load("parallel", set={"robot.mass_kg": 12.5, "torque_controller.kp": [30, 5]})
    again = nhtrack.load_text(sc.to_yaml(), "again")
    assert again.to_yaml() == sc.to_yaml()
    d = sc.to_dict()
    assert d["name"] == "parallel"
    assert d["robot"]["mass_kg"] == 12.5 and isinstance(d["robot"]["mass_kg"], float)
    assert d["torque_controller"]["kp"] == [[30, 0], [0, 5]]
    assert d["torque_controller"]["adaptive"] is True
    assert d["control"]["rate_hz"] == "continuous"
    assert d["integrator"]["rtol"] == 1e-8
    assert sc.number("robot.mass_kg") == 12.5
    # a loaded scenario takes further overrides on a copy
    heavier = nhtrack.load(sc, set={"robot.mass_kg": 20})
    assert heavier.number("robot.mass_kg") == 20 and sc.number("robot.mass_kg") == 12.5


def expect_consistent(ref, t, h=1e-5):
    """(8) and the rates of v_r, w_r by central differences (a test oracle only)."""
    s, p, m = ref.sample(t), ref.sample(t + h), ref.sample(t - h)
    tol = 1e-6 * (1 + abs(s.v) + abs(s.w))
    assert (p.x - m.x) / (2 * h) == pytest.approx(s.v * math.cos(s.theta), abs=tol)
    assert (p.y - m.y) / (2 * h) == pytest.approx(s.v * math.sin(s.theta), abs=tol)
    assert (p.theta - m.theta) / (2 * h) == pytest.approx(s.w, abs=tol)
    assert (p.v - m.v) / (2 * h) == pytest.approx(s.v_dot, abs=tol)
    assert (p.w - m.w) / (2 * h) == pytest.approx(s.w_dot, abs=tol)


def test_reference_sample_for_every_reference_type():
    # parallel parking (NOTES item 14): starts at (a sqrt2, b) with phi = pi/4, ends at rest
    a, b, c = 5.0, 4.0, 0.1
    par = nhtrack.load("parallel").reference()
    s0 = par.sample(0.0)
    assert (s0.x, s0.y) == pytest.approx((a * math.sqrt(2), b), abs=1e-12)
    assert s0.v == pytest.approx(2 * c * math.sqrt(a**2 * 0.5 + 0), abs=1e-12)
    assert par.rest_time_s == pytest.approx(math.pi / (2 * c), abs=1e-12)
    end = par.sample(20.0)
    assert (end.x, end.y, end.theta, end.v, end.w) == pytest.approx((-a * math.sqrt(2), -b, math.pi, 0, 0), abs=1e-12)
    expect_consistent(par, 7.3)
    # garage (Case 2): Line (15, 4, pi, 3) then a turn at (0, 4), a line down, a hold at the origin
    gar = nhtrack.load("garage").reference()
    assert gar.breakpoints == [5.0, 10.0, 14.0]
    assert gar.sample(2.0)[:5] == pytest.approx((15 - 6, 4, math.pi, 3, 0), abs=1e-12)
    assert gar.sample(7.0).w == pytest.approx(math.pi / 10, abs=1e-15)
    assert gar.sample(20.0)[:3] == pytest.approx((0, 0, 3 * math.pi / 2), abs=1e-12)
    # line (Case 1): 10 t / sqrt 2 on both axes
    line = nhtrack.load("line").reference()
    assert line.sample(3.0)[:4] == pytest.approx((30 / math.sqrt(2), 30 / math.sqrt(2), math.pi / 4, 10), abs=1e-12)
    # fixed pose
    reg = nhtrack.load("regulation").reference()
    assert reg.sample(0.0)[3:] == (0.0, 0.0, 0.0, 0.0) and reg.rest_time_s == 0.0
    # piecewise: the arc piece, centre (3, 2), radius 2, from (3, 0)
    pw = nhtrack.load_text(PIECEWISE, "pw.yaml").reference()
    assert pw.num_pieces == 3 and pw.piece_at(4.0) == 1
    s = pw.sample(3.0 + 1.0)
    assert (s.x, s.y, s.theta) == pytest.approx((3 + 2 * math.sin(0.5), 2 - 2 * math.cos(0.5), 0.5), abs=1e-12)
    expect_consistent(pw, 4.0)
    # the static constructors give the same references as the scenarios
    circ = nhtrack.Reference.circle()
    assert circ.sample(7.7) == nhtrack.load("circle").reference().sample(7.7)
    assert nhtrack.Reference.garage().sample(11.0) == gar.sample(11.0)
    assert nhtrack.Reference.parallel_parking().sample(3.0) == par.sample(3.0)
    # vectorized, named like trace.csv's columns
    t = np.linspace(0, 30, 7)
    cols = circ.samples(t)
    np.testing.assert_allclose(cols["x_r_m"], 5 * np.sin(0.2 * t), rtol=0, atol=1e-12)
    np.testing.assert_allclose(cols["theta_r_rad"], 0.2 * t, rtol=0, atol=1e-12)


MANEUVER = """
name: mv
duration_s: 30
reference: {type: maneuver, planner: reeds_shepp, start: [0, 0, 0], goal: [3, 1, 0], turning_radius_m: 1}
initial_state: {x_m: 0, y_m: 0, theta_rad: 0, v_m_per_s: 0, w_rad_per_s: 0}
"""


def test_reference_sample_for_the_own_trajectory_types():
    # expression (built-in figure_eight): x_r = 2 sin(t/2), y_r = sin t
    fig8 = nhtrack.load("figure_eight").reference()
    for t in (0.0, 1.0, 7.3):
        s = fig8.sample(t)
        dx, dy = math.cos(t / 2), math.cos(t)
        assert (s.x, s.y) == pytest.approx((2 * math.sin(t / 2), math.sin(t)), abs=1e-12)
        assert s.v == pytest.approx(math.hypot(dx, dy), abs=1e-12)
        assert math.cos(s.theta) == pytest.approx(dx / math.hypot(dx, dy), abs=1e-12)
    expect_consistent(fig8, 2.2)
    # samples: the same curve sampled at 20 Hz (tests/data), through a quintic spline
    smp = nhtrack.load(os.path.join(SOURCE_DIR, "tests", "data", "figure_eight_samples.yaml")).reference()
    for t in (1.0, 7.3, 20.0):
        a, b = smp.sample(t), fig8.sample(t)
        assert (a.x, a.y, a.v) == pytest.approx((b.x, b.y, b.v), abs=1e-5), t
    expect_consistent(smp, 7.3)
    # waypoints (built-in waypoints_loop): from rest at the first point to rest at the last
    wp = nhtrack.load("waypoints_loop").reference()
    s0, end = wp.sample(0.0), wp.sample(wp.rest_time_s + 1.0)
    assert (s0.x, s0.y, s0.theta, s0.v) == pytest.approx((0, 0, 0, 0), abs=1e-12)
    assert (end.x, end.y, end.v, end.w) == pytest.approx((0, 0, 0, 0), abs=1e-9)
    assert 0 < wp.rest_time_s < math.inf
    expect_consistent(wp, wp.rest_time_s / 3)
    # maneuver: a Reeds-Shepp path from start to goal, then a hold at the goal
    mv = nhtrack.load_text(MANEUVER, "mv.yaml").reference()
    assert mv.sample(0.0)[:4] == pytest.approx((0, 0, 0, 0), abs=1e-12)
    assert mv.sample(mv.rest_time_s)[:5] == pytest.approx((3, 1, 0, 0, 0), abs=1e-9)
    assert mv.num_pieces >= 2
    expect_consistent(mv, mv.rest_time_s / 2)


def test_polar_and_handover_controllers():
    q, x2 = (0.0, 0.0, 0.2), (0.1, 0.0)
    goal = nhtrack.ReferenceSample(x=2.0, y=0.5, theta=0.0)
    e = nhtrack.tracking_error(q, goal)
    polar = nhtrack.PolarVelocityController(k_rho_per_s=0.5, k_alpha_per_s=1.5, h=1.0,
                                            regularization_m=0.0, direction="forward")
    v, w, _, _ = polar.compute(0.0, q, x2, goal)
    assert v == pytest.approx(0.5 * e.x_e, abs=1e-15)  # v* = k_rho x_e
    i = polar.internals(q, goal)
    alpha = math.atan2(e.y_e, e.x_e)
    theta_a = nhtrack.wrap_angle(alpha - e.theta_e)
    sinc = math.sin(2 * alpha) / (2 * alpha)
    assert i["rho"] == pytest.approx(math.hypot(e.x_e, e.y_e), abs=1e-15)
    assert (i["alpha"], i["theta_a"], i["direction"]) == pytest.approx((alpha, theta_a, 1.0), abs=1e-15)
    assert w == pytest.approx(1.5 * alpha + 0.5 * sinc * (alpha + 1.0 * theta_a), abs=1e-14)
    assert nhtrack.PolarVelocityController(bandwidth_rad_per_s=0.3).params["k_alpha_per_s"] == 1.2
    with pytest.raises(nhtrack.InvalidInput, match="must be forward, reverse or auto"):
        nhtrack.PolarVelocityController(direction="sideways")
    paper = nhtrack.PaperVelocityController()
    ho = nhtrack.HandoverVelocityController(paper, polar, rest_time_s=10.0, delay_s=1.0, blend_s=2.0)
    assert (ho.start_s, ho.end_s) == (11.0, 13.0)
    assert ho.compute(10.5, q, x2, goal) == paper.compute(10.5, q, x2, goal)
    assert ho.compute(13.5, q, x2, goal) == polar.compute(13.5, q, x2, goal)
    sc = nhtrack.load("parallel", set={"velocity_controller.final_approach": "polar"})
    assert isinstance(sc.velocity_controller(), nhtrack.HandoverVelocityController)
    assert isinstance(nhtrack.load("regulation", set={"velocity_controller.type": "polar"})
                      .velocity_controller(), nhtrack.PolarVelocityController)
    with pytest.raises(TypeError, match="primary must be"):
        nhtrack.HandoverVelocityController(polar, polar, 1.0)


def test_shuffle_law_from_python():
    """The heading-bounded shuffle (max_heading_rad > 0) is the same controller as the scenario's:
    park_parallel's own, and one built from its parameters, give the same commands; inside the
    band it only regulates x_g and the heading (v* = -k_rho x_g, w* = -k_alpha psi)."""
    sc = nhtrack.load("park_parallel", set={"velocity_controller.type": "polar"})
    own = sc.velocity_controller()
    p = own.params
    assert (p["max_heading_rad"], p["shuffle_period_s"], p["lateral_tolerance_m"]) == (0.18, 5.0, 0.003)
    built = nhtrack.PolarVelocityController(
        k_rho_per_s=p["k_rho_per_s"], k_alpha_per_s=p["k_alpha_per_s"], h=p["h"],
        regularization_m=p["regularization_m"], direction=p["direction"],
        max_heading_rad=p["max_heading_rad"], shuffle_period_s=p["shuffle_period_s"],
        lateral_tolerance_m=p["lateral_tolerance_m"])
    goal = nhtrack.ReferenceSample(x=1.0, y=-2.0, theta=0.0)
    for q in [(1.05, -1.98, 0.03), (1.01, -2.001, -0.02), (0.9, -2.1, 0.1)]:
        assert built.compute(2.3, q, (0.01, 0.0), goal) == own.compute(2.3, q, (0.01, 0.0), goal)
    # 1 mm abeam, inside the 3 mm band: x_g = 0.02, psi = 0.01 (goal heading 0)
    v, w = built.command(2.3, (1.02, -2.001, 0.01), goal)
    assert v == pytest.approx(-p["k_rho_per_s"] * 0.02, abs=1e-12)
    assert w == pytest.approx(-p["k_alpha_per_s"] * 0.01, abs=1e-12)
    # the band defaults to regularization_m
    assert nhtrack.PolarVelocityController(max_heading_rad=0.1, regularization_m=0.004).params[
        "lateral_tolerance_m"] == 0.004
    with pytest.raises(nhtrack.InvalidInput) as e:
        nhtrack.PolarVelocityController(max_heading_rad=0.1, lateral_tolerance_m=-1.0)
    assert str(e.value) == "lateral_tolerance_m: -1: must be finite and >= 0"
    with pytest.raises(nhtrack.InvalidInput) as e:
        nhtrack.PolarVelocityController(max_heading_rad=2.0)
    assert "max_heading_rad: 2: must be in [0, pi/2) (0 = off)" in str(e.value)


def test_torque_bandwidth_gains_and_projection():
    c = nhtrack.AdaptiveTorqueController(bandwidth_rad_per_s=2.0, nominal_mass_kg=12.0,
                                         nominal_yaw_inertia_kg_m2=6.0)
    np.testing.assert_array_equal(c.kp, np.diag([24.0, 12.0]))  # omega diag(M_nom, I_nom)
    with pytest.raises(nhtrack.InvalidInput, match="^torque_controller.bandwidth_rad_per_s: 2: cannot"):
        nhtrack.AdaptiveTorqueController(kp=[1, 1], bandwidth_rad_per_s=2.0, nominal_mass_kg=1.0,
                                         nominal_yaw_inertia_kg_m2=1.0)
    with pytest.raises(nhtrack.InvalidInput, match="^torque_controller"):
        nhtrack.AdaptiveTorqueController(bandwidth_rad_per_s=2.0)  # nominals missing
    box = nhtrack.AdaptiveTorqueController(theta_hat0=[5, 3], projection=True,
                                           projection_mass_kg=[2, 20], projection_yaw_inertia_kg_m2=[1, 10])
    assert box.projection
    np.testing.assert_array_equal(box.clamp_to_box([30.0, 0.5]), [20.0, 1.0])
    np.testing.assert_array_equal(nhtrack.AdaptiveTorqueController().clamp_to_box([30.0, 0.5]), [30.0, 0.5])
    # at the upper bound with a rate pushing out, (19) is projected to zero for M_hat
    cmd = nhtrack.VelocityCommand(1.0, 0.0, 2.0, 0.0)
    y = box.regressor((0.0, 0.0), cmd)
    e = np.array([-1.0, 0.0])  # x2 - x2*: raw rate -Gamma^-1 Y^T e = (+2, 0)
    assert box.rates(y, e, [20.0, 3.0], [0, 0, 0])[0][0] == 0.0
    assert box.rates(y, e, [10.0, 3.0], [0, 0, 0])[0][0] == pytest.approx(2.0)


def test_tracking_error_and_wheel_map_closed_forms():
    q, r = nhtrack.Pose(1.0, 2.0, 0.3), nhtrack.ReferenceSample(x=2.0, y=1.5, theta=1.0)
    e = nhtrack.tracking_error(q, r)
    dx, dy = 1.0, -0.5
    assert e == pytest.approx((math.cos(0.3) * dx + math.sin(0.3) * dy,
                               -math.sin(0.3) * dx + math.cos(0.3) * dy, 0.7), abs=1e-15)
    rob = nhtrack.Robot(wheel_radius_m=0.2, half_track_m=0.5)
    w = rob.wheel_torques([10.0, 4.0])  # (22): (r/2)(F +- T/R)
    assert w == pytest.approx((0.1 * (10 + 8), 0.1 * (10 - 8)), abs=1e-15)
    np.testing.assert_allclose(rob.generalized(w), [10.0, 4.0], rtol=1e-15)
    sat, tb, wl = rob.saturate(np.array([10.0, 4.0]), 1.0)
    assert sat and wl == pytest.approx((1.0, 0.2), abs=1e-15) and tb == pytest.approx([(1.0 + 0.2) / 0.2, 0.5 * (1.0 - 0.2) / 0.2])
    # (6): (tau + d - G) / Mbar with viscous friction
    rob = nhtrack.Robot(mass_kg=4.0, yaw_inertia_kg_m2=2.0, friction_v_n_s_per_m=1.0, friction_w_n_m_s=0.5)
    np.testing.assert_allclose(rob.velocity_rate((2.0, 1.0), (8.0, 3.0), (1.0, -1.0)),
                               [(8 + 1 - 2) / 4, (3 - 1 - 0.5) / 2], rtol=1e-15)
    assert nhtrack.pose_rate((0, 0, math.pi / 2), (2.0, 0.5)) == pytest.approx((0, 2, 0.5), abs=1e-15)
    assert nhtrack.wrap_angle(3 * math.pi / 2) == pytest.approx(-math.pi / 2)


def test_velocity_controllers_closed_forms():
    q, x2 = (0.3, -0.2, 0.1), (0.5, 0.1)
    r = nhtrack.ReferenceSample(1.0, 0.5, 0.4, 1.2, 0.3, 0.0, 0.0)
    e = nhtrack.tracking_error(q, r)
    k = nhtrack.KanayamaVelocityController(kx_per_s=2.0, ky_per_m2=3.0, ktheta_per_m=4.0)
    cmd = k.compute(1.0, q, x2, r)
    assert cmd.v == pytest.approx(1.2 * math.cos(e.theta_e) + 2.0 * e.x_e, abs=1e-14)
    assert cmd.w == pytest.approx(0.3 + 1.2 * (3.0 * e.y_e + 4.0 * math.sin(e.theta_e)), abs=1e-14)
    p = nhtrack.PaperVelocityController(k0_per_s=3.0, k1_per_s=2.0, epsilon=0.25, gamma=0.4, t0_s=0.5)
    cmd = p.compute(1.0, q, x2, r)
    v, w, v_dot, w_dot = cmd
    i = p.internals(1.0, q, r)
    assert (i["x0"], i["x1"], i["x2"]) == pytest.approx((e.theta_e, e.y_e, -e.x_e), abs=1e-15)
    assert i["h"] == pytest.approx(1 + 0.4 * math.cos(1.0 - 0.5), abs=1e-15)
    assert v == pytest.approx(-3.0 * i["x2"] + 1.2 * math.cos(i["x0"]), abs=1e-14)  # (14a)
    assert w == pytest.approx(0.3 + i["beta"] / i["alpha"] + 2.0 * i["xbar0"], abs=1e-14)  # (14b)
    assert p.command(1.0, q, r) == pytest.approx((v, w), abs=0)
    # the rate along the true motion, by central differences of x2* (test oracle)
    h = 1e-6

    def at(t):
        qq = (q[0] + (t - 1) * x2[0] * math.cos(q[2]), q[1] + (t - 1) * x2[0] * math.sin(q[2]),
              q[2] + (t - 1) * x2[1])
        rr = nhtrack.ReferenceSample(r.x + (t - 1) * r.v * math.cos(r.theta),
                                     r.y + (t - 1) * r.v * math.sin(r.theta),
                                     r.theta + (t - 1) * r.w, r.v, r.w)
        return p.command(t, qq, rr)
    a, b = at(1 + h), at(1 - h)
    assert (a.v - b.v) / (2 * h) == pytest.approx(v_dot, abs=1e-6)
    assert (a.w - b.w) / (2 * h) == pytest.approx(w_dot, abs=1e-6)
    assert nhtrack.load("line").velocity_controller().params == {
        "k0_per_s": 4.0, "k1_per_s": 4.0, "epsilon": 1 / 3, "gamma": 0.5, "t0_s": 0.0}


def test_torque_controller_closed_forms():
    kp = np.diag([10.0, 8.0])
    c = nhtrack.AdaptiveTorqueController(kp=[10.0, 8.0], gamma=[2.0, 4.0])
    x2, cmd = (0.4, 0.1), nhtrack.VelocityCommand(0.5, 0.3, 1.5, -0.7)
    th, tm = np.array([9.0, 4.0]), np.array([0.1, 0.9, 10.0])
    out = c.compute(x2, cmd, th, tm)
    y = c.regressor(x2, cmd)
    np.testing.assert_array_equal(y, [[1.5, 0, 0, 0], [0, -0.7, 0, 0]])  # p = 2: no friction columns
    e = np.array(x2) - [0.5, 0.3]
    f = np.array([[1, 0, 1], [0, 1, 1]])
    big_e = np.array([[0, 3, 0], [-3, 0, 0], [0, 0, 0]])
    np.testing.assert_allclose(out.tau_bar, y[:, :2] @ th - f @ tm - kp @ e, rtol=1e-14)  # (18)
    np.testing.assert_allclose(out.theta_hat_dot, np.r_[-(y[:, :2].T @ e) / [2.0, 4.0], 0, 0], rtol=1e-14)  # (19)
    np.testing.assert_allclose(out.tau_m_hat_dot, big_e @ tm + f.T @ e, rtol=1e-14)  # (20), P = I
    thd, tmd = c.rates(y, e, th, tm)
    np.testing.assert_allclose(thd, out.theta_hat_dot, rtol=1e-15)
    np.testing.assert_allclose(tmd, out.tau_m_hat_dot, rtol=1e-15)
    # theta_hat of 4 entries (as in a 12-entry state vector) is accepted too
    assert np.array_equal(c.compute(x2, cmd, np.r_[th, 0, 0], tm).tau_bar, out.tau_bar)
    sc = nhtrack.load("circle", set={"torque_controller.theta_hat0": [9, 4]})
    np.testing.assert_array_equal(sc.torque_controller().theta_hat0, [9.0, 4.0])
    d = sc.disturbance()
    np.testing.assert_allclose(d.tau_bar_d(0.7), d.tau_l(0.7) + f @ d.tau_m(0.7), rtol=1e-14)
    np.testing.assert_array_equal(d.internal_model_e, big_e)



def test_four_state_internal_model_closed_forms():
    """torque_controller.e 4x4: (18) and (20) with one constant per channel (F 2x4, P 4x4)."""
    big_e = np.array([[0, 3, 0, 0], [-3, 0, 0, 0], [0, 0, 0, 0], [0, 0, 0, 0]])
    f = np.array([[1, 0, 1, 0], [0, 1, 0, 1]])
    p = np.array([1.0, 1.0, 2.0, 4.0])
    c = nhtrack.AdaptiveTorqueController(e=big_e, f=f, p=p, tau_m_hat0=[0, 0, 1, 2])
    np.testing.assert_array_equal(c.tau_m_hat0, [0, 0, 1, 2])
    x2, cmd = (0.4, 0.1), nhtrack.VelocityCommand(0.5, 0.3, 1.5, -0.7)
    th, tm = np.array([9.0, 4.0]), np.array([0.1, 0.9, 8.0, 9.0])
    out = c.compute(x2, cmd, th, tm)
    e = np.array(x2) - [0.5, 0.3]
    y = c.regressor(x2, cmd)
    np.testing.assert_allclose(out.tau_bar, y[:, :2] @ th - f @ tm - np.diag([10.0, 8.0]) @ e, rtol=1e-14)
    np.testing.assert_allclose(out.tau_m_hat_dot, big_e @ tm + (f.T @ e) / p, rtol=1e-14)
    assert len(out.tau_m_hat_dot) == 4
    with pytest.raises(nhtrack.InvalidInput, match=r"^torque_controller.f: None: is required when e is not 3x3"):
        nhtrack.AdaptiveTorqueController(e=big_e)
    with pytest.raises(nhtrack.InvalidInput, match=r"^tau_m_hat: .*must be a vector of 4 numbers$"):
        c.compute(x2, cmd, th, [0, 0, 0])
    # a run with it has tau_m_hat_3 in its trace
    sc = nhtrack.load("circle", set={"duration_s": 1, "torque_controller": {
        "e": big_e.tolist(), "f": f.tolist(), "p": [1, 1, 1, 1], "tau_m_hat0": [0, 0, 0, 0]}})
    r = nhtrack.simulate(sc)
    assert "tau_m_hat_3" in r.trace and len(r.summary["final_tau_m_hat"]) == 4
    assert "tau_m_hat_3" in nhtrack.trace_columns(2, 4) and "tau_m_hat_3" not in nhtrack.trace_columns(2)

def test_bad_parameters_raise_invalid_input():
    with pytest.raises(nhtrack.InvalidInput, match=r"velocity_controller.epsilon: 0.6: .* must be < 8/9"):
        nhtrack.PaperVelocityController(epsilon=0.6)
    with pytest.raises(nhtrack.InvalidInput, match=r"^robot.mass_kg: -1: must be finite and > 0$"):
        nhtrack.Robot(mass_kg=-1)
    with pytest.raises(nhtrack.InvalidInput, match=r"^torque_controller.kp: "):
        nhtrack.AdaptiveTorqueController(kp=[[10, 1], [0, 8]])  # not symmetric
    with pytest.raises(nhtrack.InvalidInput, match=r"^torque_controller.kp: .*must be a 2x2 matrix or its diagonal$"):
        nhtrack.AdaptiveTorqueController(kp=[1, 2, 3])
    c = nhtrack.AdaptiveTorqueController()
    with pytest.raises(nhtrack.InvalidInput, match=r"^theta_hat: .*must be a vector of 2 or 4 numbers$"):
        c.compute((0, 0), nhtrack.VelocityCommand(), [1, 2, 3], [0, 0, 0])
    with pytest.raises(TypeError):
        nhtrack.PaperVelocityController().compute(0.0, (1, 2), (0, 0), nhtrack.ReferenceSample())
    with pytest.raises(TypeError, match="set must be a dict"):
        nhtrack.load("circle", set=["robot.mass_kg=3"])
    with pytest.raises(TypeError, match=r"set: robot.mass_kg: a object cannot be written"):
        nhtrack.load("circle", set={"robot.mass_kg": object()})


def test_help_documents_the_api():
    import pydoc
    text = pydoc.render_doc(nhtrack, renderer=pydoc.plaintext)
    for name in ("load(", "simulate(", "sweep(", "plot(", "class PaperVelocityController",
                 "class AdaptiveTorqueController", "class Reference", "class Pose", "class InvalidInput",
                 "compute(", "tau_right_n_m"):
        assert name in text, name


def test_plot_draws_four_panels(tmp_path):
    r = nhtrack.simulate("circle")
    fig = nhtrack.plot(r, path=str(tmp_path / "f.png"))
    assert len(fig.axes) == 4
    assert [a.get_title()[:3] for a in fig.axes] == ["(a)", "(b)", "(c)", "(d)"]
    assert (tmp_path / "f.png").stat().st_size > 10000
    x, y = fig.axes[0].lines[1].get_data()
    np.testing.assert_array_equal(x, r.trace["x_m"])


def test_to_pandas():
    r = nhtrack.simulate("line")
    df = r.to_pandas()
    assert list(df.columns) == list(r.trace) and len(df) == len(r.trace["t_s"])
    np.testing.assert_array_equal(df["x_e_m"].to_numpy(), r.trace["x_e_m"])


@pytest.mark.parametrize("module,call", [("matplotlib", lambda r: nhtrack.plot(r)),
                                         ("pandas", lambda r: r.to_pandas())])
def test_optional_dependencies_missing_say_how_to_install(module, call, monkeypatch):
    r = nhtrack.simulate("line")
    for m in list(sys.modules):
        if m == module or m.startswith(module + "."):
            monkeypatch.delitem(sys.modules, m)
    monkeypatch.setitem(sys.modules, module, None)  # import fails
    with pytest.raises(ImportError, match=f"apt-get install python3-{module}"):
        call(r)


def test_type_stubs_name_everything_the_module_has():
    import os
    import re
    from nhtrack import _nhtrack
    stub = open(os.path.join(os.path.dirname(nhtrack.__file__), "_nhtrack.pyi")).read()
    stubbed = set(re.findall(r"^(?:class|def) (\w+)", stub, flags=re.M))
    public = {n for n in dir(_nhtrack) if not n.startswith("__")}
    assert public - stubbed == set(), "in the module, not in _nhtrack.pyi"
    assert stubbed - public - {"VelocityController"} == set(), "in _nhtrack.pyi, not in the module"
    for cls in ("Reference", "AdaptiveTorqueController", "Robot", "Disturbance", "Scenario",
                "PaperVelocityController", "KanayamaVelocityController", "PolarVelocityController",
                "HandoverVelocityController"):
        body = re.search(rf"^class {cls}[:(].*?(?=^class |\Z)", stub, flags=re.M | re.S).group(0)
        methods = set(re.findall(r"def (\w+)", body)) | set(re.findall(r"^    (\w+):", body, flags=re.M))
        have = {n for n in dir(getattr(_nhtrack, cls)) if not n.startswith("_")}
        assert have - methods == set(), f"{cls}: missing in the stub"


def test_saturate_rejects_negative_and_nan_limits():
    rob = nhtrack.load("circle").robot()
    for bad in (-1.0, float("nan")):
        with pytest.raises(nhtrack.InvalidInput, match=r"^limit_n_m: (-1|nan): must be >= 0 \(inf: unlimited\)$"):
            rob.saturate([10.0, 4.0], bad)
    sat, _, _ = rob.saturate([10.0, 4.0], float("inf"))
    assert not sat


def test_objects_print_their_parameters():
    sc = nhtrack.load("circle")
    assert repr(sc.velocity_controller()) == ("PaperVelocityController(k0_per_s=4.0, k1_per_s=4.0, "
                                              "epsilon=0.3333333333333333, gamma=0.5, t0_s=0.0)")
    assert repr(sc.torque_controller()).startswith("AdaptiveTorqueController(adaptive=True, num_params=2, ")
    assert repr(sc.disturbance()).startswith("Disturbance(tau_m(0)=[")
    for obj in (sc.velocity_controller(), sc.torque_controller(), sc.disturbance(), sc.robot(), sc.reference()):
        assert " object at 0x" not in repr(obj), repr(obj)


def test_sample_far_ahead_returns_fast_or_raises(tmp_path):
    # Reference.sample(1e17) hung; a built-in returns at once, an expression raises past its table
    import time
    (tmp_path / "e.yaml").write_text(
        "name: e\nduration_s: 5\nreference: {type: expression, x: t, y: 0.5*t}\n"
        "initial_state: {x_m: 0, y_m: 0, theta_rad: 0, v_m_per_s: 0, w_rad_per_s: 0}\n")
    for src in ("circle", str(tmp_path / "e.yaml")):
        ref = nhtrack.load(src).reference()
        t0 = time.perf_counter()
        try:
            ref.sample(1e17)
        except nhtrack.InvalidInput as e:
            assert "t_s: 1e+17: is past the expression's heading table" in str(e), str(e)
        assert time.perf_counter() - t0 < 1.0, src
