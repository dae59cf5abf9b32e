#!/usr/bin/python3
"""Independent Python/SciPy reference of the closed loop of
"Adaptive Tracking Control of Nonholonomic Mobile Robots by Computed Torque".

Derived from the paper text and shared/paper/NOTES.md only.

State (10): [x, y, theta, v, w, M_hat, I_hat, taum_hat0, taum_hat1, taum_hat2]

Usage:
  /usr/bin/python3 bench/peer/closed_loop.py --scenario NAME|all [--rtol R] [--atol A] [--repeat K]
  /usr/bin/python3 bench/peer/closed_loop.py --selfcheck
"""
import argparse
import json
import math
import random
import statistics
import sys
import time

from math import sin, cos, sqrt, exp, atan, pi

import numpy as np
from scipy.integrate import solve_ivp

# ---------------------------------------------------------------- constants
M_TRUE = 10.0
I_TRUE = 5.0
EPS = 1.0 / 3.0
GAMMA = 0.5
T0 = 0.0


# ---------------------------------------------------------------- references
# Each reference function returns (x_r, y_r, theta_r, v_r, w_r, vdot_r, wdot_r).

def _const_ref(xr, yr, thr, vr, wr):
    val = (xr, yr, thr, vr, wr, 0.0, 0.0)

    def ref(t):
        return val
    return ref


_S2 = 1.0 / sqrt(2.0)


def ref_line(t):
    return (10.0 * t * _S2, 10.0 * t * _S2, pi / 4.0, 10.0, 0.0, 0.0, 0.0)


def ref_circle(t):
    a = 0.2 * t
    return (5.0 * sin(a), -5.0 * cos(a), a, 1.0, 0.2, 0.0, 0.0)


def ref_garage_1(t):
    return (15.0 - 3.0 * t, 4.0, pi, 3.0, 0.0, 0.0, 0.0)


def ref_garage_2(t):
    return (0.0, 4.0, pi + (t - 5.0) * pi / 10.0, 0.0, pi / 10.0, 0.0, 0.0)


def ref_garage_3(t):
    return (0.0, 4.0 - (t - 10.0), 1.5 * pi, 1.0, 0.0, 0.0, 0.0)


ref_garage_4 = _const_ref(0.0, 0.0, 1.5 * pi, 0.0, 0.0)

PA, PB, PC = 5.0, 4.0, 0.1
T_PAR = pi / (2.0 * PC)


def ref_parallel_1(t):
    a, b, c = PA, PB, PC
    ph = c * t + pi / 4.0
    sp, cp = sin(ph), cos(ph)
    s2, c2 = sin(2.0 * ph), cos(2.0 * ph)
    Q = a * a * sp * sp + b * b * c2 * c2
    rQ = sqrt(Q)
    Qd = c * (a * a * s2 - 2.0 * b * b * sin(4.0 * ph))
    P = cp * c2 + 2.0 * sp * s2
    Pd = 3.0 * c * sp * c2
    xr = 2.0 * a * cp
    yr = b * s2
    thr = pi - atan(b * c2 / (a * sp))
    vr = 2.0 * c * rQ
    wr = a * b * c * P / Q
    vdr = c * Qd / rQ
    wdr = a * b * c * (Pd * Q - P * Qd) / (Q * Q)
    return (xr, yr, thr, vr, wr, vdr, wdr)


ref_parallel_2 = _const_ref(-PA * sqrt(2.0), -PB, pi, 0.0, 0.0)

ref_regulation = _const_ref(0.0, 0.0, 0.0, 0.0, 0.0)

