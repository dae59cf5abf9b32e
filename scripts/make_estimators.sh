#!/usr/bin/env bash
# Regenerates the side-by-side table of docs/robustness.md ("Estimators side by side"):
# tests/data/learn_18kg.yaml (field profile at 100 Hz, 10 minutes of the figure eight) on three
# robots, with the nominals and theta_hat0 30 % above each robot's truth and the torque limit
# set per robot, for each of gradient, composite and least_squares with their defaults.
# Prints the Markdown table (9 runs, about 30 s).
#   usage: bash scripts/make_estimators.sh [BUILD_DIR [--set KEY=VALUE ...]]   (the --set
#   arguments are added to every run, e.g. --set actuator.friction_solver=time_stepping)
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${1:-build}/nhtrack
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# name M I r R limit
robots=("18 0.9 0.08 0.22 6" "3 0.04 0.05 0.1 1" "60 6 0.15 0.3 20")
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
      --set torque_controller.estimator.type=$est --set output_dt_s=1 \
      --out "$tmp/$m-$est" --no-replay --no-figure "${@:2}" > /dev/null || rc=$?
    # a run that does not converge exits 3 (and is in the table); anything else stops here
    [ "${rc:-0}" = 0 ] || [ "${rc:-0}" = 3 ] || { echo "make_estimators: nhtrack run exited $rc" >&2; exit 1; }
    rc=0
  done
done
/usr/bin/python3 - "$tmp" "${robots[@]}" <<'PY'
import json, sys
d = sys.argv[1]
print("| robot (M, I, r, R, limit) | gradient | composite | least_squares |")
print("|---|---|---|---|")
for spec in sys.argv[2:]:
    m, i, r, rr, lim = spec.split()
    cells = []
    for est in ["gradient", "composite", "least_squares"]:
        s = json.load(open(f"{d}/{m}-{est}/summary.json"))
        mh, ih = s["final_theta_hat"][0], s["final_theta_hat"][1]
        def cell(v, truth):
            pct = 100 * (v - truth) / truth
            return f"{v:.4g} ({pct:+.0f} %)" if abs(pct) >= 10 else f"{v:.4g} ({pct:+.2g} %)"
        text = f"{cell(mh, float(m))}, {cell(ih, float(i))}"
        if s["outcome"] != "converged":
            text += f" ({s['outcome'].replace('_', ' ')})"
        cells.append(text)
    print(f"| {m} kg, {i} kg m², {r} m, {rr} m, {lim} N m | " + " | ".join(cells) + " |")
PY
