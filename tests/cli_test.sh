#!/usr/bin/env bash
# End-to-end tests of the nhtrack command: exit codes, exact messages, no partial output.
# usage: cli_test.sh NHTRACK_BINARY SOURCE_DIR
set -u
bin=$(realpath "$1")
src=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }

# expect RC EXPECTED_STDERR -- CMD...
expect() {
  local rc=$1 want=$2
  shift 3
  local err got
  err=$("$@" 2>&1 >/dev/null)
  got=$?
  [ "$got" = "$rc" ] || fail "exit $got (want $rc): $*"
  [ "$err" = "$want" ] || fail "stderr of $*:
  got:  $err
  want: $want"
}

base='name: t
duration_s: 2
reference: {type: circle}
initial_state: {x_m: 0, y_m: 0, theta_rad: 0, v_m_per_s: 0, w_rad_per_s: 0}'

# --- bad input: one message, exit 2, nothing written --------------------------------
printf '%s\nrobot:\n  mass: 10\n' "$base" > unknown.yaml
expect 2 "unknown.yaml:6:3: robot.mass: mass: unknown key (did you mean 'mass_kg'?)" -- "$bin" run unknown.yaml --out o1
[ -e o1 ] && fail "bad scenario created its output directory"

printf '%s\nrobot: {mass_kg: heavy}\n' "$base" > type.yaml
expect 2 "type.yaml:5:18: robot.mass_kg: heavy: must be a number (digits, or a product/quotient with pi)" -- "$bin" run type.yaml --out o1

printf 'name: t\nreference: {type: circle}\ninitial_state: {x_m: 0, y_m: 0, theta_rad: 0, v_m_per_s: 0, w_rad_per_s: 0}\n' > missing.yaml
expect 2 "missing.yaml:1:1: duration_s: (missing): is required" -- "$bin" run missing.yaml --out o1

printf '%s\nrobot: {mass_kg: .inf}\n' "$base" > inf.yaml
expect 2 "inf.yaml:5:18: robot.mass_kg: inf: must be finite and > 0" -- "$bin" validate inf.yaml

printf '%s\nvelocity_controller: {epsilon: 0.6}\n' "$base" > eps.yaml
expect 2 "eps.yaml:5:32: velocity_controller.epsilon: 0.6: epsilon * (1 + gamma) = 0.8999999999999999 must be < 8/9 so that alpha stays > 0" -- "$bin" validate eps.yaml

printf 'name: t\nduration_s: 0\nreference: {type: circle}\ninitial_state: {x_m: 0, y_m: 0, theta_rad: 0, v_m_per_s: 0, w_rad_per_s: 0}\n' > dur.yaml
expect 2 "dur.yaml:2:13: duration_s: 0: must be finite and > 0" -- "$bin" run dur.yaml --out o1

printf '%s\nrobot: [1, 2\n' "$base" > malformed.yaml
expect 2 "malformed.yaml:6:1: (document): (end of file): malformed YAML: end of sequence flow not found" -- "$bin" run malformed.yaml --out o1

expect 2 "nope.yaml: scenario: nope.yaml: cannot read file (missing or not a regular file)" -- "$bin" validate nope.yaml
expect 2 "scenario: nope.yaml: is neither an existing file nor a built-in scenario (line, garage, parallel, circle, regulation)" -- "$bin" run nope.yaml
expect 2 "scenario: circel: is neither an existing file nor a built-in scenario (line, garage, parallel, circle, regulation); did you mean 'circle'?" -- "$bin" run circel
expect 2 "--set robot.mass_kg=-3: robot.mass_kg: -3: must be finite and > 0" -- "$bin" run circle --set robot.mass_kg=-3 --out o1
expect 2 "--set: robotmass: must have the form KEY=VALUE (e.g. robot.mass_kg=12)" -- "$bin" show circle --set robotmass
[ -e o1 ] && fail "a bad run created its output directory"

# unwritable output directory (a path below a regular file)
touch afile
expect 2 "--out: afile/sub: cannot create output directory: Not a directory" -- "$bin" run circle --out afile/sub

