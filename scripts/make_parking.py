"""Writes docs/parking.md and docs/figures/parking_maneuvers.png: the parking built-ins of issue 18
against their issue-10 settings and the paper's faithful mode, on three plants, and a seeded set
of 20 start/goal pairs per scenario and plant.

usage: /usr/bin/python3 scripts/make_parking.py [--bin build/nhtrack] [--out out/parking]
                                                [--jobs 2] [--doc docs/parking.md]

Every row is one or more `nhtrack run`s of a built-in (park_parallel, park_garage, dock,
field_park) with the paper's disturbance scaled by 1/10 (as the files have it), judged at the
end of the run, 20 s after its reference stops (duration_s: auto). Nominal mass and inertia are
given 20 % above the plant's truth (the tug: also every corner of +-30 %, the worst shown). The
run directories stay under --out, each with its command line in <run>.log.
"""
import argparse
import concurrent.futures
import copy
import csv
import json
import math
import os
import re
import shutil
import subprocess
import sys

import yaml

import parking_lib as L

SCEN = ["park_parallel", "park_garage", "park_slot", "park_bay", "dock", "field_park"]
NEW = ["park_slot", "park_bay"]  # issue 18: no issue-10 file; their own start ranges (the goal is in the slot)
ISSUE10_COMMIT = "1bca427"  # the built-ins' files before issue 18 item 5
SWEEP_SEED = 10
SWEEP_RUNS = 20
NOMINAL_FACTOR = 1.2  # nominal mass and inertia given 20 % above the truth
TUG_CORNERS = [(1.2, 1.2), (0.7, 0.7), (0.7, 1.3), (1.3, 0.7), (1.3, 1.3)]
# the ranges of the 20 random pairs: (goal x, y, theta), (start x, y, theta) [m, m, rad]
PAIRS = {
    "park_parallel": ((-1.0, 1.0), (-2.0, -1.2), (-0.2, 0.2), (-0.5, 0.5), (-0.3, 0.3), (-0.2, 0.2)),
    "park_garage": ((1.0, 2.5), (-3.0, -2.0), (math.pi / 2 - 0.2, math.pi / 2 + 0.2),
                    (-0.5, 0.5), (-0.3, 0.3), (-0.2, 0.2)),
    "dock": ((3.0, 5.0), (1.0, 3.0), (math.pi / 2 - 0.4, math.pi / 2 + 0.4),
             (-0.5, 0.5), (-0.3, 0.3), (-0.2, 0.2)),
}
# park_slot and park_bay: the start only (the goal is fixed by the obstacles around it)
PAIRS["park_slot"] = ((0.6, 1.4), (0.1, 0.5), (-0.3, 0.3))
PAIRS["park_bay"] = ((-2.0, -1.0), (0.0, 0.6), (-0.3, 0.3))
PAIR_SCEN = ["park_parallel", "park_garage", "park_slot", "park_bay", "dock"]  # field_park: the option table only (cost)
PAIR_KEYS = ["reference.goal[0]", "reference.goal[1]", "reference.goal[2]",
             "initial_state.x_m", "initial_state.y_m", "initial_state.theta_rad"]


def pair_keys(name):
    return PAIR_KEYS[3:] if name in NEW else PAIR_KEYS
OPTIONS = ["faithful", "issue 10", "no step cap", "built-in"]
NO_CAP = 1e9  # reference.max_turn_rate_step_rad_per_s: the manoeuvre timing before the cap
CORRIDOR_M, SWING_RAD = 0.05, 0.2


def targets(pname):
    return (0.02, 0.02) if pname == "tug" else (0.01, 0.01)


