#!/usr/bin/python3
"""Writes scenarios/excite.csv, the reference of the built-in scenario `excite`.

v(t) [m/s] and w(t) [rad/s] are sums of three sines each, with distinct, incommensurate
frequencies [rad/s], each starting at zero (the robot starts at rest):
  v(t) = sum_k A_k sin(a_k t),  w(t) = sum_k B_k sin(b_k t).
v changes sign (forward and reverse), so the wheels' Coulomb friction changes sign and its
level separates from the viscous term; dv/dt and dw/dt excite M and I independently (the
right and left wheels' torques are their sum and difference). Over the last 5 s both fade
to rest with g(t) = sin(pi (120 s - t) / 10 s), so that the reference ends at rest (v and w
linear in the time left, as at a cusp, so that the heading stays defined there).
Each sign change of v (a cusp of the path) gets a row of its own with v = 0, found by
bisection, so that the samples reader splits the path there (docs/scenarios.md, samples).
The pose x' = v cos(theta), y' = v sin(theta), theta' = w is integrated by classical RK4
at 1 ms and written every 0.02 s, 0 to 120 s.

Usage: /usr/bin/python3 scripts/make_excite.py [OUT.csv] [--speed-scale K] [--turn-scale K]
       [--frequency-scale K]
(default scenarios/excite.csv, every scale 1). The scales multiply the amplitudes of v, of w,
and every frequency (so the accelerations by the amplitude's scale times the frequency's): a
robot much smaller or larger than the paper's gets an excitation within its own limits
(docs/identify.md); use the file with --set reference.file=OUT.csv.
"""
import math
import sys

A = [(0.35, 0.31), (0.25, 0.83), (0.15, 1.7)]   # (amplitude m/s, frequency rad/s) for v
B = [(0.40, 0.47), (0.30, 1.13), (0.20, 2.3)]   # (amplitude rad/s, frequency rad/s) for w
DURATION_S = 120.0
ROW_DT_S = 0.02
STEP_S = 0.001


FADE_S = 5.0


def fade(t):
    t0 = DURATION_S - FADE_S
    return 1.0 if t <= t0 else math.sin(0.5 * math.pi * max(DURATION_S - t, 0.0) / FADE_S)


def v_of(t):
    return fade(t) * sum(a * math.sin(f * t) for a, f in A)


def w_of(t):
    return fade(t) * sum(b * math.sin(f * t) for b, f in B)


def cusps():
    """The times where v changes sign, by bisection between rows (a cusp of the path)."""
    out = []
    n_rows = int(round(DURATION_S / ROW_DT_S))
    for i in range(n_rows):
        a, b = i * ROW_DT_S, (i + 1) * ROW_DT_S
        if b > DURATION_S - FADE_S:
            break
        va, vb = v_of(a), v_of(b)
        if va == 0.0 or va * vb >= 0.0:
            continue
        for _ in range(200):
            m = 0.5 * (a + b)
            if v_of(m) * va > 0.0:
                a = m
            else:
                b = m
        tc = 0.5 * (a + b)
        # a cusp within 1e-3 of a spacing of a row is on that row (the reader snaps it there)
        if min(tc - i * ROW_DT_S, (i + 1) * ROW_DT_S - tc) > 1e-3 * ROW_DT_S:
            out.append(tc)
    return out


def main():
    global A, B
    args = sys.argv[1:]
    scales = {"--speed-scale": 1.0, "--turn-scale": 1.0, "--frequency-scale": 1.0}
    out = "scenarios/excite.csv"
    i = 0
    while i < len(args):
        if args[i] in scales:
            scales[args[i]] = float(args[i + 1])
            i += 2
        else:
            out = args[i]
            i += 1
    fs = scales["--frequency-scale"]
    A = [(a * scales["--speed-scale"], f * fs) for a, f in A]
    B = [(b * scales["--turn-scale"], f * fs) for b, f in B]
    n_rows = int(round(DURATION_S / ROW_DT_S))
    times = sorted([i * ROW_DT_S for i in range(n_rows + 1)] + cusps())
    zero_v = set(cusps())
    x = y = th = 0.0
    lines = ["t_s,x_m,y_m,v_m_per_s,w_rad_per_s"]

    def rhs(tt, thh):
        return v_of(tt) * math.cos(thh), v_of(tt) * math.sin(thh), w_of(tt)

    for i, t in enumerate(times):
        v = 0.0 if t in zero_v else v_of(t) + 0.0
        lines.append("%.17g,%.17g,%.17g,%.17g,%.17g" % (t, x, y, v, w_of(t) + 0.0))
        if i + 1 == len(times):
            break
        # classical RK4 to the next row, steps of at most STEP_S
        steps = max(1, int(math.ceil((times[i + 1] - t) / STEP_S - 1e-9)))
        hs = (times[i + 1] - t) / steps
        for k in range(steps):
            t0 = t + k * hs
            k1 = rhs(t0, th)
            k2 = rhs(t0 + hs / 2, th + hs / 2 * k1[2])
            k3 = rhs(t0 + hs / 2, th + hs / 2 * k2[2])
            k4 = rhs(t0 + hs, th + hs * k3[2])
            x += hs / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
            y += hs / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
            th += hs / 6 * (k1[2] + 2 * k2[2] + 2 * k3[2] + k4[2])
    with open(out, "w") as fh:
        fh.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