# a failed run does not overwrite a previous good one
"$bin" run circle --set duration_s=1 --out keep > /dev/null || fail "good run failed"
before=$(cat keep/summary.json keep/trace.csv | md5sum)
expect 2 "--set duration_s=-1: duration_s: -1: must be finite and > 0" -- "$bin" run circle --set duration_s=-1 --out keep
after=$(cat keep/summary.json keep/trace.csv | md5sum)
[ "$before" = "$after" ] || fail "a bad run changed a previous output"
ls -A keep | grep -q '\.tmp\.' && fail "temporary files left behind"

# --- usage errors ---------------------------------------------------------------------
expect 2 "nhtrack: unknown command 'runn'; did you mean 'run'?
run 'nhtrack --help' for the list of commands" -- "$bin" runn circle
expect 2 "nhtrack: unknown option '--ot' for 'nhtrack run'; did you mean '--out'?
run 'nhtrack run --help' for its options" -- "$bin" run circle --ot x
"$bin" run --help | grep -q 'out/<scenario name>' || fail "run --help does not show the --out default"
"$bin" --help | grep -q 'compare' || fail "--help lacks the subcommand table"

# --- divergence: exit 3, partial trace kept, status diverged -------------------------
"$bin" run line --set integrator.method=rk4 --set integrator.step_s=0.1 \
  --set 'torque_controller.kp=[10000, 10000]' --out div --no-figure > /dev/null 2> div.err
rc=$?
[ "$rc" = 3 ] || fail "diverged run exited $rc (want 3)"
grep -Eq '^nhtrack: run diverged: non-finite [a-z_]+(\[[0-9]\])? at t = [0-9.e+-]+ s$' div.err || fail "divergence message: $(cat div.err)"
grep -q '"status": "diverged"' div/summary.json || fail "summary lacks status diverged"
[ "$(wc -l < div/trace.csv)" -gt 2 ] || fail "partial trace not kept"

# --- a good run: CSV, JSON, non-empty PNG and SVG -----------------------------------
"$bin" run circle --set duration_s=3 --out good > good.out || fail "good run failed"
[ "$(head -c 4 good/figure.png | od -An -tx1 | tr -d ' ')" = "89504e47" ] || fail "figure.png is not a PNG"
[ -s good/figure.png ] || fail "figure.png empty"
grep -q '<svg' good/figure.svg || fail "figure.svg is not an SVG"
head -1 good/trace.csv | grep -q '^t_s,x_m,y_m,theta_rad' || fail "trace header lacks units"
[ "$(wc -l < good/trace.csv)" = 302 ] || fail "trace rows: $(wc -l < good/trace.csv) (want 301 + header)"
for k in scenario status t_end final_error max_abs_error_last_5s rms_error peak_abs_tau_bar \
  peak_abs_wheel_torque final_theta_hat final_tau_m_hat integrator wall_time_s rhs_evals; do
  grep -q "\"$k\"" good/summary.json || fail "summary.json lacks $k"
done
grep -q 'scenario circle: ok' good.out || fail "stdout summary"

# --- gnuplot missing: still CSV and JSON, and a note ---------------------------------
PATH=/nonexistent "$bin" run circle --set duration_s=1 --out nogp > nogp.out || fail "run without gnuplot failed"
grep -q 'figure skipped: gnuplot not found' nogp.out || fail "no figure-skipped note"
[ -s nogp/trace.csv ] && [ -s nogp/summary.json ] || fail "no CSV/JSON without gnuplot"
[ -e nogp/figure.png ] && fail "figure written without gnuplot"

# --- show is a valid scenario; list; compare -----------------------------------------
"$bin" show parallel --set robot.mass_kg=12 > shown.yaml || fail "show failed"
"$bin" validate shown.yaml > /dev/null || fail "show output does not validate"
grep -q 'mass_kg: 12' shown.yaml || fail "show did not apply the override"
[ "$("$bin" list | head -6 | grep -cE '^  (line|garage|parallel|circle|regulation) ')" = 5 ] || fail "list"
"$bin" run circle --set duration_s=3 --set torque_controller.adaptive=false --out fixed --no-figure > /dev/null
"$bin" compare good fixed --out cmp > cmp.out || fail "compare failed"
grep -q '^| good | circle | ok |' cmp.out || fail "compare table lacks the first run"
grep -q '^| fixed | circle | ok |' cmp.out || fail "compare table lacks the second run"
[ -s cmp/compare.png ] || fail "compare figure missing"
expect 2 "compare: nothere: has no summary.json (is it a finished run directory?)" -- "$bin" compare good nothere
cp -r good badtype && sed -i 's/"x_e": [-0-9.e]*/"x_e": "a"/' badtype/summary.json
expect 2 "compare: badtype/summary.json: has a field of the wrong type: [json.exception.type_error.302] type must be number, but is string" -- "$bin" compare good badtype --out cmp2
[ -e cmp2 ] && fail "a bad compare created its output directory"