def issue10_yaml(a, name):
    """The built-in as its file was at ISSUE10_COMMIT, as nhtrack reads it (None: not there)."""
    if name in NEW:
        return None
    txt = subprocess.run(["git", "-C", L.ROOT, "show", f"{ISSUE10_COMMIT}:scenarios/{name}.yaml"],
                         capture_output=True, text=True, check=True).stdout
    path = os.path.join(a.out, f"{name}_issue10_file.yaml")
    with open(path, "w") as f:
        f.write(txt)
    return L.shipped_yaml(a.bin, path)


def with_nominal(sc, m, i):
    """The scenario with the nominal mass m and inertia i where it uses them: the gains, the
    projection box (scaled with the nominal), nominal initial estimates and the leakage target."""
    sc = copy.deepcopy(sc)
    tc = sc["torque_controller"]
    if "nominal_mass_kg" not in tc:
        return sc
    m0, i0 = tc["nominal_mass_kg"], tc["nominal_yaw_inertia_kg_m2"]
    tc["nominal_mass_kg"], tc["nominal_yaw_inertia_kg_m2"] = m, i
    if "projection" in tc:
        tc["projection"]["mass_kg"] = [x * m / m0 for x in tc["projection"]["mass_kg"]]
        tc["projection"]["yaw_inertia_kg_m2"] = [x * i / i0 for x in tc["projection"]["yaw_inertia_kg_m2"]]
    for key, holder in (("theta_hat0", tc), ("theta0", tc.get("robust", {}))):
        if key in holder and holder[key][0] != 0:
            holder[key] = [m, i] + list(holder[key][2:])
    return sc


def option_yaml(shipped, old, option):
    if option == "built-in":
        return copy.deepcopy(shipped)
    if option in ("issue 10", "no step cap"):
        sc = copy.deepcopy(old if option == "issue 10" else shipped)
        sc["reference"]["max_turn_rate_step_rad_per_s"] = NO_CAP  # the timing as it was
        return sc
    sc = copy.deepcopy(old if old is not None else shipped)  # faithful: the paper's law and gains, zero estimates
    vc, tc = sc["velocity_controller"], sc["torque_controller"]
    sc["velocity_controller"] = {k: vc[k] for k in ("type", "k0_per_s", "k1_per_s", "epsilon",
                                                    "gamma", "t0_s")}
    ftc = {k: tc[k] for k in ("adaptive", "e", "f", "tau_m_hat0")}
    ftc.update({"kp": [20, 5], "gamma": [1, 1], "p": [1, 1, 1], "theta_hat0": [0, 0]})
    sc["torque_controller"] = ftc
    return sc


def plant_sets(pname):
    parg, psets, *_ = L.PLANTS[pname]
    return parg, list(psets)


def run_list(a, shipped, old):
    runs = []
    for name in SCEN:
        for pname, (_, _, nominal, _, _) in L.PLANTS.items():
            for opt in OPTIONS:
                if opt == "issue 10" and old[name] is None:
                    continue
                corners = TUG_CORNERS if pname == "tug" and opt != "faithful" else [(1.2, 1.2)]
                for cm, ci in corners:
                    sc = with_nominal(option_yaml(shipped[name], old[name], opt),
                                      nominal[0] * cm, nominal[1] * ci)
                    tag = f"{name}_{pname.split()[0]}_{opt.replace(' ', '')}_{cm:g}_{ci:g}"
                    path = os.path.join(a.out, tag + ".yaml")
                    with open(path, "w") as f:
                        yaml.safe_dump(sc, f, sort_keys=False)
                    parg, sets = plant_sets(pname)
                    if name == "field_park":  # its own 1 kHz loop and sensing
                        sets = [s for s in sets if s != "control.rate_hz=1000"]
                    runs.append(((name, pname, opt), os.path.join(a.out, tag), path, parg, sets))
    return runs


