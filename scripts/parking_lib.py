"""Helpers of scripts/make_parking.py: the options measured, running nhtrack, reading a run.

Every number comes from a run directory that nhtrack wrote (trace.csv, summary.json), or from a
sweep directory (runs.csv); the command line of each run is kept beside it in <run>.log.
"""
import copy
import csv
import json
import math
import os
import subprocess

import yaml

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
R_WHEEL, HALF_TRACK = 0.1, 0.25  # robot.* of the parking scenarios (the tug shares them)
AFTER_REST_S = 20.0
PARK = ["park_parallel", "park_garage", "dock"]

# --- plants -----------------------------------------------------------------------------------
TUG_SETS = ["plant.chassis_body=tug_base", "plant.right_actuator=tug_drive_right",
            "plant.left_actuator=tug_drive_left"]
TUG_NOMINAL = (25.4, 1.3042)  # kg, kg m^2: the tug's total mass and yaw inertia (models/tug.xml)
PLANTS = {
    # name: (--plant, extra --set, nominal (M, I) a user would know, targets (m, rad), limit N m)
    "ideal": ("ideal", [], (10.0, 5.0), (0.01, 0.01), 3.0),
    # control.estimator_update pinned to euler: the default when these tables were measured; exact_hold is the default since issue 30, and these tables are not regenerated with it yet
    "shipped MuJoCo": ("mujoco", ["control.rate_hz=1000", "control.estimator_update=euler"],
                       (10.0, 5.0), (0.03, 0.03), 3.0),
    "tug": ("mujoco:" + os.path.join(ROOT, "models", "tug.xml"),
            ["control.rate_hz=1000", "control.estimator_update=euler"] + TUG_SETS, TUG_NOMINAL,
            (0.05, 0.05), 6.0),
}
# nominal mass and inertia factors a user might get wrong by up to +-30 % (tug only)
TUG_CORNERS = [(1.0, 1.0), (0.7, 0.7), (0.7, 1.3), (1.3, 0.7), (1.3, 1.3)]

# --- options ----------------------------------------------------------------------------------
# Each option is a transformation of the built-in scenario's effective YAML (`nhtrack show`).
# "built-in" is the file as shipped. The faithful mode is the paper's: its velocity law with
# the file's gains, K_p = diag(20, 5), Gamma = I, P = I, no hand-over, no projection.
OPTIONS = ["faithful", "handover", "bandwidth", "handover+bandwidth",
           "handover+bandwidth+projection", "built-in", "polar"]


def option_yaml(shipped, option, nominal):
    """The scenario dict for `option`, from the shipped one; nominal = (M, I) for the gains."""
    sc = copy.deepcopy(shipped)
    vc, tc = sc["velocity_controller"], sc["torque_controller"]
    m, i = nominal
    if option == "built-in":
        if "bandwidth_rad_per_s" in tc:
            tc["nominal_mass_kg"], tc["nominal_yaw_inertia_kg_m2"] = m, i
            tc["projection"]["mass_kg"] = [0, 3 * m]
            tc["projection"]["yaw_inertia_kg_m2"] = [0, 3 * i]
        return sc
    polar = vc.get("polar")
    faithful_vc = {k: vc[k] for k in ("type", "k0_per_s", "k1_per_s", "epsilon", "gamma", "t0_s")}
    faithful_tc = {k: tc[k] for k in ("adaptive", "e", "f", "theta_hat0", "tau_m_hat0")}
    faithful_tc.update({"kp": [20, 5], "gamma": [1, 1], "p": [1, 1, 1]})
    sc["velocity_controller"], sc["torque_controller"] = faithful_vc, faithful_tc
    if option == "polar":
        sc["velocity_controller"] = {"type": "polar", "polar": polar}
    if "handover" in option:
        sc["velocity_controller"].update({"final_approach": "polar", "handover": vc["handover"],
                                          "polar": polar})
    if "bandwidth" in option:
        t = sc["torque_controller"]
        del t["kp"]
        t.update({"bandwidth_rad_per_s": tc["bandwidth_rad_per_s"], "nominal_mass_kg": m,
                  "nominal_yaw_inertia_kg_m2": i})
    if "projection" in option:
        sc["torque_controller"]["projection"] = {"enabled": True, "mass_kg": [0, 3 * m],
                                                 "yaw_inertia_kg_m2": [0, 3 * i]}
    return sc


