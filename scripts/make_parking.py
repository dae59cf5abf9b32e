"""Writes docs/parking.md and docs/figures/parking_*.png: the parking options of issue 10 against
the faithful mode on the built-in parking scenarios and three plants, and a seeded sweep of 20
start/goal pairs per scenario and plant.

usage: /usr/bin/python3 scripts/make_parking.py [--bin build/nhtrack] [--out out/parking]
                                                [--jobs 2] [--doc docs/parking.md]

Every row is one `nhtrack run` of a built-in (park_parallel, park_garage, dock) with zero
initial estimates and the paper's disturbance scaled by 1/10 (as the files have it), judged 20 s
after its reference stops (the files' duration_s). Plants: the ideal model (continuous control,
no torque limit, so the peak is what the controller asks for), the shipped MuJoCo model at
1 kHz, and the second robot models/tug.xml at 1 kHz with only plant.* keys changed (plus, for
the options that use them, nominal mass and inertia off by up to +-30 %: every corner is run and
the worst is reported). The run directories stay under --out, each with its command line.
"""
import argparse
import concurrent.futures
import csv
import math
import os
import shutil
import subprocess
import sys

import yaml

import parking_lib as L

SWEEP_SEED = 10
SWEEP_RUNS = 20
# the ranges of the 20 random pairs: (goal x, y, theta), (start x, y, theta) [m, m, rad]
PAIRS = {
    "park_parallel": ((-1.0, 1.0), (-2.0, -1.2), (-0.2, 0.2), (-0.5, 0.5), (-0.3, 0.3), (-0.2, 0.2)),
    "park_garage": ((1.0, 2.5), (-3.0, -2.0), (math.pi / 2 - 0.2, math.pi / 2 + 0.2),
                    (-0.5, 0.5), (-0.3, 0.3), (-0.2, 0.2)),
    "dock": ((3.0, 5.0), (1.0, 3.0), (math.pi / 2 - 0.4, math.pi / 2 + 0.4),
             (-0.5, 0.5), (-0.3, 0.3), (-0.2, 0.2)),
}
PAIR_KEYS = ["reference.goal[0]", "reference.goal[1]", "reference.goal[2]",
             "initial_state.x_m", "initial_state.y_m", "initial_state.theta_rad"]


def option_runs(a, shipped):
    """(scenario, plant, option, corner, out, yaml path, plant arg, sets) for every run."""
    runs = []
    for name in L.PARK:
        for pname, (parg, psets, nominal, _, _) in L.PLANTS.items():
            for opt in L.OPTIONS:
                uses_nominal = opt == "built-in" or "bandwidth" in opt
                corners = L.TUG_CORNERS if pname == "tug" and uses_nominal else [(1.0, 1.0)]
                for cm, ci in corners:
                    sc = L.option_yaml(shipped[name], opt, (nominal[0] * cm, nominal[1] * ci))
                    tag = f"{name}_{pname.split()[0]}_{opt.replace('+', '_')}_{cm:g}_{ci:g}"
                    path = os.path.join(a.out, tag + ".yaml")
                    with open(path, "w") as f:
                        yaml.safe_dump(sc, f, sort_keys=False)
                    runs.append((name, pname, opt, (cm, ci), os.path.join(a.out, tag), path, parg, psets))
    return runs


def vary_args(name):
    out = []
    for key, (lo, hi) in zip(PAIR_KEYS, PAIRS[name]):
        out += ["--vary", f"{key}=uniform({lo:.17g}, {hi:.17g})"]
    return out


def sweep(a, name, out, plant, sets):
    cmd = [a.bin, "sweep", name, "--runs", str(SWEEP_RUNS), "--seed", str(SWEEP_SEED),
           "--threads", str(a.jobs), "--plant", plant, "--out", out] + vary_args(name)
    for s in sets:
        cmd += ["--set", s]
    p = subprocess.run(cmd, capture_output=True, text=True)
    with open(out + ".log", "w") as f:
        f.write(" ".join(cmd) + "\n" + p.stdout + p.stderr)
    return list(csv.DictReader(open(os.path.join(out, "runs.csv"))))


