#!/usr/bin/env bash
# Regenerates the measured table of docs/sensing.md: `circle` and `park_parallel` at 1 kHz with
# each sensing or actuation model added alone, with the project's own command. Prints Markdown
# rows; docs/sensing.md quotes them. usage: bash scripts/make_sensing.sh [NHTRACK_BINARY]
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${1:-build/nhtrack}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
# label|--set arguments (added to control.rate_hz=1000)
cases=(
  "nothing (baseline)|"
  "4096-count encoders, velocity by differencing, odometry pose|sensing.pose=odometry sensing.velocity=encoders sensing.encoders.counts_per_rev=4096"
  "1024-count encoders, odometry|sensing.pose=odometry sensing.velocity=encoders sensing.encoders.counts_per_rev=1024"
  "256-count encoders, odometry|sensing.pose=odometry sensing.velocity=encoders sensing.encoders.counts_per_rev=256"
  "exact encoders, odometry with 0.2 % radius and 0.5 % track error|sensing.pose=odometry sensing.velocity=encoders sensing.odometry.wheel_radius_error=0.002 sensing.odometry.half_track_error=0.005"
  "4096-count encoders + 1 mm / 0.2 deg fixes at 50 Hz, fused|sensing.pose=fused sensing.velocity=encoders sensing.encoders.counts_per_rev=4096 sensing.localization.rate_hz=50 sensing.localization.position_sd_m=0.001 sensing.localization.heading_sd_rad=0.0035"
  "the same + 5 ms latency|sensing.pose=fused sensing.velocity=encoders sensing.encoders.counts_per_rev=4096 sensing.localization.rate_hz=50 sensing.localization.position_sd_m=0.001 sensing.localization.heading_sd_rad=0.0035 control.latency_s=0.005"
  "Gaussian noise 1 mm, 0.2 deg, 1 % velocity|sensing.noise.position_sd_m=0.001 sensing.noise.heading_sd_rad=0.0035 sensing.noise.velocity_relative_sd=0.01"
  "10 ms motor lag|actuator.time_constant_s=0.01"
  "Coulomb friction 0.05 N m per wheel|actuator.coulomb_friction_n_m=0.05"
  "Coulomb 0.3 + viscous 0.05 N m s per wheel|actuator.coulomb_friction_n_m=0.3 actuator.viscous_friction_n_m_s=0.05"
)
echo "| added to the loop (1 kHz) | circle (120 s): outcome, max true position error over the last 5 s, peak wheel torque there, final M_hat, I_hat | park_parallel: outcome, final error |"
echo "|---|---|---|"
for c in "${cases[@]}"; do
  label=${c%%|*}
  sets=${c#*|}
  # control.estimator_update pinned to euler: the default when these tables were measured; exact_hold is the default since issue 30, and these tables are not regenerated with it yet
  args=(--set control.rate_hz=1000 --set control.estimator_update=euler)
  for s in $sets; do args+=(--set "$s"); done
  row="| $label |"
  for sc in circle park_parallel; do
    d="$out/$sc"
    rm -rf "$d"
    extra=()
    [ "$sc" = circle ] && extra=(--set duration_s=120)
    "$bin" run "$sc" "${args[@]}" "${extra[@]}" --out "$d" --no-figure --no-replay > /dev/null 2>&1 || true
    row+=$(/usr/bin/python3 - "$d/summary.json" "$sc" <<'PY'
import json, math, sys
s = json.load(open(sys.argv[1]))
oc = s["outcome"].replace("_", " ")
if sys.argv[2] == "circle":
    c = s["convergence"]
    if s["outcome"] == "diverged":
        print(f" diverged: {s['message']} |", end=""); sys.exit()
    pk = s["long_run"]["peak_wheel_torque_window_n_m"]
    th = s["final_theta_hat"]
    print(f" {oc}: {c['max_position_error_m']*1000:.3g} mm, {pk:.3g} N m, M_hat {th[0]:.3g}, I_hat {th[1]:.3g} |", end="")
else:
    c = s["convergence"]
    print(f" {oc}: {c['final_position_error_m']*100:.3g} cm, {abs(s['final_error']['theta_e']):.3g} rad |", end="")
PY
)
  done
  echo "$row"
done
