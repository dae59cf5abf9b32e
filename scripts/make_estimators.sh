#!/usr/bin/env bash
# Regenerates the side-by-side tables of docs/robustness.md ("Estimators side by side"):
# tests/data/learn_18kg.yaml (field profile at 100 Hz, 10 minutes of the figure eight) on three
# robots, with the nominals and theta_hat0 30 % above each robot's truth and the torque limit
# set per robot, for each of gradient, composite and least_squares: first with their defaults
# (the file's gamma [1, 1, 4, 400]), then with the settings a user derives from their robot:
# torque_controller.gamma: auto and estimator.torque_lag_s = 0.015 s (the profile's 10 ms
# motor lag plus its 5 ms latency). A parameter that the run's window could not identify at
# its end is marked "not excited". Then the 3 kg robot on a faster figure eight, with and
# without the lag modelled, and what moves its I_hat there. Prints four Markdown tables (31 runs,
# about 60 s).
#   usage: bash scripts/make_estimators.sh [BUILD_DIR [--set KEY=VALUE ...]]   (the --set
#   arguments are added to every run, e.g. --set actuator.friction_solver=time_stepping)
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${1:-build}/nhtrack
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# name M I r R limit
robots=("18 0.9 0.08 0.22 6" "3 0.04 0.05 0.1 1" "60 6 0.15 0.3 20")
derived=(--set torque_controller.gamma=auto --set torque_controller.estimator.torque_lag_s=0.015)
for variant in defaults derived; do
  extra=()
  [ "$variant" = derived ] && extra=("${derived[@]}")
  for spec in "${robots[@]}"; do
    read -r m i r rr lim <<< "$spec"
    mn=$(awk "BEGIN { print 1.3 * $m }")
    in=$(awk "BEGIN { print 1.3 * $i }")
    for est in gradient composite least_squares; do
      "$bin" run tests/data/learn_18kg.yaml --set robot.mass_kg=$m --set robot.yaw_inertia_kg_m2=$i \
        --set robot.wheel_radius_m=$r --set robot.half_track_m=$rr \
        --set actuator_limits.wheel_torque_n_m=$lim \
        --set torque_controller.nominal_mass_kg=$mn --set torque_controller.nominal_yaw_inertia_kg_m2=$in \
        --set "torque_controller.theta_hat0=[$mn, $in, 0, 0]" \
        --set torque_controller.estimator.type=$est --set output_dt_s=1 "${extra[@]}" \
        --out "$tmp/$variant/$m-$est" --no-replay --no-figure "${@:2}" > /dev/null || rc=$?
      # a run that does not converge exits 3 (and is in the table); anything else stops here
      [ "${rc:-0}" = 0 ] || [ "${rc:-0}" = 3 ] || { echo "make_estimators: nhtrack run exited $rc" >&2; exit 1; }
      rc=0
    done
  done
done
# the 3 kg robot on a faster figure eight (x = sin t, y = sin(2 t) / 2), with the derived
# settings, with and without the lag modelled
fast=(--set 'reference={type: expression, x: "sin(t)", y: "0.5*sin(2*t)"}' --set initial_state.theta_rad=0.785398)
for lag in 0.015 0; do
  for est in composite least_squares; do
    "$bin" run tests/data/learn_18kg.yaml --set robot.mass_kg=3 --set robot.yaw_inertia_kg_m2=0.04 \
      --set robot.wheel_radius_m=0.05 --set robot.half_track_m=0.1 --set actuator_limits.wheel_torque_n_m=1 \
      --set torque_controller.nominal_mass_kg=3.9 --set torque_controller.nominal_yaw_inertia_kg_m2=0.052 \
      --set "torque_controller.theta_hat0=[3.9, 0.052, 0, 0]" --set torque_controller.estimator.type=$est \
      --set output_dt_s=1 --set torque_controller.gamma=auto --set torque_controller.estimator.torque_lag_s=$lag \
      "${fast[@]}" --out "$tmp/fast/$lag-$est" --no-replay --no-figure "${@:2}" > /dev/null || rc=$?
    [ "${rc:-0}" = 0 ] || [ "${rc:-0}" = 3 ] || { echo "make_estimators: nhtrack run exited $rc" >&2; exit 1; }
    rc=0
  done
done
# what moves the 3 kg robot's I_hat on the faster eight (least_squares, gamma auto, the lag
# modelled): the field profile, then one thing changed at a time
diag=("profile|"
  "counts 10^6|--set sensing.encoders.counts_per_rev=1000000"
  "true pose and velocity|--set sensing.pose=truth --set sensing.velocity=truth"
  "no friction in the plant|--set actuator.coulomb_friction_n_m=0 --set actuator.viscous_friction_n_m_s=0"
  "Coulomb friction only (no viscous)|--set actuator.viscous_friction_n_m_s=0"
  "viscous friction only (no Coulomb)|--set actuator.coulomb_friction_n_m=0"
  "sign_smoothing_rad_per_s 0.01 (of 0.1)|--set torque_controller.wheel_friction.sign_smoothing_rad_per_s=0.01"
  "no lag, no latency (plant and model)|--set actuator.time_constant_s=0 --set control.latency_s=0 --set torque_controller.estimator.torque_lag_s=0"
  "30 minutes|--set duration_s=1800")