# --- sweep and merge ----------------------------------------------------------------
expect 2 "--vary: robot.mas_kg=rel(50%): key robot.mas_kg: unknown key (did you mean 'mass_kg'?)" -- "$bin" sweep circle --runs 2 --seed 1 --vary 'robot.mas_kg=rel(50%)' --out sw0
expect 2 "--seed: (missing): is required when a --vary draws random values" -- "$bin" sweep circle --runs 2 --vary 'robot.mass_kg=rel(50%)' --out sw0
expect 2 "--shard: 3/2: must be K/M with 1 <= K <= M (e.g. 2/8)" -- "$bin" sweep circle --runs 2 --seed 1 --shard 3/2 --vary 'robot.mass_kg=rel(50%)' --out sw0
[ -e sw0 ] && fail "a bad sweep created its output directory"
sw="$bin sweep circle --set duration_s=2 --runs 9 --seed 3 --vary robot.mass_kg=rel(50%) --vary velocity_controller.k1_per_s=grid(2,4)"
$sw --threads 2 --out swall > /dev/null 2>&1 || fail "sweep failed"
$sw --threads 1 --shard 1/2 --out swa > /dev/null 2>&1 || fail "shard 1 failed"
$sw --threads 1 --shard 2/2 --out swb > /dev/null 2>&1 || fail "shard 2 failed"
"$bin" merge swb swa --out swm > /dev/null || fail "merge failed"
cmp -s swall/runs.csv swm/runs.csv || fail "merged runs.csv differs from the unsharded one"
[ "$(wc -l < swall/runs.csv)" = 10 ] || fail "runs.csv rows"
grep -q '"throughput_runs_per_s"' swall/sweep.json || fail "sweep.json lacks throughput"
expect 2 "merge: 2/2: shard is missing" -- "$bin" merge swa --out swm2

expect 2 "--vary: robot.mass_kg=grid(3): varies robot.mass_kg a second time (first: robot.mass_kg=grid(1,2))" -- "$bin" sweep circle --vary 'robot.mass_kg=grid(1,2)' --vary 'robot.mass_kg=grid(3)' --out sw0

# a re-run without a figure does not leave the earlier figure beside the new trace
"$bin" run circle --set duration_s=1 --out refig > /dev/null || fail "refig run"
[ -s refig/figure.png ] || fail "refig first figure"
"$bin" run circle --set duration_s=1 --out refig --no-figure > /dev/null || fail "refig rerun"
[ -e refig/figure.png ] && fail "stale figure.png left from the earlier run"

# --- plants ----------------------------------------------------------------------------
expect 2 "--plant: gazebo: must be ideal, mujoco or mujoco:PATH.xml" -- "$bin" run circle --plant gazebo
printf '<mujoco><worldbody><body name="chassis"></worldbody></mujoco>\n' > broken.xml
"$bin" run circle --plant mujoco:broken.xml --set control.rate_hz=1000 --out mjbad > /dev/null 2> mjbad.err
[ $? = 2 ] || fail "broken MJCF exit code"
grep -q '^plant.model: broken.xml: MuJoCo could not load the model: ' mjbad.err || fail "broken MJCF message: $(cat mjbad.err)"
[ -e mjbad ] && fail "broken MJCF left output"
"$bin" run circle --plant mujoco --set duration_s=2 --out mj > mj.out 2> mj.err || fail "mujoco run failed: $(cat mj.err)"
grep -q 'using 1000 Hz' mj.err || fail "no note about the default rate"
[ -s mj/trace_ideal.csv ] && [ -s mj/figure.png ] || fail "mujoco run lacks the ideal overlay or figure"
grep -q '"type": "mujoco"' mj/summary.json || fail "summary lacks the plant"

if [ "$fails" -gt 0 ]; then
  echo "$fails failure(s)"
  exit 1
fi
echo "all CLI checks passed"
