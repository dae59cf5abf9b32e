#!/usr/bin/env bash
# Measures the reference limits of docs/scenarios.md (issue 19): the time and peak memory of
# each hostile input until its rejection, and a 7200 s run on an expression reference against
# the same circle as the built-in.
# usage: scripts/measure_reference_limits.sh [NHTRACK_BINARY]
set -u
bin=$(realpath "${1:-build/nhtrack}")
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
init='initial_state: {x_m: 0, y_m: 0, theta_rad: 0, v_m_per_s: 0, w_rad_per_s: 0}'
expr() {  # NAME DURATION X Y
  printf 'name: %s\nduration_s: %s\nreference: {type: expression, x: "%s", y: "%s"}\n%s\n' \
    "$1" "$2" "$3" "$4" "$init" > "$1.yaml"
}
measure() {  # LABEL CMD...: exit code, wall time, peak memory, first 100 characters of stderr
  local label=$1
  shift
  /usr/bin/time -f "%e %M" -o time.txt "$@" > /dev/null 2> err.txt
  local rc=$?
  read -r secs kb < <(tail -1 time.txt)
  printf '| %s | %s | %s s | %s MB | %s |\n' "$label" "$rc" "$secs" "$((kb / 1024))" \
    "$(grep -v '^Command' err.txt | head -1 | cut -c1-100)"
}
nest=t
for i in $(seq 200); do nest="sin($nest)"; done
expr nest 5 "$nest" t
prod=t
for i in $(seq 100); do prod="$prod*sin(t+$i)"; done
expr prod 5 "$prod" t
expr pole 5 "1/(t-1.1)" t
expr tan 5 "tan(t)" t
expr long 1e9 t 0.1*t
printf 'name: w\nduration_s: 5\nreference: {type: waypoints, points: [[0, 0], [%s, 0]]}\n%s\n' 1e6 "$init" > w6.yaml
printf 'name: w\nduration_s: 5\nreference: {type: waypoints, points: [[0, 0], [%s, 0]]}\n%s\n' 1e9 "$init" > w9.yaml
printf 'name: w\nduration_s: 5\nreference: {type: waypoints, points: [[0, 0], [10, 0]], max_jerk_m_per_s3: 1e12}\n%s\n' "$init" > wj.yaml
printf 'name: m\nduration_s: 5\nreference: {type: maneuver, goal: [0, -1.5, 0], turning_radius_m: 1e-12}\n%s\n' "$init" > mr.yaml
echo "| input | exit | time | peak memory | message |"
echo "|---|---|---|---|---|"
measure "expression nested 200 deep" "$bin" validate nest.yaml
measure "expression, 100-factor product" "$bin" validate prod.yaml
measure "expression 1/(t-1.1)" "$bin" validate pole.yaml
measure "expression tan(t)" "$bin" validate tan.yaml
measure "expression, duration_s 1e9" "$bin" validate long.yaml
measure "waypoints line of 1e6 m" "$bin" validate w6.yaml
measure "waypoints line of 1e9 m" "$bin" validate w9.yaml
measure "waypoints, jerk 1e12" "$bin" validate wj.yaml
measure "maneuver, radius 1e-12 m" "$bin" validate mr.yaml
# 7200 s: the built-in circle against the same circle as an expression
"$bin" show circle > circle.yaml
python3 - <<'PY'
s = open("circle.yaml").read()
s = s.replace("duration_s: 30", "duration_s: 7200", 1)
a, b = s.index("\nreference:\n") + 1, s.index("\nvelocity_controller:") + 1
open("circle7200.yaml", "w").write(s)
open("expr7200.yaml", "w").write(
    s[:a] + "reference:\n  type: expression\n  x: 5*sin(0.2*t)\n  y: -5*cos(0.2*t)\n" + s[b:])
PY
measure "run: built-in circle, 7200 s" "$bin" run circle7200.yaml --out c --no-figure --no-replay
measure "run: the circle as an expression, 7200 s" "$bin" run expr7200.yaml --out e --no-figure --no-replay
