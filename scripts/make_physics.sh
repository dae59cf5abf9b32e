#!/usr/bin/env bash
# Regenerates docs/physics.md and docs/figures/physics_*.png: the controller on the shipped
# MuJoCo model (models/diffdrive.xml) in a sampled-data loop.
#   usage: bash scripts/make_physics.sh   (after scripts/setup.sh)
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${NHTRACK_BIN:-build/nhtrack}
out=out/physics
rm -rf "$out"
mkdir -p "$out" docs/figures
scaled=(--set disturbance.amplitude=0.1 --set disturbance.offset=1 --set disturbance.transient_gain=1)
# garage slowed down 3x (same path): 1 m/s, pi/30 rad/s, 1/3 m/s
garage_slow='{type: piecewise, pieces: [
  {type: line, duration_s: 15, x0_m: 15, y0_m: 4, heading_rad: pi, speed_m_per_s: 1},
  {type: turn, duration_s: 15, x0_m: 0, y0_m: 4, theta0_rad: pi, rate_rad_per_s: pi/30},
  {type: line, duration_s: 12, x0_m: 0, y0_m: 4, heading_rad: 3*pi/2, speed_m_per_s: 1/3},
  {type: hold, x_m: 0, y_m: 0, theta_rad: 3*pi/2}]}'
# control.estimator_update pinned to euler: the default when these tables were measured; exact_hold is the default since issue 30, and these tables are not regenerated with it yet
run() { local dir=$1; shift; "$bin" run "$@" --set control.estimator_update=euler --out "$out/$dir" > /dev/null 2>&1 || true; }

for s in line garage parallel circle regulation; do
  run "$s-paper" "$s" --plant mujoco --set control.rate_hz=1000 --no-figure
done
run line-scaled line --plant mujoco --set control.rate_hz=1000 --set reference.speed_m_per_s=1 "${scaled[@]}" --no-figure
run garage-scaled garage --plant mujoco --set control.rate_hz=1000 --set "reference=$garage_slow" --set duration_s=60 "${scaled[@]}" --no-figure
for s in parallel circle regulation; do
  run "$s-scaled" "$s" --plant mujoco --set control.rate_hz=1000 "${scaled[@]}" --no-figure
done
run circle-scaled-fig circle --plant mujoco --set control.rate_hz=1000 "${scaled[@]}"
cp "$out/circle-scaled-fig/figure.png" docs/figures/physics_circle.png
run parallel-scaled-fig parallel --plant mujoco --set control.rate_hz=1000 "${scaled[@]}"
cp "$out/parallel-scaled-fig/figure.png" docs/figures/physics_parallel.png
for r in 1000 200 50; do
  run "circle-rate-$r" circle --plant mujoco --set control.rate_hz=$r "${scaled[@]}" --no-figure
  run "circle-ideal-rate-$r" circle --set control.rate_hz=$r --set actuator_limits.wheel_torque_n_m=3 "${scaled[@]}" --no-figure
  run "parallel-rate-$r" parallel --plant mujoco --set control.rate_hz=$r "${scaled[@]}" --no-figure
  run "parallel-ideal-rate-$r" parallel --set control.rate_hz=$r --set actuator_limits.wheel_torque_n_m=3 "${scaled[@]}" --no-figure
done
# a long run, to see where the estimates go
run circle-long circle --plant mujoco --set control.rate_hz=1000 --set duration_s=300 "${scaled[@]}" --no-figure
/usr/bin/python3 scripts/make_physics.py "$out" > docs/physics.md
echo "wrote docs/physics.md"
