#!/usr/bin/python3
"""Regenerates the measured tables of docs/robustness.md for issue 17 (robust adaptation):
the field profile side by side with the faithful controller (1 h at 1 kHz and at 100 Hz),
20 noise seeds, field_park, the latency margin at t = 0 and after 1 h, the far-start sweep and
the lowest converging rate of each built-in. Every number comes from `nhtrack run` or
`nhtrack sweep`; output grid 1 s for the hour-long runs.

usage: /usr/bin/python3 scripts/make_field.py [NHTRACK_BINARY] [SECTION ...]
sections: hour seeds park latency far rates channels (default: all). Prints Markdown.
"""
import concurrent.futures as cf
import json
import math
import os
import subprocess
import sys
import tempfile

BIN = sys.argv[1] if len(sys.argv) > 1 and not sys.argv[1].isalpha() else "build/nhtrack"
SECTIONS = [a for a in sys.argv[1:] if a.isalpha()] or ["hour", "seeds", "park", "latency", "far", "rates",
                                                         "channels"]
TMP = tempfile.mkdtemp(prefix="nhtrack-field-")
WORKERS = 2

# the field profile of issue 17 (the sensing/actuator/control sections of field_circle.yaml)
SENSING = ("sensing={seed: 0, pose: fused, velocity: encoders, encoders: {counts_per_rev: 4096}, "
           "localization: {rate_hz: 50, position_sd_m: 0.001, heading_sd_rad: 0.0034906585}}")
ACTUATOR = "actuator={time_constant_s: 0.01, coulomb_friction_n_m: 0.1, viscous_friction_n_m_s: 0.02}"
QUIET = ["sensing.pose=truth", "sensing.velocity=truth"]


def run(scenario, sets, name):
    out = os.path.join(TMP, name)
    cmd = [BIN, "run", scenario, "--out", out, "--no-figure", "--no-replay"]
    for s in sets:
        cmd += ["--set", s]
    p = subprocess.run(cmd, capture_output=True, text=True)
    path = os.path.join(out, "summary.json")
    if not os.path.exists(path):
        raise SystemExit(f"{' '.join(cmd)}: exit {p.returncode}: {p.stderr.strip()}")
    return json.load(open(path))


def parallel(jobs):
    with cf.ThreadPoolExecutor(WORKERS) as ex:
        return list(ex.map(lambda j: run(*j), jobs))


def outcome(s):
    return "diverged at %.4g s" % s["t_end"] if s["outcome"] == "diverged" else s["outcome"].replace("_", " ")


def g(x, digits=3):
    return "%.*g" % (digits, x)


# the faithful controller of `circle` with the field profile, then one recommended option more
# per row; the last row is field_circle itself
LADDER = [
    ("faithful (paper's gains and law, euler)", "circle",
     [SENSING, ACTUATOR, "control={rate_hz: 1000, latency_s: 0.005, estimator_update: euler}"]),
    ("+ exact_hold", "circle",
     [SENSING, ACTUATOR, "control={rate_hz: 1000, latency_s: 0.005, estimator_update: exact_hold}"]),
    ("+ wheel friction in the regressor", "circle",
     [SENSING, ACTUATOR, "control={rate_hz: 1000, latency_s: 0.005, estimator_update: exact_hold}",
      "torque_controller.wheel_friction={enabled: true, sign_smoothing_rad_per_s: 0.1}",
      "torque_controller.gamma=[1, 1, 4, 400]", "torque_controller.theta_hat0=[0, 0, 0, 0]"]),
    ("+ decorrelated regressor velocity (20 ms)", "circle",
     [SENSING, ACTUATOR, "control={rate_hz: 1000, latency_s: 0.005, estimator_update: exact_hold}",
      "torque_controller.wheel_friction={enabled: true, sign_smoothing_rad_per_s: 0.1}",
      "torque_controller.gamma=[1, 1, 4, 400]", "torque_controller.theta_hat0=[0, 0, 0, 0]",
      "torque_controller.robust={regressor_velocity_time_constant_s: 0.02}"]),
    ("field_circle: + nominal start, sigma leakage, gate, projection, bounded commands",
     "field_circle", []),
]


