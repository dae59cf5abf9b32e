#!/usr/bin/env bash
# nhtrack identify from the command line (issue 31, item 3; docs/identify.md):
#  - `excite` with the field profile on robots unlike the paper's, then identify from the
#    trace's wheel speeds and from 4096-count encoder angles: M and I within 3 %, c and d within
#    20 %, and the angles' estimates agree with the speeds' (scripts/identify_table.py --check);
#  - identified.yaml pastes into a scenario that validates;
#  - an unexciting log (field_circle's constant speed) is exit 2 naming mass_kg, nothing written;
#  - bad input: the exact messages, exit 2, nothing written.
# usage: identify_test.sh NHTRACK_BIN SOURCE_DIR
set -u
bin=$1
src=$2
. "$src/tests/expect.sh"
IDENTIFY_SRC=$src
. "$src/scripts/identify_robots.sh"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cd "$tmp" || exit 1

# (b) the robots, (e) wheel angles against wheel speeds
specs=()
for row in "${IDENTIFY_ROBOTS[@]}"; do
  set -- $row
  [ "$1" = paper ] && continue
  excite_and_identify "$bin" "$tmp" "$@" || fail "excite_and_identify $row"
  specs+=("$1:$2:$3")
done
/usr/bin/python3 "$src/scripts/identify_table.py" --check "$tmp" "${specs[@]}" || fail "identify_table.py --check"

# the block pastes into a scenario
{
  echo "duration_s: 1"
  echo "reference: {type: line, speed_m_per_s: 1}"
  echo "initial_state: {x_m: 0, y_m: 0, theta_rad: 0, v_m_per_s: 0, w_rad_per_s: 0}"
  echo "robot: {mass_kg: 60, yaw_inertia_kg_m2: 6, wheel_radius_m: 0.15, half_track_m: 0.3}"
  grep -v '^#' large/speeds/identified.yaml
} > pasted.yaml
"$bin" validate pasted.yaml > /dev/null 2> err.txt || fail "identified.yaml does not validate: $(cat err.txt)"
m=$(/usr/bin/python3 -c "import json; print(json.load(open('large/speeds/identified.json'))['mass_kg']['value'])")
"$bin" show pasted.yaml | grep -q "nominal_mass_kg: $m" || fail "show pasted.yaml lacks nominal_mass_kg: $m"

# (c) constant speed: the mass is not determined (the Coulomb level is marginal there: the wheel
# speeds span 7.9 to 10.5 rad/s only, and its sd, 14 % with the events solver, may be named too)
"$bin" run field_circle --out circle --no-figure --no-replay --set control.rate_hz=100 \
  --set disturbance.enabled=false --set duration_s=120 > /dev/null || fail "field_circle run"
err=$("$bin" identify circle --out circle_id "${IDENTIFY_MOTOR[@]}" 2>&1 > /dev/null)
rc=$?
[ "$rc" = 2 ] || fail "identify on a circle: exit $rc (want 2)"
case "$err" in
  "circle/trace.csv: mass_kg: "*": not determined: sd "*" is more than 10 % of the estimate (identify.max_relative_sd); the log's filtered acceleration |dv/dt| never exceeds "*" m/s^2; drive an exciting reference (the built-in scenario excite, docs/identify.md)") ;;
  "circle/trace.csv: mass_kg: "*": not determined: sd "*" is more than 10 % of the estimate (identify.max_relative_sd); the log's filtered acceleration |dv/dt| never exceeds "*" m/s^2; not determined either: coulomb_friction_n_m; drive an exciting reference (the built-in scenario excite, docs/identify.md)") ;;
  *) fail "identify on a circle: $err" ;;
esac
[ ! -e circle_id ] || fail "identify on a circle wrote circle_id/"

# (d) bad input: exact messages, nothing written
printf 't_s,v_m_per_s,w_rad_per_s,tau_right_n_m\n0,0,0,0\n' > nocol.csv
expect 2 "nocol.csv:1:1: header: t_s,v_m_per_s,w_rad_per_s,tau_right_n_m: has no column tau_left_n_m (required: t_s, tau_right_n_m, tau_left_n_m, and v_m_per_s, w_rad_per_s or phi_right_rad, phi_left_rad; other columns are ignored)" \
  -- "$bin" identify nocol.csv --set robot.wheel_radius_m=0.1 --set robot.half_track_m=0.25 --out o1
printf 't_s,v_m_per_s,w_rad_per_s,tau_right_n_m,tau_left_n_m\n0,0,0,0,0\n0.01,0.1,0,1x,0\n' > nan.csv
expect 2 "nan.csv:3:12: tau_right_n_m: 1x: must be a number" \
  -- "$bin" identify nan.csv --set robot.wheel_radius_m=0.1 --set robot.half_track_m=0.25 --out o2
printf 't_s,v_m_per_s,w_rad_per_s,tau_right_n_m,tau_left_n_m\n0,0,0,0,0\n0.02,0,0,0,0\n0.01,0,0,0,0\n' > back.csv
expect 2 "back.csv:4:1: t_s: 0.01: must be greater than the previous row's 0.02 (t strictly increasing)" \
  -- "$bin" identify back.csv --set robot.wheel_radius_m=0.1 --set robot.half_track_m=0.25 --out o3
printf 't_s,v_m_per_s,w_rad_per_s,tau_right_n_m,tau_left_n_m\n0,0,0,0,0\n0.01,0,0,0\n' > short_row.csv
expect 2 "short_row.csv:3:11: row: 4 fields: must have 5 fields, like the header" \
  -- "$bin" identify short_row.csv --set robot.wheel_radius_m=0.1 --set robot.half_track_m=0.25 --out o4
expect 2 "robot.wheel_radius_m: 0: must be > 0 (give it with --set robot.wheel_radius_m=R when the log is not a run directory)" \
  -- "$bin" identify back.csv --out o5
expect 2 "--set identify.filter_time_constant=0.2: identify.filter_time_constant: 0.2: unknown key for identify (did you mean 'identify.filter_time_constant_s'?)" \
  -- "$bin" identify back.csv --set identify.filter_time_constant=0.2 --out o6
expect 2 "--set identify.signals=angles: identify.signals: angles: must be wheel_speeds or wheel_angles" \
  -- "$bin" identify back.csv --set identify.signals=angles --out o7
expect 2 "RUN_DIR_OR_CSV: nothere.csv: no such file or directory" -- "$bin" identify nothere.csv --out o8
head -c 3000 large/trace.csv > cut.csv  # a log cut short: too short, not a crash
err=$("$bin" identify cut.csv --set robot.wheel_radius_m=0.15 --set robot.half_track_m=0.3 --out o9 2>&1 > /dev/null)
rc=$?
[ "$rc" = 2 ] || fail "a cut log: exit $rc (want 2): $err"
for o in o1 o2 o3 o4 o5 o6 o7 o8 o9; do [ ! -e "$o" ] || fail "$o was written"; done

echo "identify: $fails failures"
exit $((fails > 0))
