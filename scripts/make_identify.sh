#!/usr/bin/env bash
# Regenerates the tables of docs/identify.md: `excite` on each robot of scripts/identify_robots.sh
# with the field profile, then `nhtrack identify` (from wheel speeds and from encoder angles);
# and, on the paper's robot, what each modelling option of identify changes.
# usage: bash scripts/make_identify.sh [NHTRACK_BIN]   (default build/nhtrack; about 20 s)
set -eu
src=$(cd "$(dirname "$0")/.." && pwd)
bin=${1:-$src/build/nhtrack}
IDENTIFY_SRC=$src
. "$src/scripts/identify_robots.sh"
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
specs=()
for row in "${IDENTIFY_ROBOTS[@]}"; do
  set -- $row
  excite_and_identify "$bin" "$dir" "$@"
  specs+=("$1:$2:$3")
done
echo "### The runs of excite"
echo
echo "| robot | torque limit [N m] | peak wheel torque [N m] | saturated | RMS position error [m] |"
echo "|---|---|---|---|---|"
for row in "${IDENTIFY_ROBOTS[@]}"; do
  set -- $row
  /usr/bin/python3 - "$dir/$1/summary.json" "$1" "$6" <<'PY'
import json, math, sys
s = json.load(open(sys.argv[1]))
p = s["peak_abs_wheel_torque"]
e = s["rms_error"]
print("| %s | %s | %.3g | %.3g %% | %.3g |" % (sys.argv[2], sys.argv[3], max(p["right"], p["left"]),
      100 * s["saturated_fraction"], math.hypot(e["x_e"], e["y_e"])))
PY
done
echo
echo "### Each robot"
echo
/usr/bin/python3 "$src/scripts/identify_table.py" "$dir" "${specs[@]}"
echo
echo "### The paper's robot, wheel speeds, with less of the model"
echo
echo "| identify options | M [kg] | I [kg m²] | c [N m] | d [N m s] |"
echo "|---|---|---|---|---|"
opts=(
  "the defaults with the profile's latency and lag (above)|${IDENTIFY_MOTOR[*]}"
  "no latency and lag|"
  "no latency and lag, rows near stiction kept|--set identify.stiction_speed_rad_per_s=0"
  "latency and lag, rows near stiction kept|${IDENTIFY_MOTOR[*]} --set identify.stiction_speed_rad_per_s=0"
  "latency and lag, sign smoothing 0.01 rad/s (not the controller's 0.1)|${IDENTIFY_MOTOR[*]} --set identify.sign_smoothing_rad_per_s=0.01"
  "latency and lag, sign smoothing 0.01 rad/s, rows near stiction kept|${IDENTIFY_MOTOR[*]} --set identify.sign_smoothing_rad_per_s=0.01 --set identify.stiction_speed_rad_per_s=0"
)
for o in "${opts[@]}"; do
  label=${o%%|*}
  # shellcheck disable=SC2086
  "$bin" identify "$dir/paper" --out "$dir/opt" ${o#*|} > /dev/null
  /usr/bin/python3 - "$dir/opt/identified.json" "$label" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
truth = {"mass_kg": 10, "yaw_inertia_kg_m2": 5, "coulomb_friction_n_m": 0.1, "viscous_friction_n_m_s": 0.02}
cells = ["%.6g ± %.2g (%+.3f %%)" % (j[k]["value"], j[k]["sd"], 100 * (j[k]["value"] - t) / t) for k, t in truth.items()]
print("| %s | %s |" % (sys.argv[2], " | ".join(cells)))
PY
done
echo
echo "### Is the sd the spread? The paper's robot, wheel angles, 8 noise seeds"
echo
for seed in 0 1 2 3 4 5 6 7; do
  "$bin" run excite --out "$dir/seed$seed" --no-figure --no-replay --set sensing.seed=$seed > /dev/null
  /usr/bin/python3 "$src/tests/identify_encoder_log.py" "$dir/seed$seed/trace.csv" "$dir/seed$seed/enc.csv" 0.1 0.25 4096
  "$bin" identify "$dir/seed$seed/enc.csv" --out "$dir/seed$seed/id" "${IDENTIFY_MOTOR[@]}" \
    --set identify.signals=wheel_angles --set robot.wheel_radius_m=0.1 --set robot.half_track_m=0.25 > /dev/null
done
/usr/bin/python3 - "$dir" <<'PY'
import json, statistics, sys
keys = ["mass_kg", "yaw_inertia_kg_m2", "coulomb_friction_n_m", "viscous_friction_n_m_s"]
runs = [json.load(open("%s/seed%d/id/identified.json" % (sys.argv[1], s))) for s in range(8)]
print("| | M [kg] | I [kg m²] | c [N m] | d [N m s] |")
print("|---|---|---|---|---|")
print("| mean of the 8 estimates | " + " | ".join("%.6g" % statistics.mean(r[k]["value"] for r in runs) for k in keys) + " |")
print("| sd of the 8 estimates | " + " | ".join("%.2g" % statistics.stdev(r[k]["value"] for r in runs) for k in keys) + " |")
print("| mean reported sd (Newey-West) | " + " | ".join("%.2g" % statistics.mean(r[k]["sd"] for r in runs) for k in keys) + " |")
print("| mean sd for white residuals | " + " | ".join("%.2g" % statistics.mean(r[k]["sd_white"] for r in runs) for k in keys) + " |")
PY
echo
echo "### The plant's Coulomb friction solver: the small robot, wheel speeds"
echo
echo "| actuator.friction_solver | M [kg] | I [kg m²] |"
echo "|---|---|---|"
for solver in "time_stepping 1e-4" "time_stepping 1e-5" "events -"; do
  read -r kind step <<< "$solver"
  steparg=()
  [ "$step" = - ] || steparg=(--set actuator.friction_step_s=$step)
  "$bin" run excite --out "$dir/step" --no-figure --no-replay --set robot.mass_kg=3 \
    --set robot.yaw_inertia_kg_m2=0.04 --set robot.wheel_radius_m=0.035 --set robot.half_track_m=0.08 \
    --set torque_controller.nominal_mass_kg=3.9 --set torque_controller.nominal_yaw_inertia_kg_m2=0.052 \
    --set "torque_controller.theta_hat0=[3.9, 0.052, 0, 0]" --set actuator_limits.wheel_torque_n_m=2 \
    --set actuator.friction_solver=$kind "${steparg[@]}" > /dev/null
  "$bin" identify "$dir/step" --out "$dir/step/id" "${IDENTIFY_MOTOR[@]}" > /dev/null
  label=$kind; [ "$step" = - ] || label="$kind, friction_step_s $step"
  /usr/bin/python3 - "$dir/step/id/identified.json" "$label" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
m, i = j["mass_kg"], j["yaw_inertia_kg_m2"]
print("| %s | %.6g ± %.2g (%+.3f %%) | %.6g ± %.2g (%+.3f %%) |" % (sys.argv[2], m["value"], m["sd"], 100 * (m["value"] - 3) / 3, i["value"], i["sd"], 100 * (i["value"] - 0.04) / 0.04))
PY
done
