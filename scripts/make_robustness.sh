#!/usr/bin/env bash
# Regenerates the discretisation table of docs/robustness.md: `circle` and `figure_eight`, 1 h
# at each control rate with the paper's gains and perfect sensing, with the estimator advanced
# by forward Euler (control.estimator_update: euler, the default before issue 30) and exactly over the hold
# (exact_hold). Output grid 1 s, so that each run is cheap. Prints Markdown rows; then the
# tables of the robust options (scripts/make_field.py: the field profile side by side with the
# faithful controller, noise seeds, field_park, latency margin, far starts, lowest rates).
# usage: bash scripts/make_robustness.sh [NHTRACK_BINARY [first]]   (first: only the first table)
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${1:-build/nhtrack}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
echo "| scenario | rate | estimator_update | outcome at 1 h (or divergence) | final position error | M_hat, I_hat drift over the last 10 min | peak wheel torque |"
echo "|---|---|---|---|---|---|---|"
for sc in circle figure_eight; do
  for rate in 10 20 50 100 250 1000; do
    for upd in euler exact_hold; do
      d="$out/$sc-$rate-$upd"
      line=$("$bin" run "$sc" --set control.rate_hz=$rate --set duration_s=3600 --set output_dt_s=1 \
        --set control.estimator_update=$upd --out "$d" --no-figure --no-replay 2>&1 | head -1 || true)
      /usr/bin/python3 - "$d/summary.json" "$sc" "$rate" "$upd" "$line" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
sc, rate, upd, line = sys.argv[2:6]
if s["outcome"] == "diverged":
    oc = "diverged: " + s["message"]
    fe = "-"; dr = "-"
else:
    oc = s["outcome"].replace("_", " ")
    fe = f'{s["convergence"]["final_position_error_m"]:.3g} m'
    d = s["long_run"]["estimate_drift_per_h"]
    dr = f'{d["M_hat_kg"]:.2g} kg/h, {d["I_hat_kg_m2"]:.2g} kg m²/h'
pk = max(s["peak_abs_wheel_torque"].values())
print(f"| {sc} | {rate} Hz | {upd} | {oc} | {fe} | {dr} | {pk:.3g} N m |")
PY
    done
  done
done
[ "${2:-}" = first ] || /usr/bin/python3 scripts/make_field.py "$bin"