def measure(out, pname):
    """One run's final errors, corridor, swing, clearance, peak and saturation; None if failed."""
    sp = os.path.join(out, "summary.json")
    if not os.path.exists(sp):
        return None
    s = json.load(open(sp))
    fe = s["final_error"]
    r = {"status": s["status"], "pos": math.hypot(fe["x_e"], fe["y_e"]),
         "head": abs(L.wrap(fe["theta_e"])), "corr": s["corridor"]["max_path_distance_m"],
         "swing": s["swing"]["max_heading_excursion_rad"], "clear": s.get("min_clearance_m"),
         "collided": s.get("collided_at_s") is not None,
         "peak": max(s["peak_abs_wheel_torque"].values()), "sat": s["saturated_fraction"],
         "after_stop": s["t_end"] - s["convergence"]["rest_time_s"],
         "rest": s["convergence"]["rest_time_s"]}
    t = targets(pname)
    r["ok"] = (r["status"] == "ok" and r["pos"] <= t[0] and r["head"] <= t[1] and
               r["corr"] <= CORRIDOR_M and r["swing"] <= SWING_RAD and not r["collided"] and
               r["after_stop"] >= L.AFTER_REST_S - 1e-6)
    return r


def worst_row(rs):
    """The worst of several runs, per column (clearance: the smallest)."""
    w = {k: max(r[k] for r in rs) for k in ("pos", "head", "corr", "swing", "peak", "sat", "rest")}
    cl = [r["clear"] for r in rs if r["clear"] is not None]
    w["clear"] = min(cl) if cl else None
    w["ok"] = all(r["ok"] for r in rs)
    return w


def cells(w):
    return (f"{L.fmt(w['pos'], ' m')} | {L.fmt(w['head'], ' rad')} | {L.fmt(w['corr'], ' m')} | "
            f"{L.fmt(w['swing'], ' rad')} | {L.fmt(w['clear'], ' m')} | {L.fmt(w['peak'], ' N m')} | "
            f"{L.fmt(100 * w['sat'], ' %', 2)} | {L.fmt(w['rest'], ' s')}")