def rest_time(a, name, sets):
    """When the reference of `name` with `sets` comes to rest (nhtrack reference)."""
    cmd = [a.bin, "reference", name, "--out", os.path.join(a.out, "ref_tmp"), "--no-figure"]
    for s in sets:
        cmd += ["--set", s]
    txt = subprocess.run(cmd, capture_output=True, text=True, check=True).stdout
    return float(txt.split("at rest from t = ")[1].split(" s")[0])


def sweep_section(a, shipped):
    """The 20 pairs per scenario and plant. The pairs' references stop at different times, so
    each sweep runs until the latest stop + 20 s and judges every grid point from the earliest
    stop + 20 s on (goal.window_s): the worst error there bounds each pair's error from its own
    stop + 20 s on."""
    lines, misses = [], []
    for name in L.PARK:
        # the drawn pairs (a 1 s ideal sweep: same seed, same values), then their stop times
        probe = sweep(a, name, os.path.join(a.out, f"sweep_{name}_probe"), "ideal", ["duration_s=1"])
        rests = []
        for row in probe:
            sets = [f"{k}={row[k]}" for k in PAIR_KEYS]
            rests.append(rest_time(a, name, sets))
        t_end = max(rests) + L.AFTER_REST_S
        window = t_end - (min(rests) + L.AFTER_REST_S) + 0.01
        for pname, (parg, psets, nominal, targets, limit) in L.PLANTS.items():
            sets = psets + [f"duration_s={t_end:.6f}", f"goal.window_s={window:.6f}",
                            f"goal.position_tolerance_m={targets[0]}",
                            f"goal.heading_tolerance_rad={targets[1]}"]
            if pname == "tug":
                m, i = nominal
                sets += [f"torque_controller.nominal_mass_kg={m}",
                         f"torque_controller.nominal_yaw_inertia_kg_m2={i}",
                         f"torque_controller.projection.mass_kg=[0, {3 * m:.6g}]",
                         f"torque_controller.projection.yaw_inertia_kg_m2=[0, {3 * i:.6g}]"]
            rows = sweep(a, name, os.path.join(a.out, f"sweep_{name}_{pname.split()[0]}"), parg, sets)
            ok = [r for r in rows if r["status"] == "ok"]
            n_meet = sum(1 for r in ok if r["outcome"] == "converged" and
                         (pname != "ideal" or float(r["peak_abs_wheel_torque_n_m"]) <= limit))
            # at the end alone (20 to 20 + spread s after each pair's stop): looser
            n_end = sum(1 for r in ok if float(r["final_position_error_m"]) <= targets[0] and
                        abs(float(r["final_abs_theta_e_rad"])) <= targets[1] and
                        (pname != "ideal" or float(r["peak_abs_wheel_torque_n_m"]) <= limit))
            end_pos = max((float(r["final_position_error_m"]) for r in ok), default=None)
            end_head = max((abs(float(r["final_abs_theta_e_rad"])) for r in ok), default=None)
            if n_meet < len(rows):
                misses.append(f"- {name} on the {pname} plant, 20 pairs: {len(rows) - n_meet} of "
                              f"{len(rows)} miss the target (see the sweep table).")
            if ok:
                wp = max(ok, key=lambda r: float(r["window_max_position_error_m"]))
                wh = max(ok, key=lambda r: float(r["window_max_heading_error_rad"]))
                wt = max(ok, key=lambda r: float(r["peak_abs_wheel_torque_n_m"]))
                pair = ", ".join(f"{float(wp[k]):.3g}" for k in PAIR_KEYS)
                lines.append(
                    f"| {name} | {pname} | {n_meet} of {len(rows)} ({n_end} at the end: "
                    f"{L.fmt(end_pos, ' m')}, {L.fmt(end_head, ' rad')}) | "
                    f"{L.fmt(float(wp['window_max_position_error_m']), ' m')} (run {wp['run']}: {pair}) | "
                    f"{L.fmt(float(wh['window_max_heading_error_rad']), ' rad')} (run {wh['run']}) | "
                    f"{L.fmt(float(wt['peak_abs_wheel_torque_n_m']), ' N m')} (run {wt['run']}) | "
                    f"{L.fmt(100 * max(float(r['saturated_fraction']) for r in ok), ' %', 2)} | "
                    f"{min(rests):.1f}–{max(rests):.1f} s, judged from +20 s to {t_end:.1f} s |")
            else:
                lines.append(f"| {name} | {pname} | 0 of {len(rows)} (all failed) | | | | | |")
    return lines, misses