def shipped_yaml(bin_, name):
    """The built-in scenario as nhtrack reads it (defaults, then the file)."""
    out = subprocess.run([bin_, "show", name], capture_output=True, text=True, check=True).stdout
    return yaml.safe_load(out)


def describe_options(shipped):
    """One line per option, with the values used (from the shipped scenario)."""
    vc, tc = shipped["velocity_controller"], shipped["torque_controller"]
    p = vc["polar"]
    return {
        "faithful": "the paper: its velocity law (14) with the file's k0, k1, eps, gamma; K_p = "
                    "diag(20, 5), Gamma = I, P = I",
        "handover": f"faithful, then the polar law once the reference has stopped (k_rho "
                    f"{p['k_rho_per_s']:g} 1/s, k_alpha {p['k_alpha_per_s']:g} 1/s, h {p['h']:g}, "
                    f"regularization {p['regularization_m']:g} m, direction {p['direction']}, blend "
                    f"{vc['handover']['blend_s']:g} s)",
        "bandwidth": f"faithful with K_p = {tc['bandwidth_rad_per_s']:g} rad/s x diag(M_nominal, "
                     "I_nominal)",
        "handover+bandwidth": "both",
        "handover+bandwidth+projection": "and M_hat in [0, 3 M_nominal], I_hat in [0, 3 I_nominal]",
        "built-in": f"the shipped file: the three above with Gamma = diag({tc['gamma'][0][0]:g}, "
                    f"{tc['gamma'][1][1]:g}) (faster adaptation) and P = {tc['p'][0][0]:g} I (a "
                    "faster disturbance model)",
        "polar": "the polar law from t = 0 (no tracking of the planned path) with faithful torque gains",
    }


def run(bin_, out, scen, plant_arg, sets):
    cmd = [bin_, "run", scen, "--plant", plant_arg, "--out", out, "--no-figure"]
    for s in sets:
        cmd += ["--set", s]
    p = subprocess.run(cmd, capture_output=True, text=True)
    with open(out + ".log", "w") as f:
        f.write(" ".join(cmd) + "\n" + p.stdout + p.stderr)
    return p.returncode


def wrap(a):
    return math.remainder(a, 2 * math.pi)


def metrics(out, targets):
    """Final errors, demanded peak torque, saturation and settling of one run; None if failed.

    settle: the time after the reference stops from which the error stays within the targets
    until the end (None: not within them at the end)."""
    sp = os.path.join(out, "summary.json")
    if not os.path.exists(sp):
        return None
    s = json.load(open(sp))
    rows = list(csv.DictReader(open(os.path.join(out, "trace.csv"))))
    rest = s["convergence"]["rest_time_s"]
    fe = s["final_error"]
    pos, head = math.hypot(fe["x_e"], fe["y_e"]), abs(wrap(fe["theta_e"]))
    peak, t_bad = 0.0, rest
    for r in rows:
        t = float(r["t_s"])
        t1, t2 = float(r["tau_bar_1_n"]), float(r["tau_bar_2_n_m"])
        peak = max(peak, 0.5 * R_WHEEL * (abs(t1) + abs(t2) / HALF_TRACK))  # max |tau_r|, |tau_l|
        if t >= rest:
            if (math.hypot(float(r["x_e_m"]), float(r["y_e_m"])) > targets[0] or
                    abs(wrap(float(r["theta_e_rad"]))) > targets[1]):
                t_bad = t
    t_end = float(rows[-1]["t_s"])
    applied = max(s["peak_abs_wheel_torque"]["right"], s["peak_abs_wheel_torque"]["left"])
    return {"status": s["status"], "pos": pos, "head": head, "rest": rest, "t_end": t_end,
            "peak": max(peak, applied), "sat": s["saturated_fraction"],
            "settle": (t_bad - rest) if t_bad < t_end - 1e-9 else None,
            "min_m": s["min_theta_hat"][0] if "min_theta_hat" in s else None}


def meets(r, targets, limit, ideal):
    ok = (r is not None and r["status"] == "ok" and r["pos"] <= targets[0] and
          r["head"] <= targets[1] and r["t_end"] - r["rest"] <= AFTER_REST_S + 1e-9)
    return ok and (not ideal or r["peak"] <= limit)


def fmt(x, unit="", p=3):
    if x is None:
        return "—"
    return f"{x:.{p}g}{unit}"