def pairs_of(a, name):
    """The 20 drawn pairs: a 1 s ideal sweep with the seed (nhtrack sweep draws them)."""
    out = os.path.join(a.out, f"pairs_{name}")
    cmd = [a.bin, "sweep", name, "--runs", str(SWEEP_RUNS), "--seed", str(SWEEP_SEED),
           "--threads", str(a.jobs), "--out", out, "--set", "duration_s=1"]
    for key, (lo, hi) in zip(pair_keys(name), PAIRS[name]):
        cmd += ["--vary", f"{key}=uniform({lo:.17g}, {hi:.17g})"]
    p = subprocess.run(cmd, capture_output=True, text=True)
    with open(out + ".log", "w") as f:
        f.write(" ".join(cmd) + "\n" + p.stdout + p.stderr)
    return [[f"{k}={row[k]}" for k in pair_keys(name)] for row in csv.DictReader(open(os.path.join(out, "runs.csv")))]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", default=os.path.join(L.ROOT, "build", "nhtrack"))
    ap.add_argument("--out", default=os.path.join(L.ROOT, "out", "parking"))
    ap.add_argument("--doc", default=os.path.join(L.ROOT, "docs", "parking.md"))
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--pair-plants", default="ideal,shipped MuJoCo,tug",
                    help="plants of the 20 pairs (comma-separated names of parking_lib.PLANTS)")
    ap.add_argument("--all-corners", action="store_true",
                    help="the tug's option rows: also the four +-30 %% corners (five runs each)")
    a = ap.parse_args()
    global TUG_CORNERS
    if not a.all_corners:
        TUG_CORNERS = TUG_CORNERS[:1]
    a.bin = os.path.abspath(a.bin)
    shutil.rmtree(a.out, ignore_errors=True)
    os.makedirs(a.out)
    shipped = {n: L.shipped_yaml(a.bin, n) for n in SCEN}
    old = {n: issue10_yaml(a, n) for n in SCEN}
    runs = run_list(a, shipped, old)
    # the 20 pairs per scenario and plant, with the shipped file and +20 % nominals
    sweeps = []
    for name in PAIR_SCEN:
        for k, pair in enumerate(pairs_of(a, name)):
            for pname, (_, _, nominal, _, _) in L.PLANTS.items():
                if pname not in a.pair_plants.split(","):
                    continue
                sc = with_nominal(shipped[name], nominal[0] * NOMINAL_FACTOR, nominal[1] * NOMINAL_FACTOR)
                tag = f"pair_{name}_{pname.split()[0]}_{k}"
                path = os.path.join(a.out, tag + ".yaml")
                with open(path, "w") as f:
                    yaml.safe_dump(sc, f, sort_keys=False)
                parg, sets = plant_sets(pname)
                if name == "field_park":
                    sets = [s for s in sets if s != "control.rate_hz=1000"]
                sweeps.append(((name, pname, k, pair), os.path.join(a.out, tag), path, parg, sets + pair))
    dock = []
    for pname in L.PLANTS:
        nominal = L.PLANTS[pname][2]
        sc = with_nominal(shipped["dock"], nominal[0] * NOMINAL_FACTOR, nominal[1] * NOMINAL_FACTOR)
        path = os.path.join(a.out, f"dockcase_{pname.split()[0]}.yaml")
        with open(path, "w") as f:
            yaml.safe_dump(sc, f, sort_keys=False)
        parg, sets = plant_sets(pname)
        dock.append(((pname,), path[:-5], path, parg, sets + ["reference.goal=[-3, 3, pi]"]))
    every = runs + sweeps + dock
    with concurrent.futures.ThreadPoolExecutor(max_workers=a.jobs) as ex:
        list(ex.map(lambda r: L.run(a.bin, r[1], r[2], r[3], r[4]), every))

    doc = [HEADER.format(jobs=a.jobs, n=len(every), commit=ISSUE10_COMMIT,
                         args=" ".join(sys.argv[1:]) or "(none)"), ""]
    hdr = ("| scenario | plant | option | final position error | final heading error | corridor | "
           "swing | clearance | peak wheel torque | saturated | manoeuvre time | meets target |")
    doc += [hdr, "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    results = {}
    for key, out, *_ in runs:
        results.setdefault(key, []).append(measure(out, key[1]))
    misses = []
    for name in SCEN:
        for pname in L.PLANTS:
            for opt in OPTIONS:
                if (name, pname, opt) not in results:
                    continue
                rs = results[(name, pname, opt)]
                if any(r is None for r in rs):
                    doc.append(f"| {name} | {pname} | {opt} | failed | | | | | | | | no |")
                    continue
                w = worst_row(rs)
                note = f" (worst of {len(rs)} nominals)" if len(rs) > 1 else ""
                label = f"**{opt}**" if opt == "built-in" else opt
                doc.append(f"| {name} | {pname} | {label}{note} | {cells(w)} | {'yes' if w['ok'] else 'no'} |")
                if opt == "built-in" and not w["ok"]:
                    misses.append(f"- {name} on the {pname} plant: {w['pos']:.3g} m, {w['head']:.3g} rad, "
                                  f"corridor {w['corr']:.3g} m, swing {w['swing']:.3g} rad.")
    doc += ["", OPTIONS_TEXT, ""]
    for name in SCEN:
        doc.append(f"- {name}: {describe(shipped[name])}")
    doc += ["", SWEEP_TEXT.format(seed=SWEEP_SEED, runs=SWEEP_RUNS), ""]
    for name in PAIR_SCEN:
        rng = ", ".join(f"{k} in [{lo:.3g}, {hi:.3g}]" for k, (lo, hi) in zip(pair_keys(name), PAIRS[name]))
        doc.append(f"- {name}: {rng}")
    doc += ["", "| scenario | plant | pairs meeting every target | worst final position error (pair) | "
            "worst final heading error (pair) | worst corridor (pair) | worst swing (pair) | clearance | "
            "peak wheel torque | max saturated |", "|---|---|---|---|---|---|---|---|---|---|"]
    per = {}
    for (name, pname, k, pair), out, *_ in sweeps:
        per.setdefault((name, pname), []).append((k, measure(out, pname)))
    for name in PAIR_SCEN:
        for pname in L.PLANTS:
            if (name, pname) not in per:
                doc.append(f"| {name} | {pname} | not run (`--pair-plants`) | | | | | | | |")
                continue
            rows = per[(name, pname)]
            ok = [(k, r) for k, r in rows if r is not None]
            n_ok = sum(1 for _, r in ok if r["ok"])
            if n_ok < len(rows):
                misses.append(f"- {name} on the {pname} plant, {len(rows)} pairs: {len(rows) - n_ok} miss a target.")
            if not ok:
                doc.append(f"| {name} | {pname} | 0 of {len(rows)} (all failed) | | | | | | | |")
                continue
            def wk(col):
                k, r = max(ok, key=lambda kr: kr[1][col])
                return f"{L.fmt(r[col], ' m' if col in ('pos', 'corr') else ' rad')} (run {k})"
            w = worst_row([r for _, r in ok])
            doc.append(f"| {name} | {pname} | {n_ok} of {len(rows)} | {wk('pos')} | {wk('head')} | "
                       f"{wk('corr')} | {wk('swing')} | {L.fmt(w['clear'], ' m')} | "
                       f"{L.fmt(w['peak'], ' N m')} | {L.fmt(100 * w['sat'], ' %', 2)} |")
    doc += ["", DOCK_TEXT, "", "| plant | final position error | final heading error | corridor | swing | "
            "clearance | peak wheel torque | saturated | manoeuvre time | meets target |", "|---|---|---|---|---|---|---|---|---|---|"]
    for (pname,), out, *_ in dock:
        r = measure(out, pname)
        if r is None:
            doc.append(f"| {pname} | failed | | | | | | | | no |")
            continue
        doc.append(f"| {pname} | {cells(worst_row([r]))} | {'yes' if r['ok'] else 'no'} |")
        if not r["ok"]:
            misses.append(f"- the dock case on the {pname} plant: {r['pos']:.3g} m, {r['head']:.3g} rad, "
                          f"swing {r['swing']:.3g} rad.")
    L.PARK[:] = ["park_parallel", "park_garage", "park_slot", "park_bay", "dock"]
    figure(a, os.path.join(os.path.dirname(a.doc), "figures", "parking_maneuvers.png"))
    # the issue-29 section (scripts/make_parking_com.py) is kept as that script wrote it
    kept = re.search(r"<!-- com: begin -->.*?<!-- com: end -->", open(a.doc).read(), re.S) \
        if os.path.exists(a.doc) else None
    if kept:
        doc += ["", kept.group(0)]
    doc += ["", "## Where the targets are not met", ""]
    doc += misses if misses else ["- Every row of the three tables meets every target."]
    doc += ["", NOTES_TEXT, "", FIGURE_TEXT]
    with open(a.doc, "w") as f:
        f.write("\n".join(doc) + "\n")
    return 0


def describe(sc):
    vc, tc = sc["velocity_controller"], sc["torque_controller"]
    p = vc.get("polar", {})
    parts = [f"w_r steps at most {sc['reference']['max_turn_rate_step_rad_per_s']:g} rad/s",
             f"paper law k0 {vc['k0_per_s']:g}, k1 {vc['k1_per_s']:g} 1/s while the reference moves"]
    if vc.get("final_approach") == "polar":
        if p.get("max_heading_rad", 0) > 0:
            parts.append(f"then the shuffle law (max_heading_rad {p['max_heading_rad']:g}, period "
                         f"{p['shuffle_period_s']:g} s, k_rho {p['k_rho_per_s']:g}, k_alpha "
                         f"{p['k_alpha_per_s']:g} 1/s, rho0 {p['regularization_m']:g} m, band "
                         f"{p['lateral_tolerance_m']:g} m, {p['direction']}, "
                         f"blend {vc['handover']['blend_s']:g} s)")
        else:
            parts.append(f"then the polar law (k_rho {p['k_rho_per_s']:g}, k_alpha {p['k_alpha_per_s']:g}, "
                         f"h {p['h']:g}, {p['direction']}, blend {vc['handover']['blend_s']:g} s)")
    parts.append(f"torque bandwidth {tc.get('bandwidth_rad_per_s', 0):g} rad/s, initial estimates "
                 f"{tc['theta_hat0'][:2]} (the file's nominals {tc.get('nominal_mass_kg')}, "
                 f"{tc.get('nominal_yaw_inertia_kg_m2')}; replaced per plant as stated above)")
    return "; ".join(parts)


def figure(a, path):
    """The manoeuvres (reference and ideal-plant run of the built-in) with cusps."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, len(L.PARK), figsize=(4.4 * len(L.PARK), 4.4))
    for ax, name in zip(axes, L.PARK):
        out = os.path.join(a.out, f"{name}_ideal_built-in_1.2_1.2")
        rows = list(csv.DictReader(open(os.path.join(out, "trace.csv"))))
        for poly in json.load(open(os.path.join(out, "summary.json"))).get("obstacles", []):
            ax.fill(*zip(*poly), color="#8d6e63", alpha=0.8, lw=0)
        xr = [float(r["x_r_m"]) for r in rows]
        yr = [float(r["y_r_m"]) for r in rows]
        vr = [float(r["v_r_m_per_s"]) for r in rows]
        fwd = [(x, y) if v >= 0 else (math.nan, math.nan) for x, y, v in zip(xr, yr, vr)]
        rev = [(x, y) if v <= 0 else (math.nan, math.nan) for x, y, v in zip(xr, yr, vr)]
        ax.plot(*zip(*fwd), color="tab:blue", lw=2.5, label="reference, forward")
        ax.plot(*zip(*rev), color="tab:orange", lw=2.5, label="reference, reverse")
        ax.plot([float(r["x_m"]) for r in rows], [float(r["y_m"]) for r in rows], "k--", lw=1,
                label="robot (ideal plant)")
        last, cusps, pending = 0.0, [], None
        for x, y, v in zip(xr, yr, vr):
            if abs(v) > 1e-6:
                if last * v < 0 and pending:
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


HEADER = """# Parking: planned manoeuvres, a tight corridor and no swing (issues 10 and 18)

Generated by `bash scripts/make_parking.sh` (`scripts/make_parking.py`, `scripts/parking_lib.py`,
{jobs} runs at a time, {n} runs; arguments: {args}); do not edit by hand. The run directories,
with each command line, are in `out/parking/`. `--all-corners` adds the tug's ±30 % nominal
corners to the option table and `--pair-plants` chooses the plants of the 20 pairs (all three by
default; the MuJoCo plants cost about 10 s a run at 1 kHz on a loaded machine).

`nhtrack run park_parallel` reverses into a slot beside the start, `park_garage` reverses into a
slot at 90°, `park_slot` reverses parallel into a gap between two parked boxes with a kerb
behind it, `park_bay` reverses into a bay between two boxes (15 cm each side), `dock` drives
forward to a pose and `field_park` is park_parallel with a sensed, sampled loop
(docs/robustness.md). park_slot and park_bay are planned around their obstacles
(docs/scenarios.md, "With `obstacles`"); they are new in issue 18, so they have no `issue 10` row,
and their 20 pairs draw the start only (the goal is fixed by the boxes). Each is a `reference.type: maneuver` (OMPL's Reeds–Shepp or
Dubins path, timed rest to rest) tracked by the paper's law while it moves, then a final
approach once it has stopped. Change the pose with `--set reference.goal=[x, y, theta]` and
`--set initial_state.x_m=...`. All runs: the paper's disturbance scaled by 1/10, judged at the
end of the run, 20 s after the reference stops (`duration_s: auto`).

**Nominals.** Every row gives the controller a nominal mass and yaw inertia 20 % above the
plant's truth (ideal and shipped MuJoCo: 12 kg and 6 kg m² for 10 and 5; the tug: 1.2 × (25.4 kg,
1.3042 kg m²)); with `--all-corners` the tug's issue-10 and built-in rows are the worst of five
nominals, +20 % and the four ±30 % corners. Where an option uses the nominals they set the torque gains, the
projection box (scaled with them) and, in the built-ins, the initial estimates.