# name -> (init (x,y,theta,v,w), gains (k0,k1,k2,k3), duration, pieces [(t_a, t_b, ref)])
SCENARIOS = {
    "line": ((2.0, 0.0, pi, 0.0, 0.0), (4.0, 4.0, 10.0, 8.0), 30.0,
             [(0.0, 30.0, ref_line)]),
    "garage": ((17.0, 7.0, 0.0, 0.0, 0.0), (4.0, 4.0, 20.0, 10.0), 40.0,
               [(0.0, 5.0, ref_garage_1), (5.0, 10.0, ref_garage_2),
                (10.0, 14.0, ref_garage_3), (14.0, 40.0, ref_garage_4)]),
    "parallel": ((10.0, 8.0, pi, 0.0, 0.0), (0.4, 1.5, 20.0, 5.0), 40.0,
                 [(0.0, T_PAR, ref_parallel_1), (T_PAR, 40.0, ref_parallel_2)]),
    "circle": ((0.0, 0.0, 0.0, 0.0, 0.0), (4.0, 4.0, 10.0, 8.0), 30.0,
               [(0.0, 30.0, ref_circle)]),
    "regulation": ((3.0, 2.0, 0.0, 0.0, 0.0), (4.0, 4.0, 10.0, 8.0), 30.0,
                   [(0.0, 30.0, ref_regulation)]),
}
ORDER = ["line", "garage", "parallel", "circle", "regulation"]


# ---------------------------------------------------------------- controller
def virtual(t, X, Y, th, v, w, r, k0, k1):
    """Virtual control (v*, w*) of (14) and its exact time derivative along the
    true motion (pose moving with the true v, w; reference per (8); h(t)).
    Returns (v*, w*, vdot*, wdot*, cos th, sin th)."""
    xr, yr, thr, vr, wr, vdr, wdr = r
    c = cos(th)
    sn = sin(th)
    dx = xr - X
    dy = yr - Y
    x0 = thr - th                       # theta_e, not wrapped
    x1 = -sn * dx + c * dy              # y_e
    x2 = -(c * dx + sn * dy)            # -x_e
    s0 = sin(x0)
    c0 = cos(x0)
    # error dynamics along the true motion (NOTES 1)
    x0d = wr - w
    x1d = w * x2 + vr * s0
    x2d = v - w * x1 - vr * c0
    ang = t - T0
    ca = cos(ang)
    h = 1.0 + GAMMA * ca
    hd = -GAMMA * sin(ang)
    hdd = -GAMMA * ca
    G = x1 * vr * s0 - k0 * x2 * x2
    Gd = (x1d * vr * s0 + x1 * vdr * s0 + x1 * vr * c0 * x0d
          - 2.0 * k0 * x2 * x2d)
    Lam = x0 * x0 + x1 * x1 + x2 * x2
    if Lam > 0.0:
        s = sqrt(Lam)
        is_ = 1.0 / s
        sd = (x0 * x0d + x1 * x1d + x2 * x2d) * is_
        q = x1 * x0 * is_                       # x1 x0 / s
        qd = ((x1d * x0 + x1 * x0d) - q * sd) * is_
        R = x1 * G * is_                        # x1 (x1 vr sin x0 - k0 x2^2) / s
        Rd = ((x1d * G + x1 * Gd) - R * sd) * is_
    else:                                       # NOTES 6: quotients := 0 at s == 0
        s = sd = q = qd = R = Rd = 0.0
    iD = 1.0 / (1.0 + s)
    iD2 = iD * iD
    iD3 = iD2 * iD
    eh = EPS * h
    xb = x0 + eh * x1 * iD
    xbd = x0d + EPS * (hd * x1 + h * x1d) * iD - eh * x1 * sd * iD2
    al = 1.0 - eh * x2 * iD - eh * q * iD2
    ald = -EPS * ((hd * x2 + h * x2d) * iD - h * x2 * sd * iD2
                  + (hd * q + h * qd) * iD2 - 2.0 * h * q * sd * iD3)
    N = hd * x1 + h * wr * x2 + h * vr * s0
    Nd = (hdd * x1 + hd * x1d + hd * wr * x2 + h * wdr * x2 + h * wr * x2d
          + hd * vr * s0 + h * vdr * s0 + h * vr * c0 * x0d)
    be = EPS * (N * iD - h * R * iD2)
    bed = EPS * (Nd * iD - N * sd * iD2 - (hd * R + h * Rd) * iD2
                 + 2.0 * h * R * sd * iD3)
    vs = vr * c0 - k0 * x2
    vsd = vdr * c0 - vr * s0 * x0d - k0 * x2d
    ial = 1.0 / al
    ws = wr + be * ial + k1 * xb
    wsd = wdr + (bed * al - be * ald) * ial * ial + k1 * xbd
    return vs, ws, vsd, wsd, c, sn


