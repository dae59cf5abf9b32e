#!/usr/bin/env bash
# The table of docs/estimators.md "Excitation and uncertainty": the 18 kg robot of
# tests/data/learn_18kg.yaml (field profile, 100 Hz, estimates and nominals 30 % high) for 1 h
# on a circle at constant speed (M and I not excited) and for 10 min on its figure eight, with
# least squares and composite, hold_unexcited on (the default) and off.
#   bash scripts/make_excitation.sh [BUILD_DIR]     (prints the Markdown table)
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${1:-build}/nhtrack
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
circle=(--set 'reference={type: circle, center_x_m: 0, center_y_m: 0, radius_m: 2, speed_m_per_s: 0.5, direction: ccw, theta0_rad: 0}'
  --set 'initial_state={x_m: 2, y_m: -0.2, theta_rad: 1.5, v_m_per_s: 0, w_rad_per_s: 0}' --set duration_s=3600)
for est in least_squares composite; do
  for hold in true false; do
    "$bin" run tests/data/learn_18kg.yaml --set torque_controller.estimator.type=$est \
      --set torque_controller.estimator.hold_unexcited=$hold "${circle[@]}" --set output_dt_s=10 \
      --out "$tmp/circle-$est-$hold" --no-replay --no-figure > /dev/null
  done
  "$bin" run tests/data/learn_18kg.yaml --set torque_controller.estimator.type=$est --set output_dt_s=1 \
    --out "$tmp/eight-$est-true" --no-replay --no-figure > /dev/null
done
/usr/bin/python3 - "$tmp" <<'PY'
import json, math, sys, csv
d = sys.argv[1]
print("| reference | estimator | hold_unexcited | not_excited | M̂ at 60 s → end [kg] | Î at 60 s → end [kg m²] | "
      "M̂ ± sd (truth 18) | Î ± sd (truth 0.9) | RMS position error after 60 s [mm] |")
print("|---|---|---|---|---|---|---|---|---|")
def sd_text(v, sd):
    return f"{v:.4g} ± {sd:.2g}" if sd is not None else f"{v:.4g} (not excited)"
for ref, dur in [("circle", "1 h"), ("eight", "10 min")]:
    for est in ["least_squares", "composite"]:
        for hold in (["true", "false"] if ref == "circle" else ["true"]):
            run = f"{d}/{ref}-{est}-{hold}"
            j = json.load(open(f"{run}/summary.json"))
            rows = list(csv.DictReader(open(f"{run}/trace.csv")))
            a = next(r for r in rows if abs(float(r["t_s"]) - 60) < 1e-6)
            b = rows[-1]
            after = [r for r in rows if float(r["t_s"]) >= 60]
            rms = math.sqrt(sum(float(r["x_e_m"])**2 + float(r["y_e_m"])**2 for r in after) / len(after))
            ne = [w["message"].split("excite ")[1].split(" (")[0] for w in j["warnings"] if w["code"] == "not_excited"]
            p = j["identification"]["parameters"]
            dm = 100 * (float(b["M_hat_kg"]) / float(a["M_hat_kg"]) - 1)
            di = 100 * (float(b["I_hat_kg_m2"]) / float(a["I_hat_kg_m2"]) - 1)
            print(f"| {ref} ({dur}) | {est} | {hold} | {ne[0] if ne else '—'} | "
                  f"{float(a['M_hat_kg']):.4g} → {float(b['M_hat_kg']):.4g} ({dm:+.2g} %) | "
                  f"{float(a['I_hat_kg_m2']):.4g} → {float(b['I_hat_kg_m2']):.4g} ({di:+.2g} %) | "
                  f"{sd_text(p['mass_kg']['value'], p['mass_kg']['sd'])} | "
                  f"{sd_text(p['yaw_inertia_kg_m2']['value'], p['yaw_inertia_kg_m2']['sd'])} | {1e3 * rms:.3g} |")
PY