def hour():
    print("| configuration (field profile) | rate | outcome at 1 h | RMS true position error, last 10 min | M_hat, I_hat drift, last 10 min | peak wheel torque, last 10 min (x the noise-free run) | torque chatter RMS | final M_hat, I_hat |")
    print("|---|---|---|---|---|---|---|---|")
    jobs = []
    for rate in (1000, 100):
        for i, (label, sc, sets) in enumerate(LADDER):
            base = [s.replace("rate_hz: 1000", f"rate_hz: {rate}") for s in sets]
            common = base + ["duration_s=3600", "output_dt_s=1", f"control.rate_hz={rate}"]
            jobs.append((sc, common, f"hour-{rate}-{i}"))
            jobs.append((sc, common + QUIET, f"hour-{rate}-{i}-quiet"))
    res = parallel(jobs)
    for k in range(0, len(res), 2):
        s, q = res[k], res[k + 1]
        rate = 1000 if k < 2 * len(LADDER) else 100
        label = LADDER[(k // 2) % len(LADDER)][0]
        lr, lq = s["long_run"], q["long_run"]
        if s["outcome"] == "diverged":
            print(f"| {label} | {rate} Hz | {outcome(s)}: {s['message']} | - | - | - | - | - |")
            continue
        d = lr["estimate_drift_per_h"]
        ratio = lr["drift_window_peak_wheel_torque_n_m"] / lq["drift_window_peak_wheel_torque_n_m"] \
            if q["outcome"] != "diverged" and lq["drift_window_peak_wheel_torque_n_m"] > 0 else float("nan")
        th = s["final_theta_hat"]
        print(f"| {label} | {rate} Hz | {outcome(s)} | {g(lr['drift_window_rms_position_error_m'] * 1e3)} mm "
              f"| {g(d['M_hat_kg'], 2)} kg/h, {g(d['I_hat_kg_m2'], 2)} kg m²/h "
              f"| {g(lr['drift_window_peak_wheel_torque_n_m'])} N m ({g(ratio)}x) "
              f"| {g(lr['torque_chatter_rms_n_m'])} N m | {g(th[0])} kg, {g(th[1])} kg m² |")


def seeds():
    jobs = [("field_circle", [f"sensing.seed={k}"], f"seed-{k}") for k in range(20)]
    jobs.append(("field_circle", QUIET, "seed-quiet"))
    res = parallel(jobs)
    quiet = res[-1]["long_run"]["drift_window_peak_wheel_torque_n_m"]
    rows = res[:-1]
    worst = lambda f: max(rows, key=f)
    print("| over 20 noise seeds, field_circle, 10 min (drift window: the last 5 min) | worst value | seed |")
    print("|---|---|---|")
    print(f"| outcomes | {sum(r['outcome'] == 'converged' for r in rows)} of 20 converged | - |")
    for label, f, unit in [
        ("\\|M_hat drift\\|", lambda r: abs(r["long_run"]["estimate_drift_per_h"]["M_hat_kg"]), "kg/h"),
        ("\\|I_hat drift\\|", lambda r: abs(r["long_run"]["estimate_drift_per_h"]["I_hat_kg_m2"]), "kg m²/h"),
        ("peak wheel torque in the drift window / noise-free", lambda r: r["long_run"]["drift_window_peak_wheel_torque_n_m"] / quiet, "x"),
        ("RMS true position error in the drift window", lambda r: r["long_run"]["drift_window_rms_position_error_m"] * 1e3, "mm"),
    ]:
        w = worst(f)
        print(f"| {label} | {g(f(w))} {unit} | {rows.index(w)} |")
    warned = [i for i, r in enumerate(rows) if any(x["code"] == "estimate_drift" for x in r["warnings"])]
    print(f"| runs with an estimate_drift warning | {len(warned)} | {warned if warned else '-'} |")


def park():
    cases = [("park_parallel (the built-in, ideal sensing settings), field profile", "park_parallel",
              [SENSING, ACTUATOR, "control={rate_hz: 1000, latency_s: 0.005}"]),
             ("field_park", "field_park", [])]
    hi = ["actuator.coulomb_friction_n_m=0.3", "actuator.viscous_friction_n_m_s=0.05"]
    jobs = []
    for label, sc, sets in cases:
        jobs.append((sc, sets, "park-" + sc))
        jobs.append((sc, sets + hi, "park-hi-" + sc))
    res = parallel(jobs)
    print("| scenario | friction per wheel | outcome | max error over the last 2 s | corridor (max distance from the path while moving) | swing (max heading excursion after the stop) | warnings | final M_hat, I_hat, c_hat, d_hat |")
    print("|---|---|---|---|---|---|---|---|")
    for k, s in enumerate(res):
        label = cases[k // 2][0]
        fr = "Coulomb 0.1 N m, viscous 0.02 N m s" if k % 2 == 0 else "Coulomb 0.3 N m, viscous 0.05 N m s"
        c = s["convergence"]
        th = ", ".join(g(x) for x in s["final_theta_hat"])
        cor = s.get("corridor", {}).get("max_path_distance_m")
        sw = s.get("swing", {}).get("max_heading_excursion_rad")
        warn = ", ".join(w["code"] for w in s["warnings"]) or "-"
        print(f"| {label} | {fr} | {outcome(s)} | {g(c['max_position_error_m'] * 100)} cm, "
              f"{g(c['max_heading_error_rad'])} rad | {g(cor * 100) + ' cm' if cor is not None else '-'} "
              f"| {g(sw) + ' rad' if sw is not None else '-'} | {warn} | {th} |")


def stable(theta, tau_m, latency, name):
    s = run("field_circle", ["duration_s=120", "output_dt_s=1", f"control.latency_s={latency}",
                             "torque_controller.theta_hat0=[%s]" % ", ".join(repr(x) for x in theta),
                             "torque_controller.tau_m_hat0=[%s]" % ", ".join(repr(x) for x in tau_m)], name)
    return s["outcome"] == "converged"


def margin(theta, tau_m, tag):
    lo, hi = 0.005, 1.0  # converges at the profile's 5 ms (checked), not at 1 s (checked)
    assert stable(theta, tau_m, lo, f"lat-{tag}-lo"), "does not converge at 5 ms"
    if stable(theta, tau_m, hi, f"lat-{tag}-hi"):
        return hi
    for i in range(9):  # bisection to (1 - 0.005) / 2^9 ~ 2 ms
        mid = 0.5 * (lo + hi)
        if stable(theta, tau_m, mid, f"lat-{tag}-{i}"):
            lo = mid
        else:
            hi = mid
    return lo


def latency():
    h = run("field_circle", ["duration_s=3600", "output_dt_s=1"], "lat-hour")
    th0 = [12.0, 6.0, 0.0, 0.0]
    with cf.ThreadPoolExecutor(2) as ex:
        f0 = ex.submit(margin, th0, [0.0, 0.0, 0.0], "t0")
        f1 = ex.submit(margin, h["final_theta_hat"], h["final_tau_m_hat"], "t1h")
        m0, m1 = f0.result(), f1.result()
    print("| estimates of field_circle at | M_hat, I_hat | latency margin (largest control.latency_s that still converges in 120 s) |")
    print("|---|---|---|")
    print(f"| t = 0 | {g(th0[0])} kg, {g(th0[1])} kg m² | {g(m0 * 1e3)} ms |")
    t = h["final_theta_hat"]
    print(f"| t = 1 h | {g(t[0])} kg, {g(t[1])} kg m² | {g(m1 * 1e3)} ms ({g(100 * m1 / m0)} % of t = 0) |")


def sweep(sets, name):
    out = os.path.join(TMP, name)
    cmd = [BIN, "sweep", "circle", "--runs", "10000", "--seed", "17", "--out", out,
           "--vary", "initial_state.x_m=uniform(-20,20)", "--vary", "initial_state.y_m=uniform(-20,20)",
           "--set", "plant_mode=kinematic"]
    for s in sets:
        cmd += ["--set", s]
    subprocess.run(cmd, capture_output=True, text=True, check=True)
    import csv
    e = sorted(float(r["final_position_error_m"]) for r in csv.DictReader(open(os.path.join(out, "runs.csv"))))
    q = lambda p: e[min(len(e) - 1, int(math.ceil(p * len(e))) - 1)]
    return q(0.5), q(0.99), e[-1]


def far():
    bounded = ["velocity_controller.max_feedback_speed_m_per_s=2",
               "velocity_controller.max_feedback_turn_rate_rad_per_s=2"]
    print("| circle, 10⁴ kinematic starts within ±20 m (seed 17) | p50 at 30 s | p99 | max |")
    print("|---|---|---|---|")
    for label, sets in [("faithful", []), ("bounded commands (2 m/s, 2 rad/s, as field_circle)", bounded)]:
        p50, p99, mx = sweep(sets, "far-" + label[:4])
        print(f"| {label} | {g(p50)} m | {g(p99)} m | {g(mx)} m |")
    rows = parallel([("circle", ["duration_s=30", "initial_state.x_m=25"], "far25-faithful"),
                     ("field_circle", ["duration_s=30", "initial_state.x_m=25"] + QUIET, "far25-field-quiet"),
                     ("field_circle", ["duration_s=30", "initial_state.x_m=25"], "far25-field")])
    print()
    print("| start 25 m off the circle (ideal plant) | peak wheel torque | position error at 30 s |")
    print("|---|---|---|")
    for label, s in zip(["circle (faithful, perfect sensing)", "field_circle settings, perfect sensing",
                         "field_circle (field profile)"], rows):
        pk = max(s["peak_abs_wheel_torque"].values())
        print(f"| {label} | {g(pk)} N m | {g(s['convergence']['final_position_error_m'])} m |")


def rates():
    names = ["line", "garage", "parallel", "circle", "regulation", "figure_eight", "waypoints_loop",
             "park_parallel", "park_garage", "dock"]
    rs = [10, 20, 50, 100, 250, 1000]
    jobs = [(n, [], f"rate-{n}-continuous") for n in names]
    jobs += [(n, [f"control.rate_hz={r}", f"control.estimator_update={u}"], f"rate-{n}-{r}-{u}")
             for n in names for u in ("euler", "exact_hold") for r in rs]
    res = dict(zip([j[2] for j in jobs], parallel(jobs)))
    print("| built-in (its own duration and goal) | continuous time (the paper's loop): outcome, final error | "
          "lowest rate from which every higher rate ends with the continuous outcome: euler | exact_hold |")
    print("|---|---|---|---|")
    for n in names:
        c = res[f"rate-{n}-continuous"]
        cells = []
        for u in ("euler", "exact_hold"):
            ok = [res[f"rate-{n}-{r}-{u}"]["outcome"] == c["outcome"] for r in rs]
            low = next((rs[i] for i in range(len(rs)) if all(ok[i:])), None)
            cells.append(f"{low} Hz" if low else "none of 10 Hz-1 kHz")
        fe = c["convergence"]["final_position_error_m"]
        print(f"| {n} | {outcome(c)}, {g(fe)} m | {cells[0]} | {cells[1]} |")


# the internal model with one constant per channel (docs/derivation.md section 18)
SPLIT = ("torque_controller={e: [[0, 3, 0, 0], [-3, 0, 0, 0], [0, 0, 0, 0], [0, 0, 0, 0]], "
         "f: [[1, 0, 1, 0], [0, 1, 0, 1]], p: [1, 1, 1, 1], tau_m_hat0: [0, 0, 0, 0]}")
WHEEL = ["torque_controller.wheel_friction={enabled: true, sign_smoothing_rad_per_s: 0.1}",
         "torque_controller.gamma=[1, 1, 4, 400]", "torque_controller.theta_hat0=[0, 0, 0, 0]"]


def channels():
    """circle with per-wheel friction (perfect sensing, 1 kHz, exact_hold, 120 s): the paper's
    shared constant against one constant per channel, with and without the friction columns"""
    frictions = [("Coulomb 0.05 N m", "actuator={coulomb_friction_n_m: 0.05}"),
                 ("Coulomb 0.3 + viscous 0.05 N m s", "actuator={coulomb_friction_n_m: 0.3, viscous_friction_n_m_s: 0.05}")]
    configs = [("faithful internal model (q = 3, one constant for both channels)", []),
               ("+ model_friction (viscous b_v, b_w in the regressor)", ["torque_controller.model_friction=true",
                                                                          "torque_controller.theta_hat0=[0, 0, 0, 0]"]),
               ("one constant per channel (q = 4)", [SPLIT]),
               ("wheel friction in the regressor (q = 3)", WHEEL),
               ("wheel friction in the regressor + one constant per channel", WHEEL + [SPLIT])]
    base = ["duration_s=120", "control={rate_hz: 1000, estimator_update: exact_hold}"]
    jobs = [("circle", base + [fa] + cs, f"ch-{i}-{j}") for i, (_, fa) in enumerate(frictions)
            for j, (_, cs) in enumerate(configs)]
    res = parallel(jobs)
    print("| wheel friction (both wheels) | controller | outcome | final position error | max position error, last 5 s | final tau_m_hat (force, torque constants) |")
    print("|---|---|---|---|---|---|")
    for k, s in enumerate(res):
        fl = frictions[k // len(configs)][0]
        cl = configs[k % len(configs)][0]
        tm = s["final_tau_m_hat"]
        consts = f"{g(tm[2])} N, {g(tm[3])} N m" if len(tm) == 4 else f"{g(tm[2])} (shared)"
        mx = s["max_abs_error_last_5s"]
        last5 = f"{g(math.hypot(mx['x_e'], mx['y_e']))} m" if mx else "-"
        print(f"| {fl} | {cl} | {outcome(s)} | {g(s['convergence']['final_position_error_m'])} m "
              f"| {last5} | {consts} |")


for sec in SECTIONS:
    print(f"<!-- make_field.py {sec} -->")
    globals()[sec]()
    print()
