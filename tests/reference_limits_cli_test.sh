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

# a samples file of 2e5 rows: the spline's system in band storage (a general sparse LU took
# 527 MB and the whole file 2.5 GB at 1e6 rows; now about 0.5 kB a row)
awk 'BEGIN { print "t_s,x_m,y_m"; for (i = 0; i < 200000; i++) printf "%.3f,%.9f,%.9f\n", i * 0.01, 5 * sin(0.0005 * i), 5 - 5 * cos(0.0005 * i) }' > rows2e5.csv
printf 'name: t\nduration_s: 1\nreference: {type: samples, file: rows2e5.csv}\n%s\n' "$init" > rows2e5.yaml
/usr/bin/time -f '%M' -o mem timeout 60 "$bin" validate rows2e5.yaml > out 2>&1 || fail "a 2e5-row samples file: $(cat out)"
echo "2e5-row samples file: peak RSS $(tail -n 1 mem) kB"
# the bound is for the Release build: ASan's shadow memory and quarantine tripled it (585 MB)
if [ "${NHTRACK_SANITIZED:-0}" != 1 ]; then
  [ "$(tail -n 1 mem)" -lt 200000 ] || fail "a 2e5-row samples file took $(tail -n 1 mem) kB (limit 200000)"
fi
# more than 1e6 rows: rejected at the first row past the limit, naming it
awk 'BEGIN { print "t_s,x_m,y_m"; for (i = 0; i <= 1000000; i++) printf "%d,%d,0\n", i, i }' > rows1e6.csv
printf 'name: t\nduration_s: 1\nreference: {type: samples, file: rows1e6.csv}\n%s\n' "$init" > rows1e6.yaml
expect 2 "$work/rows1e6.csv:1000002:1: rows: more than 1000000: a samples file may have at most 1000000 rows (docs/scenarios.md, limits); thin it out or split it into pieces" -- timeout 60 "$bin" validate rows1e6.yaml

# samples that end in motion, in a run that lasts past them: v_r would step to 0 at the hold
awk 'BEGIN { print "t_s,x_m,y_m"; for (i = 0; i < 10; i++) printf "%.1f,%.2f,0\n", 0.1 * i, 0.05 * i }' > moving.csv
printf 'name: t\nduration_s: 3\nreference: {type: samples, file: moving.csv}\n%s\n' "$init" > moving.yaml
expect 2 "$work/moving.csv:11:1: t_s: 0.9: the samples end at 0.5 m/s and the run lasts past them (duration_s = 3 s): the hold that follows would step v_r to 0; end the samples at rest (v_m_per_s = 0 on the last row) or end the run at 0.9 s" -- "$bin" validate moving.yaml
# the same samples in a run that ends with them, and samples that end at rest, are accepted
printf 'name: t\nduration_s: 0.9\nreference: {type: samples, file: moving.csv}\n%s\n' "$init" > moving_short.yaml
"$bin" validate moving_short.yaml > out 2>&1 || fail "samples ending with the run: $(cat out)"
awk 'BEGIN { print "t_s,x_m,y_m,v_m_per_s"; for (i = 0; i < 10; i++) { s = 0.1 * i; printf "%.1f,%.6f,0,%s\n", s, 0.45 * s * s - 0.3333333333 * s * s * s, (i == 9 ? "0" : "0.5") } }' > resting.csv
printf 'name: t\nduration_s: 3\nreference: {type: samples, file: resting.csv, max_speed_mismatch_m_per_s: .inf}\n%s\n' "$init" > resting.yaml
"$bin" validate resting.yaml > out 2>&1 || fail "samples ending at rest: $(cat out)"

# animate: the frame count is bounded before a frame is drawn (--speed 1e-300 wrote a 0-byte
# file with exit 0; a corrupt trace time of 1e12 s never finished)
"$bin" run line --set duration_s=1 --out anim --no-figure > /dev/null 2>&1 || fail "run line for animate"
expect 2 "--speed: 1e-300: gives 3e+301 frames for t = 0 to 1 s at 30 fps; at most 100000 frames are made (raise --speed, lower --fps, or check the trace's t_s)" -- timeout 20 "$bin" animate anim --speed 1e-300 --out slow.gif
[ -e slow.gif ] && fail "a rejected animate wrote slow.gif"
awk -F, 'NR == 1 { print; next } { $1 = (NR == 3 ? "1e12" : $1); print }' OFS=, anim/trace.csv | head -n 3 > corrupt.csv
mkdir -p corrupt && cp anim/summary.json corrupt/ && mv corrupt.csv corrupt/trace.csv
expect 2 "--speed: 1: gives 3e+13 frames for t = 0 to 1e+12 s at 30 fps; at most 100000 frames are made (raise --speed, lower --fps, or check the trace's t_s)" -- timeout 20 "$bin" animate corrupt --out corrupt.gif

# the reference preview pads its time panels: park_parallel's -1/m curvature (a 1 m reverse
# turn) lay on the axis border. A gnuplot first on PATH keeps the script; run again without a
# terminal, each panel prints its y range and its data's, and panel (c)'s range must reach
# below the data's minimum.
if command -v gnuplot > /dev/null; then
  mkdir -p gp
  cat > gp/gnuplot <<GP
#!/bin/sh
cp "\$1" $work/gp/script.gp
for f in \$(grep -o "[^' ]*\\.tmp\\.[0-9]*" "\$1" | sort -u); do mkdir -p "$work/gp/\$(dirname "\$f")"; cp "\$f" "$work/gp/\$f"; done
exec $(command -v gnuplot) "\$@"
GP
  chmod +x gp/gnuplot
  PATH="$work/gp:$PATH" "$bin" reference park_parallel --out refp > /dev/null 2>&1 || fail "reference park_parallel"
  # the PNG half of the script on no terminal, each plot followed by its ranges
  (cd gp && awk '/^set terminal svg/ { exit } /^set terminal/ { print "set terminal unknown"; next } /^set output/ { next }
     { print } /^plot / { print "print GPVAL_Y_MIN, GPVAL_DATA_Y_MIN, GPVAL_Y_MAX, GPVAL_DATA_Y_MAX" }' script.gp > ranges.gp &&
   gnuplot ranges.gp 2>&1 | grep -E '^-?[0-9]' > ranges.txt)
  # the third plot is panel (c): turn rate and curvature
  sed -n 3p gp/ranges.txt | awk 'NF == 4 { ok = $1 < $2 && $3 > $4 } END { exit !ok }' ||
    fail "panel (c)'s y range '$(sed -n 3p gp/ranges.txt)' does not pad the data (y_min, data_min, y_max, data_max)"
fi

[ "$fails" = 0 ] && echo "ok"
exit $((fails > 0))