def figure(a, path):
    """The park_parallel and park_garage manoeuvres (reference and ideal-plant run) with cusps."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 3, figsize=(13, 4.4))
    for ax, name in zip(axes, L.PARK):
        out = os.path.join(a.out, f"{name}_ideal_built-in_1_1")
        rows = list(csv.DictReader(open(os.path.join(out, "trace.csv"))))
        xr = [float(r["x_r_m"]) for r in rows]
        yr = [float(r["y_r_m"]) for r in rows]
        vr = [float(r["v_r_m_per_s"]) for r in rows]
        fwd = [(x, y) if v >= 0 else (math.nan, math.nan) for x, y, v in zip(xr, yr, vr)]
        rev = [(x, y) if v <= 0 else (math.nan, math.nan) for x, y, v in zip(xr, yr, vr)]
        ax.plot(*zip(*fwd), color="tab:blue", lw=2.5, label="reference, forward")
        ax.plot(*zip(*rev), color="tab:orange", lw=2.5, label="reference, reverse")
        ax.plot([float(r["x_m"]) for r in rows], [float(r["y_m"]) for r in rows], "k--", lw=1,
                label="robot (ideal plant)")
        # cusps: v_r changes sign (through rest) between two stretches
        last, cusps = 0.0, []
        for x, y, v in zip(xr, yr, vr):
            if abs(v) > 1e-6:
                if last * v < 0:
                    cusps.append(pending)
                last = v
            else:
                pending = (x, y)
        if cusps:
            ax.plot(*zip(*cusps), "rv", ms=9, label="cusp")
        for (x, y, th), mk in (((xr[0], yr[0], float(rows[0]["theta_r_rad"])), "start"),
                               ((xr[-1], yr[-1], float(rows[-1]["theta_r_rad"])), "goal")):
            ax.annotate("", (x + 0.4 * math.cos(th), y + 0.4 * math.sin(th)), (x, y),
                        arrowprops={"arrowstyle": "->", "color": "green" if mk == "start" else "red"})
            ax.text(x, y + 0.15, mk, fontsize=8)
        ax.set_title(f"{name}: {len(cusps)} cusp(s)")
        ax.set_aspect("equal")
        ax.grid(alpha=0.3)
        ax.set_xlabel("x [m]")
    axes[0].set_ylabel("y [m]")
    axes[0].legend(fontsize=7, loc="best")
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", default=os.path.join(L.ROOT, "build", "nhtrack"))
    ap.add_argument("--out", default=os.path.join(L.ROOT, "out", "parking"))
    ap.add_argument("--doc", default=os.path.join(L.ROOT, "docs", "parking.md"))
    ap.add_argument("--jobs", type=int, default=2)
    a = ap.parse_args()
    a.bin = os.path.abspath(a.bin)
    shutil.rmtree(a.out, ignore_errors=True)
    os.makedirs(a.out)
    shipped = {n: L.shipped_yaml(a.bin, n) for n in L.PARK}
    runs = option_runs(a, shipped)
    with concurrent.futures.ThreadPoolExecutor(max_workers=a.jobs) as ex:
        list(ex.map(lambda r: L.run(a.bin, r[4], r[5], r[6], r[7]), runs))
    results = {}
    for name, pname, opt, corner, out, *_ in runs:
        results.setdefault((name, pname, opt), []).append(L.metrics(out, L.PLANTS[pname][3]))

    doc = [HEADER.format(jobs=a.jobs, seed=SWEEP_SEED, runs=SWEEP_RUNS), ""]
    doc += ["| scenario | plant | option | final position error | final heading error | "
            "settled after stop | peak wheel torque | saturated | meets target |",
            "|---|---|---|---|---|---|---|---|---|"]
    misses = []
    for name in L.PARK:
        for pname, (_, _, _, targets, limit) in L.PLANTS.items():
            for opt in L.OPTIONS:
                rs = results[(name, pname, opt)]
                if any(r is None or r["status"] != "ok" for r in rs):
                    doc.append(f"| {name} | {pname} | {opt} | failed | | | | | no |")
                    continue
                worst = lambda k: max(r[k] for r in rs)
                settles = [r["settle"] for r in rs]
                ok = all(L.meets(r, targets, limit, pname == "ideal") for r in rs)
                note = f" (worst of {len(rs)} nominals)" if len(rs) > 1 else ""
                label = f"**{opt}**" if opt == "built-in" else opt
                doc.append(f"| {name} | {pname} | {label}{note} | {L.fmt(worst('pos'), ' m')} | "
                           f"{L.fmt(worst('head'), ' rad')} | "
                           f"{L.fmt(None if None in settles else max(settles), ' s')} | "
                           f"{L.fmt(worst('peak'), ' N m')} | {L.fmt(100 * worst('sat'), ' %', 2)} | "
                           f"{'yes' if ok else 'no'} |")
                if opt == "built-in" and not ok:
                    misses.append((name, pname, worst("pos"), worst("head"), worst("peak"), targets))
    doc += ["", "Options (values from the shipped files; `nhtrack show park_parallel` prints them):", ""]
    for k, v in describe_all(shipped).items():
        doc.append(f"- `{k}`: {v}")
    doc += ["", SWEEP_TEXT.format(seed=SWEEP_SEED, runs=SWEEP_RUNS), ""]
    for name in L.PARK:
        rng = ", ".join(f"{k} in [{lo:.3g}, {hi:.3g}]" for k, (lo, hi) in zip(PAIR_KEYS, PAIRS[name]))
        doc.append(f"- {name}: {rng}")
    doc += ["", "| scenario | plant | pairs meeting the target (at the end alone: count, worst errors) | "
            "worst position error (pair: goal, start) | "
            "worst heading error | peak wheel torque | max saturated | stops at, judged |",
            "|---|---|---|---|---|---|---|---|"]
    sweep_lines, sweep_misses = sweep_section(a, shipped)
    doc += sweep_lines
    os.makedirs(os.path.join(L.ROOT, "docs", "figures"), exist_ok=True)
    figure(a, os.path.join(os.path.dirname(a.doc), "figures", "parking_maneuvers.png"))
    doc += ["", "## Where the targets are not met", ""]
    for name, pname, pos, head, peak, t in misses:
        doc.append(f"- {name} on the {pname} plant (built-in options): {pos:.3g} m and "
                   f"{head:.3g} rad against {t[0]:g} m and {t[1]:g} rad, peak {peak:.3g} N m.")
    doc += sweep_misses
    if not misses and not sweep_misses:
        doc.append("- The built-in option set meets the target in every row of both tables above.")
    doc += ["", "Rows of the option table that meet their target, per option (of "
            f"{len(L.PARK) * len(L.PLANTS)}):", ""]
    for opt in L.OPTIONS:
        n = sum(all(L.meets(r, L.PLANTS[p][3], L.PLANTS[p][4], p == "ideal")
                    for r in results[(name, p, opt)])
                for name in L.PARK for p in L.PLANTS)
        worst = max(r["pos"] for name in L.PARK for p in L.PLANTS
                    for r in results[(name, p, opt)] if r is not None)
        doc.append(f"- `{opt}`: {n}; worst final position error {worst:.3g} m")
    doc += ["", NOT_MET_TEXT, "", FIGURE_TEXT]
    with open(a.doc, "w") as f:
        f.write("\n".join(doc) + "\n")
    return 0


def describe_all(shipped):
    d = {}
    for name in L.PARK:
        for k, v in L.describe_options(shipped[name]).items():
            d.setdefault(k, {}).setdefault(v, []).append(name)
    return {k: "; ".join(f"{v} ({', '.join(ns)})" if len(vs) > 1 else v for v, ns in vs.items())
            for k, vs in d.items()}


HEADER = """# Parking: planned manoeuvres and a fast final approach (issue 10)