**Targets (issue 18).** Final error ≤ 1 cm and 0.01 rad (tug 2 cm and 0.02 rad), corridor (the
largest distance from the planned path while the reference moves, `corridor.max_path_distance_m`)
≤ 5 cm, swing (the largest heading excursion from the goal heading after the stop,
`swing.max_heading_excursion_rad`) ≤ 0.2 rad, no collision. Clearance is `min_clearance_m` of a run
with obstacles, the footprint's smallest distance to them along the true path (—: no obstacles). Peak wheel torque is the applied one (on MuJoCo
clamped at the motor limit, 3 N m shipped, 6 N m tug; `saturated`: the fraction of control
samples at the limit).

Options:
- `faithful`: the paper: its law (14) with the file's k0, k1, eps, gamma throughout, K_p =
  diag(20, 5), Gamma = I, P = I, zero initial estimates;
- `issue 10`: the file as it was at commit {commit} (hand-over to the polar law, zero initial
  estimates, bandwidth 2 rad/s), with the nominals above and the manoeuvre timed as it was then
  (`reference.max_turn_rate_step_rad_per_s` = 1e9);
- `no step cap`: the shipped file with the timing before the cap on w_r's steps
  (`reference.max_turn_rate_step_rad_per_s` = 1e9, docs/scenarios.md): w_r steps by up to 2v/ρ
  where the curvature jumps;