for k in "${!diag[@]}"; do
  IFS='|' read -r _ opts <<< "${diag[$k]}"
  # shellcheck disable=SC2086
  "$bin" run tests/data/learn_18kg.yaml --set robot.mass_kg=3 --set robot.yaw_inertia_kg_m2=0.04 \
    --set robot.wheel_radius_m=0.05 --set robot.half_track_m=0.1 --set actuator_limits.wheel_torque_n_m=1 \
    --set torque_controller.nominal_mass_kg=3.9 --set torque_controller.nominal_yaw_inertia_kg_m2=0.052 \
    --set "torque_controller.theta_hat0=[3.9, 0.052, 0, 0]" --set torque_controller.estimator.type=least_squares \
    --set output_dt_s=1 --set torque_controller.gamma=auto --set torque_controller.estimator.torque_lag_s=0.015 \
    "${fast[@]}" $opts --out "$tmp/diag/$k" --no-replay --no-figure "${@:2}" > /dev/null || rc=$?
  [ "${rc:-0}" = 0 ] || [ "${rc:-0}" = 3 ] || { echo "make_estimators: nhtrack run exited $rc" >&2; exit 1; }
  rc=0
done
names=$(for e in "${diag[@]}"; do printf '%s|' "${e%%|*}"; done)
DIAG_NAMES=${names%|} /usr/bin/python3 - "$tmp" "${robots[@]}" <<'PY'
import json, sys
d = sys.argv[1]
titles = {"defaults": "With the defaults (gamma [1, 1, 4, 400]):",
          "derived": "With `torque_controller.gamma: auto` and `estimator.torque_lag_s: 0.015`:"}
for variant in ["defaults", "derived"]:
    print(titles[variant])
    print()
    print("| robot (M, I, r, R, limit) | gradient | composite | least_squares |")
    print("|---|---|---|---|")
    for spec in sys.argv[2:]:
        m, i, r, rr, lim = spec.split()
        cells = []
        for est in ["gradient", "composite", "least_squares"]:
            s = json.load(open(f"{d}/{variant}/{m}-{est}/summary.json"))
            mh, ih = s["final_theta_hat"][0], s["final_theta_hat"][1]
            ident = (s.get("identification") or {}).get("parameters", {})
            def cell(v, truth, key):
                pct = 100 * (v - truth) / truth
                t = f"{v:.4g} ({pct:+.0f} %)" if abs(pct) >= 10 else f"{v:.4g} ({pct:+.2g} %)"
                if key in ident and not ident[key]["excited"]:
                    t += " not excited"
                return t
            text = f"{cell(mh, float(m), 'mass_kg')}, {cell(ih, float(i), 'yaw_inertia_kg_m2')}"
            if s["outcome"] != "converged":
                text += f" ({s['outcome'].replace('_', ' ')})"
            cells.append(text)
        print(f"| {m} kg, {i} kg m², {r} m, {rr} m, {lim} N m | " + " | ".join(cells) + " |")
    print()
print("The 3 kg robot on x = sin t, y = ½ sin 2t, with `gamma: auto`:")
print()
print("| estimator.torque_lag_s | composite | least_squares |")
print("|---|---|---|")
for lag in ["0.015", "0"]:
    cells = []
    for est in ["composite", "least_squares"]:
        s = json.load(open(f"{d}/fast/{lag}-{est}/summary.json"))
        mh, ih = s["final_theta_hat"][0], s["final_theta_hat"][1]
        cells.append(f"{mh:.4g} ({100 * (mh / 3 - 1):+.2g} %), {ih:.4g} ({100 * (ih / 0.04 - 1):+.2g} %)")
    print(f"| {lag} | " + " | ".join(cells) + " |")
print()
print("What moves the 3 kg robot's Î there (least_squares, `gamma: auto`, `torque_lag_s: 0.015`;")
print("one change at a time; the drift is over the window `estimate_drift` reads, the run's last half")
print("up to its last 10 minutes):")
print()
print("| run | M̂ | Î | Î drift (window) |")
print("|---|---|---|---|")
import os
for k, name in enumerate(os.environ["DIAG_NAMES"].split("|")):
    s = json.load(open(f"{d}/diag/{k}/summary.json"))
    mh, ih = s["final_theta_hat"][0], s["final_theta_hat"][1]
    di = s["long_run"]["estimate_drift_per_h"]["I_hat_kg_m2"]
    window = s["t_end"] - s["long_run"]["drift_window_start_s"]
    print(f"| {name} | {mh:.4g} ({100 * (mh / 3 - 1):+.2g} %) | {ih:.4g} ({100 * (ih / 0.04 - 1):+.2g} %) | "
          f"{di:+.3g} kg m²/h ({100 * di / 0.04:+.0f} % of I per hour; last {window:.0f} s) |")
PY