Generated by `bash scripts/make_parking.sh` (`scripts/make_parking.py`, `scripts/parking_lib.py`,
{jobs} runs at a time); do not edit by hand. The run directories, with each command line, are in
`out/parking/`.

`nhtrack run park_parallel` reverses into a slot beside the start, `park_garage` reverses into a
slot at 90° and `dock` drives forward to a pose. Each is a `reference.type: maneuver` (OMPL's
Reeds–Shepp or Dubins path, timed rest to rest) tracked by the paper's law, with the options of
[derivation.md](derivation.md) §9–13 beyond the paper. Change the pose with `--set
reference.goal=[x, y, theta]` and `--set initial_state.x_m=...` (the start follows the initial
pose). All runs: zero initial estimates, the paper's disturbance scaled by 1/10 (`amplitude
0.1, offset 1, transient_gain 1`), judged at the end of the run, 20 s after the reference stops
(`duration_s: auto`: the rest time + 18 s + the 2 s judgement window, resolved per goal and
reported as `duration_s_resolved` in `summary.json`). The built-ins also set `goal.corridor_m:
0.05` and `goal.max_swing_rad: 0.2`: a run that leaves the planned path by more than 5 cm while
the reference moves, or turns more than 0.2 rad away from the goal heading after the stop, is
reported with the warnings `left_corridor` and `swing` (`corridor.max_path_distance_m` and
`swing.max_heading_excursion_rad` in `summary.json`; the tables below predate these columns).

Targets (issue 10): ideal model ≤ 1 cm and 0.01 rad with no wheel torque above the shipped
model's 3 N m; shipped MuJoCo model at 1 kHz ≤ 3 cm and 0.03 rad; the tug (models/tug.xml) at
1 kHz ≤ 5 cm and 0.05 rad with only `plant.*` keys changed plus nominal mass and inertia off by
up to ±30 % (every corner run, the worst shown). Peak wheel torque is what the controller asked
for (before any clamp): on MuJoCo the motors clamp it to their limit (3 N m shipped, 6 N m tug)
and `saturated` is the fraction of control samples where that happened. `settled after stop` is
the time after the reference stops from which the error stays within the plant's target (—: not
within it at the end)."""

SWEEP_TEXT = """## {runs} random start/goal pairs

`nhtrack sweep NAME --runs {runs} --seed {seed} --vary 'reference.goal[0]=uniform(LO, HI)' ...`
(the exact command is in `out/parking/sweep_*.log`) draws goal and start per run from these
ranges, with the built-in options unchanged (the tug: plant keys and its exact nominals). The
pairs' references stop at different times: each sweep runs to the latest stop + 20 s, and the
errors shown are the worst over every grid point from the earliest stop + 20 s on (the goal's
judgement window), so they bound each pair's error from its own stop + 20 s on: a pair that
stops late is judged from less than 20 s after its stop (stricter than the target). In brackets:
the pairs within the target at the end of the run alone, which is 20 s or more after each
pair's stop (looser), with the worst final errors. The peak wheel
torque here is the applied one (`peak_abs_wheel_torque_n_m` of runs.csv): on MuJoCo it is
clamped at the motor limit, and `max saturated` says how often."""

NOT_MET_TEXT = """The built-in polar gains
(k_rho, k_alpha, h) were chosen on the 20-pair sweep: the bandwidth form (k_alpha = 4 k_rho,
h = 4) turned the robot by up to 2 rad for a few centimetres of lateral error left at rest and
asked for up to 4.5 N m there. The estimates may end slightly below the projection's lower
bound (by about 1e-5, the integrator's overshoot of the switching surface): the runs then warn
estimate_negative. The centre-of-mass-offset term is not modelled."""

FIGURE_TEXT = """## The manoeuvres

![park_parallel, park_garage and dock: the reference (blue forward, orange reverse), the cusps and the robot on the ideal plant](figures/parking_maneuvers.png)

`nhtrack reference park_parallel` previews a manoeuvre without simulating it (reference.csv and
a figure)."""

if __name__ == "__main__":
    sys.exit(main())
