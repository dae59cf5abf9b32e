#!/usr/bin/python3
"""Markdown table of identify results: identify_table.py DIR NAME:M:I ... (docs/identify.md).

For each robot, the value and sd of each parameter from DIR/NAME/{speeds,angles}/identified.json,
the truth (M, I as given; c = 0.1 N m and d = 0.02 N m s, the field profile's), the error in %
and the error in sd. With --check, exits 1 unless M and I are within 3 % and c, d within 20 %,
and the angles' estimates agree with the speeds' (M, I within 0.5 %, c, d within 5 %).
"""
import json
import sys

C, D = 0.1, 0.02


def main():
    args = [a for a in sys.argv[1:] if a != "--check"]
    check = "--check" in sys.argv
    d = args[0]
    bad = []
    print("| robot (truth M, I) | log | M [kg] | I [kg m²] | c [N m] (truth 0.1) | d [N m s] (truth 0.02) |")
    print("|---|---|---|---|---|---|")
    for spec in args[1:]:
        name, m, i = spec.split(":")
        truth = [float(m), float(i), C, D]
        res = {}
        for sig in ("speeds", "angles"):
            j = json.load(open("%s/%s/%s/identified.json" % (d, name, sig)))
            keys = ["mass_kg", "yaw_inertia_kg_m2", "coulomb_friction_n_m", "viscous_friction_n_m_s"]
            res[sig] = [(j[k]["value"], j[k]["sd"]) for k in keys]
            cells = []
            for (v, sd), t, tol in zip(res[sig], truth, (0.03, 0.03, 0.2, 0.2)):
                err = (v - t) / t
                cells.append("%.6g ± %.2g (%+.3f %%, %.1f sd)" % (v, sd, 100 * err, (v - t) / sd))
                if abs(err) > tol:
                    bad.append("%s %s: %.6g against %.6g" % (name, sig, v, t))
            label = "wheel speeds (trace)" if sig == "speeds" else "wheel angles (4096 counts)"
            print("| %s (%s kg, %s kg m²) | %s | %s |" % (name, m, i, label, " | ".join(cells)))
        for (a, _), (b, _), tol in zip(res["angles"], res["speeds"], (0.005, 0.005, 0.05, 0.05)):
            if abs(a - b) > tol * abs(b):
                bad.append("%s: angles %.6g against speeds %.6g" % (name, a, b))
    if check and bad:
        for b in bad:
            print("FAIL: " + b, file=sys.stderr)
        sys.exit(1)


if __name__ == "__main__":
    main()