def make_rhs(ref, gains, counter=None):
    k0, k1, k2, k3 = gains
    iM = 1.0 / M_TRUE
    iI = 1.0 / I_TRUE
    _virtual = virtual

    def rhs(t, yv):
        X, Y, th, v, w, Mh, Ih, p0, p1, p2 = yv.tolist()
        vs, ws, vsd, wsd, c, sn = _virtual(t, X, Y, th, v, w, ref(t), k0, k1)
        e1 = v - vs
        e2 = w - ws
        # tau_bar = Y Theta_hat - F taum_hat - Kp e
        tau1 = vsd * Mh - (p0 + p2) - k2 * e1
        tau2 = wsd * Ih - (p1 + p2) - k3 * e2
        # disturbance tau_l + F tau_m
        d1 = 10.0 * exp(-t) * sin(t) + sin(3.0 * t) + 10.0
        d2 = 10.0 * exp(-t * t) + cos(3.0 * t) + 10.0
        return [v * c, v * sn, w,
                (tau1 + d1) * iM, (tau2 + d2) * iI,
                -vsd * e1, -wsd * e2,
                3.0 * p1 + e1, -3.0 * p0 + e2, e1 + e2]
    return rhs


def initial_state(init):
    return np.array(list(init) + [0.0, 0.0, 0.0, 0.0, 0.0], dtype=float)


def solve(name, rtol, atol):
    init, gains, dur, pieces = SCENARIOS[name]
    y = initial_state(init)
    rhss = [make_rhs(ref, gains) for (_, _, ref) in pieces]
    nfev = 0
    t_start = time.perf_counter()
    for (ta, tb, _), f in zip(pieces, rhss):
        sol = solve_ivp(f, (ta, tb), y, method="DOP853", rtol=rtol, atol=atol,
                        dense_output=False)
        if sol.status != 0:
            raise RuntimeError("solve_ivp failed in %s on [%g, %g]: %s"
                               % (name, ta, tb, sol.message))
        nfev += sol.nfev
        y = sol.y[:, -1].copy()
    wall = time.perf_counter() - t_start
    return y, nfev, wall, dur


def run(name, rtol, atol, repeat):
    walls = []
    y = nfev = dur = None
    for _ in range(max(1, repeat)):
        y, nfev, wall, dur = solve(name, rtol, atol)
        walls.append(wall)
    return {"scenario": name, "rtol": rtol, "atol": atol,
            "final_state": [float(v) for v in y],
            "solve_wall_time_s": statistics.median(walls),
            "nfev": int(nfev), "t_end": dur}