- `built-in`: the shipped file (below), with the nominals above.

The manoeuvre time is the time at which the reference comes to rest (the run ends 20 s later)."""

OPTIONS_TEXT = """The shipped built-ins (`nhtrack show NAME` prints every value). They are ours, not the
paper's: the paper's scenarios (circle, figure_eight, line, parallel, garage, regulation) keep
the faithful settings, and every option used here is off by default."""

SWEEP_TEXT = """## {runs} random start/goal pairs per scenario and plant

`nhtrack sweep NAME --runs {runs} --seed {seed} --vary 'reference.goal[0]=uniform(LO, HI)' ...`
(1 s, ideal plant; `out/parking/pairs_*.log`) draws the pairs; each pair is then one `nhtrack run`
of the shipped file per plant, with +20 % nominals, judged at its own stop + 20 s. The worst of
the 20 per column, with the pair's run number."""

DOCK_TEXT = """## The dock case of issue 18

`nhtrack run dock --plant mujoco --set 'reference.goal=[-3, 3, pi]'` (shipped MuJoCo at the file's
rate; the table sets control.rate_hz=1000 and +20 % nominals as above), and the same goal on the
other plants."""

NOTES_TEXT = """The tables above run without the centre-of-mass-offset term (`torque_controller.com_offset_m` 0,
the built-ins' default; docs/derivation.md section 13); the issue-29 section runs it."""

FIGURE_TEXT = """## The manoeuvres

![park_parallel, park_garage and dock: the reference (blue forward, orange reverse), the cusps and the robot on the ideal plant](figures/parking_maneuvers.png)

`nhtrack reference park_parallel` previews a manoeuvre without simulating it (reference.csv and
a figure)."""

if __name__ == "__main__":
    sys.exit(main())
