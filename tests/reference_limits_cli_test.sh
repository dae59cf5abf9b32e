#!/usr/bin/env bash
# The reference limits through the command (issue 19): hostile inputs end with exit 2, one
# message naming the user's key, nothing written, within seconds.
# usage: reference_limits_cli_test.sh NHTRACK_BINARY SOURCE_DIR
set -u
bin=$(realpath "$1")
src=$(realpath "$2")
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
. "$src/tests/expect.sh"
init='initial_state: {x_m: 0, y_m: 0, theta_rad: 0, v_m_per_s: 0, w_rad_per_s: 0}'

# a pole inside the run, found at load time with its time
printf 'name: t\nduration_s: 5\nreference: {type: expression, x: "1/(t-1.1)", y: t}\n%s\n' "$init" > pole.yaml
expect 2 "pole.yaml:3:34: reference.x: 1/(t-1.1): has a pole or a jump near t = 1.0999999999985448 s (the position does not follow from the velocity there); it must be smooth and finite over the run" -- timeout 10 "$bin" run pole.yaml --out o1
[ -e o1 ] && fail "a rejected run created its output directory"

# a NUL byte in a YAML string: shown, and the rule kept
printf 'name: t\nduration_s: 5\nreference: {type: expression, x: "sin(t)\\0abc", y: t}\n%s\n' "$init" > nul.yaml
expect 2 'nul.yaml:3:34: reference.x: sin(t)\x00abc: contains a NUL byte; remove it' -- "$bin" validate nul.yaml

# the table of a very long run is bounded, and the error names duration_s
printf 'name: t\nduration_s: 1e9\nreference: {type: expression, x: t, y: 0.1*t}\n%s\n' "$init" > long.yaml
expect 2 "long.yaml:2:13: duration_s: 1e+09: needs more than 1e+07 heading-table entries of 4 operations each (one per 0.25 s at least); at most 1e7 entries and 2e8 operations are supported" -- timeout 10 "$bin" validate long.yaml

# a manoeuvre's radius is checked before OMPL (1e-12 m aborted the process)
printf 'name: t\nduration_s: 5\nreference: {type: maneuver, goal: [0, -1.5, 0], turning_radius_m: 1e-12}\n%s\n' "$init" > radius.yaml
expect 2 "radius.yaml:3:67: reference.turning_radius_m: 1e-12: must be >= 0.01 m" -- "$bin" validate radius.yaml

# the documented reference.start[i] of a manoeuvre that starts at initial_state
"$bin" show park_parallel --set 'reference.start[0]=0.5' > start.yaml 2>&1 || fail "reference.start[0] was rejected: $(cat start.yaml)"
grep -q 'start: \[0.5, 0, 0\]' start.yaml || fail "reference.start[0] did not set start: $(grep -n start start.yaml)"

# a new reference in --set is blamed on --set, not on the built-in's file
expect 2 "--set reference={type: expression, x: t}: reference.y: (missing): is required when type is expression" -- "$bin" run line --set 'reference={type: expression, x: t}' --out o2
[ -e o2 ] && fail "a rejected run created its output directory"

[ "$fails" = 0 ] && echo "ok"
exit $((fails > 0))