# ---------------------------------------------------------------- self-check
def selfcheck(n_per_piece=40, seed=12345, step=1e-6):
    rng = random.Random(seed)
    max_rel = 0.0
    max_lyap = 0.0
    count = 0
    for name in ORDER:
        init, gains, dur, pieces = SCENARIOS[name]
        k0, k1, k2, k3 = gains
        for (ta, tb, ref) in pieces:
            rhs = make_rhs(ref, gains)
            for _ in range(n_per_piece):
                t = rng.uniform(ta + 1e-3, tb - 1e-3)
                xr, yr, thr = ref(t)[:3]
                X = xr + rng.uniform(-5.0, 5.0)
                Y = yr + rng.uniform(-5.0, 5.0)
                th = thr + rng.uniform(-4.0, 4.0)
                v = rng.uniform(-5.0, 5.0)
                w = rng.uniform(-3.0, 3.0)
                vs, ws, vsd, wsd, c, sn = virtual(t, X, Y, th, v, w, ref(t), k0, k1)
                if abs(v - vs) < 1e-3 or abs(w - ws) < 1e-3:
                    v += 1.0
                    w += 1.0
                    vs, ws, vsd, wsd, c, sn = virtual(t, X, Y, th, v, w, ref(t), k0, k1)
                # central difference of (v*, w*) along the true motion
                qx, qy, qt = v * c, v * sn, w
                hs = step
                p = virtual(t + hs, X + hs * qx, Y + hs * qy, th + hs * qt, v, w,
                            ref(t + hs), k0, k1)
                m = virtual(t - hs, X - hs * qx, Y - hs * qy, th - hs * qt, v, w,
                            ref(t - hs), k0, k1)
                fd_v = (p[0] - m[0]) / (2.0 * hs)
                fd_w = (p[1] - m[1]) / (2.0 * hs)
                for an, fd in ((vsd, fd_v), (wsd, fd_w)):
                    rel = abs(an - fd) / max(1.0, abs(fd))
                    max_rel = max(max_rel, rel)
                # Lyapunov identity (NOTES 9): dV/dt = -e'Kp e + e' tau_l
                Mh, Ih = rng.uniform(-20, 20), rng.uniform(-20, 20)
                ph = [rng.uniform(-20, 20) for _ in range(3)]
                yv = np.array([X, Y, th, v, w, Mh, Ih] + ph)
                dy = rhs(t, yv)
                e1, e2 = v - vs, w - ws
                de1, de2 = dy[3] - vsd, dy[4] - wsd
                tm = (sin(3 * t), cos(3 * t), 10.0)
                tmd = (3 * cos(3 * t), -3 * sin(3 * t), 0.0)
                dV = (M_TRUE * e1 * de1 + I_TRUE * e2 * de2
                      + (Mh - M_TRUE) * dy[5] + (Ih - I_TRUE) * dy[6]
                      + sum((ph[i] - tm[i]) * (dy[7 + i] - tmd[i]) for i in range(3)))
                tl1 = 10 * exp(-t) * sin(t)
                tl2 = 10 * exp(-t * t)
                pred = -k2 * e1 * e1 - k3 * e2 * e2 + e1 * tl1 + e2 * tl2
                max_lyap = max(max_lyap, abs(dV - pred) / max(1.0, abs(pred)))
                count += 1
    # value at s == 0 must be finite
    r0 = ref_line(1.0)
    z = virtual(1.0, r0[0], r0[1], r0[2], 3.0, 0.5, r0, 4.0, 4.0)
    finite0 = all(math.isfinite(u) for u in z)
    ok = max_rel <= 1e-6 and max_lyap <= 1e-9 and finite0
    print(json.dumps({"selfcheck": "x2star_dot_vs_central_fd", "samples": count,
                      "fd_step": step,
                      "max_rel_err": max_rel,
                      "lyapunov_identity_max_rel_err": max_lyap,
                      "finite_at_s0": finite0, "pass": ok}))
    return 0 if ok else 1


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scenario", choices=ORDER + ["all"])
    ap.add_argument("--rtol", type=float, default=1e-10)
    ap.add_argument("--atol", type=float, default=1e-10)
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--selfcheck", action="store_true")
    a = ap.parse_args(argv)
    if a.selfcheck:
        return selfcheck()
    if a.scenario is None:
        ap.error("--scenario or --selfcheck required")
    names = ORDER if a.scenario == "all" else [a.scenario]
    for nm in names:
        print(json.dumps(run(nm, a.rtol, a.atol, a.repeat)), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
