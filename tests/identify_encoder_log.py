#!/usr/bin/python3
"""A robot's log from an nhtrack trace.csv, as its encoders would give it (tests and docs).

Reads TRACE.csv (t_s, v_m_per_s, w_rad_per_s, tau_right_n_m, tau_left_n_m: the true velocities
and the commanded torques), integrates the wheel speeds omega_j = (v +- R w) / r [rad/s] to
wheel angles by the trapezoidal rule, quantises them to COUNTS per revolution (the angle an
encoder reports, floor of the count), and writes OUT.csv with the columns
  t_s, phi_right_rad, phi_left_rad, v_m_per_s, w_rad_per_s, tau_right_n_m, tau_left_n_m
where v and w are now those of the quantised angles' backward differences (what the sensing
layer's `velocity: encoders` reads), not the truth.

Usage: identify_encoder_log.py TRACE.csv OUT.csv R_WHEEL_M R_HALF_TRACK_M COUNTS
"""
import csv
import math
import sys


def main():
    src, out, r, rr, counts = sys.argv[1], sys.argv[2], float(sys.argv[3]), float(sys.argv[4]), int(sys.argv[5])
    q = 2.0 * math.pi / counts
    with open(src) as fh:
        rows = list(csv.DictReader(fh))
    t = [float(x["t_s"]) for x in rows]
    v = [float(x["v_m_per_s"]) for x in rows]
    w = [float(x["w_rad_per_s"]) for x in rows]
    wr = [(a + rr * b) / r for a, b in zip(v, w)]
    wl = [(a - rr * b) / r for a, b in zip(v, w)]
    pr = pl = 0.0
    lines = ["t_s,phi_right_rad,phi_left_rad,v_m_per_s,w_rad_per_s,tau_right_n_m,tau_left_n_m"]
    prev = None
    for k in range(len(t)):
        if k > 0:
            h = t[k] - t[k - 1]
            pr += 0.5 * h * (wr[k] + wr[k - 1])
            pl += 0.5 * h * (wl[k] + wl[k - 1])
        qr, ql = q * math.floor(pr / q), q * math.floor(pl / q)
        if prev is None:
            vm = wm = 0.0
        else:
            h = t[k] - prev[0]
            dr, dl = (qr - prev[1]) / h, (ql - prev[2]) / h
            vm, wm = r * (dr + dl) / 2.0, r * (dr - dl) / (2.0 * rr)
        prev = (t[k], qr, ql)
        lines.append("%s,%.17g,%.17g,%.17g,%.17g,%s,%s" % (rows[k]["t_s"], qr, ql, vm, wm,
                                                        rows[k]["tau_right_n_m"], rows[k]["tau_left_n_m"]))
    with open(out, "w") as fh:
        fh.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
