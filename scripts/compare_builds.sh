#!/usr/bin/env bash
# Whether two builds of the command give the same results, byte for byte (docs/build.md): every
# built-in, the circle with internal models of each size q = 1 to 4 (tests/data/internal_model,
# non-diagonal P) in the continuous and the sampled-data loop (exact hold, 100 Hz), the circle
# on MuJoCo, a sweep and a sweep run as two shards and merged. Compares trace.csv, runs.csv and
# summary.json without the lines that may differ between builds (wall_time_s, the model's path,
# and `"identification": null`, the key a run without the composite or least-squares estimator
# has had since 81d5e2e: its absence in an older build is not a difference in results).
#   usage: bash scripts/compare_builds.sh OLD_NHTRACK NEW_NHTRACK
#   e.g.   bash scripts/compare_builds.sh /tmp/old/build/nhtrack build/nhtrack
# Prints one line per case and exits 1 if any output differs (2 on bad usage).
set -euo pipefail
if [ $# -ne 2 ] || [ ! -x "$1" ] || [ ! -x "$2" ]; then
  echo "usage: bash scripts/compare_builds.sh OLD_NHTRACK NEW_NHTRACK (two executables)" >&2
  exit 2
fi
old=$(realpath "$1")
new=$(realpath "$2")
cd "$(dirname "$0")/.."
data=$PWD/tests/data/internal_model
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
differ=0

# compare TAG FILE...: the files of out/old/TAG and out/new/TAG
compare() {
  local tag=$1 f bad=""
  shift
  for f in "$@"; do
    if [ "$f" = summary.json ]; then
      cmp -s <(grep -v '"wall_time_s"\|"model"\|"identification": null' "$out/old/$tag/$f") \
        <(grep -v '"wall_time_s"\|"model"\|"identification": null' "$out/new/$tag/$f") || bad+=" $f"
    else
      cmp -s "$out/old/$tag/$f" "$out/new/$tag/$f" || bad+=" $f"
    fi
  done
  if [ -n "$bad" ]; then
    differ=1
    printf '%-24s DIFFERS in%s\n' "$tag" "$bad"
  else
    printf '%-24s same\n' "$tag"
  fi
}

# run TAG ARGS...: `nhtrack run ARGS` with both builds
run() {
  local tag=$1 b bin
  shift
  for b in old new; do
    bin=$old
    [ $b = new ] && bin=$new
    "$bin" run "$@" --out "$out/$b/$tag" --no-figure --no-replay > /dev/null 2> "$out/$b.$tag.err" ||
      { echo "$tag: the $b build failed:" >&2; cat "$out/$b.$tag.err" >&2; exit 1; }
  done
  compare "$tag" trace.csv summary.json
}

builtins=$("$new" list | sed -n '/^built-in scenarios/,/^[a-z]/p' | awk '/^  [a-z_]+ /{print $1}')
for n in $builtins; do run "$n" "$n"; done
for q in 1 2 3 4; do
  run "circle_q$q" "$data/circle_q$q.yaml"
  run "circle_q${q}_sampled" "$data/circle_q$q.yaml" --set control.rate_hz=100 \
    --set control.estimator_update=exact_hold
done
# the sampled-data loop's options, each held by nhtrack::Controller (issue 30): the Euler
# update, sensing with latency, quantisation, saturation with frozen adaptation, the
# regressor's low-pass, a duration that is not a whole number of periods, MuJoCo. The key
# control.estimator_update is given in each (its default changed from euler to exact_hold in
# issue 30); the Euler run's summary gained the warning euler_estimator then, so only its
# trace is compared. Against a build before issue 30, the two MuJoCo runs differ by about 1e-12
# (saturated 94 % of the time): a frozen tau_m_hat is now held exactly, where the old exact
# hold moved it in its last bits (docs/robustness.md)
hold=(--set control.estimator_update=exact_hold)
run circle_mujoco circle --plant mujoco --set duration_s=20 "${hold[@]}"
sampled=(--set control.rate_hz=100 --set duration_s=20 "${hold[@]}")
for b in old new; do
  bin=$old
  [ $b = new ] && bin=$new
  "$bin" run circle --set control.rate_hz=100 --set duration_s=20 --set control.estimator_update=euler \
    --out "$out/$b/circle_euler" --no-figure --no-replay > /dev/null 2>&1
done
compare circle_euler trace.csv
run circle_sensed circle "${sampled[@]}" --set sensing.pose=fused --set sensing.velocity=encoders \
  --set sensing.encoders.counts_per_rev=4096 --set sensing.localization.rate_hz=50 \
  --set sensing.localization.position_sd_m=0.001 --set sensing.seed=3 --set control.latency_s=0.005
run circle_saturated circle "${sampled[@]}" --set actuator_limits.wheel_torque_n_m=1.5 \
  --set actuator.torque_resolution_n_m=0.01
run circle_filtered circle "${sampled[@]}" \
  --set torque_controller.robust.regressor_velocity_time_constant_s=0.05
run circle_odd_duration circle --set control.rate_hz=100 --set duration_s=10.005 "${hold[@]}"
run park_mujoco park_parallel --plant mujoco --set control.rate_hz=200 "${hold[@]}"

# sweep ARGS...: the same sweep with both builds, whole and as two merged shards
for b in old new; do
  bin=$old
  [ $b = new ] && bin=$new
  args=(park_parallel --runs 8 --seed 7 --vary 'robot.mass_kg=rel(20%)'
    --vary 'initial_state.theta_rad=uniform(-0.1,0.1)')
  "$bin" sweep "${args[@]}" --out "$out/$b/sweep" > /dev/null 2>&1
  "$bin" sweep "${args[@]}" --shard 1/2 --out "$out/$b/shard1" > /dev/null 2>&1
  "$bin" sweep "${args[@]}" --shard 2/2 --out "$out/$b/shard2" > /dev/null 2>&1
  "$bin" merge "$out/$b/shard1" "$out/$b/shard2" --out "$out/$b/merged" > /dev/null 2>&1
done
compare sweep runs.csv
compare merged runs.csv
exit $differ
