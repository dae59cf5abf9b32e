#!/usr/bin/env bash
# Regenerates the table of docs/robustness.md "Derived settings, side by side": field_circle
# (10 minutes at 1 kHz, the field profile) with its hand-tuned gamma, excitation_threshold and
# regressor_velocity_time_constant_s, and with each set to `auto`
# (nhtrack/control/derived_settings.hpp), at 1 kHz and at 100 Hz. Prints a Markdown table
# (4 runs, about 15 s).
#   usage: bash scripts/make_derived_settings.sh [BUILD_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${1:-build}/nhtrack
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
auto=(--set torque_controller.gamma=auto --set torque_controller.robust.excitation_threshold=auto
  --set torque_controller.robust.regressor_velocity_time_constant_s=auto)
for rate in 1000 100; do
  for variant in given auto; do
    extra=()
    [ "$variant" = auto ] && extra=("${auto[@]}")
    "$bin" run field_circle --set control.rate_hz=$rate --set output_dt_s=1 "${extra[@]}" \
      --out "$tmp/$rate-$variant" --no-replay --no-figure > /dev/null || rc=$?
    [ "${rc:-0}" = 0 ] || [ "${rc:-0}" = 3 ] || { echo "make_derived_settings: nhtrack run exited $rc" >&2; exit 1; }
    rc=0
    "$bin" show field_circle --set control.rate_hz=$rate "${extra[@]}" > "$tmp/$rate-$variant.yaml"
  done
done
/usr/bin/python3 - "$tmp" <<'PY'
import json, re, sys
d = sys.argv[1]
print("| rate | settings | gamma | excitation_threshold | regressor T [s] | RMS position error [mm] | largest \|x_e\|, \|y_e\|, last 5 s [mm] | M̂ [kg] (10) | Î [kg m²] (5) | ĉ [N m] (0.1) | d̂ [N m s] (0.02) |")
print("|---|---|---|---|---|---|---|---|---|---|---|")
for rate in ["1000", "100"]:
    for variant in ["given", "auto"]:
        s = json.load(open(f"{d}/{rate}-{variant}/summary.json"))
        y = open(f"{d}/{rate}-{variant}.yaml").read()
        y = y[y.index("torque_controller:"):]
        def shown(key):
            m = re.search(rf"^\s+{key}: (.*)$", y, re.M)
            v = m.group(1)
            return v.split("derived: ")[1].replace("diagonal ", "") if "derived:" in v else v
        gamma = shown("gamma")
        if gamma.startswith("[["):
            rows = json.loads(gamma)
            gamma = "[" + ", ".join(str(rows[i][i]) for i in range(len(rows))) + "]"
        else:
            gamma = "[" + ", ".join(f"{float(x):.3g}" for x in json.loads(gamma)) + "]"
        th = s["final_theta_hat"]
        # the position error's RMS and its largest component over the last 5 s
        rms = 1000 * (s["rms_error"]["x_e"] ** 2 + s["rms_error"]["y_e"] ** 2) ** 0.5
        last = 1000 * max(s["max_abs_error_last_5s"]["x_e"], s["max_abs_error_last_5s"]["y_e"])
        print(f"| {int(rate)} Hz | {variant} | {gamma} | {shown('excitation_threshold')} | {shown('regressor_velocity_time_constant_s')} | "
              f"{rms:.3g} | {last:.3g} | {th[0]:.4g} | {th[1]:.4g} | {th[2]:.3g} | {th[3]:.3g} |")
PY
