#!/usr/bin/env bash
# End-to-end tests of the nhtrack command: exit codes, exact messages, no partial output.
# usage: cli_test.sh NHTRACK_BINARY SOURCE_DIR
set -u
bin=$(realpath "$1")
src=$(realpath "$2")
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
. "$src/tests/expect.sh"

base='name: t
duration_s: 2
reference: {type: circle}
initial_state: {x_m: 0, y_m: 0, theta_rad: 0, v_m_per_s: 0, w_rad_per_s: 0}'

# --- bad input: one message, exit 2, nothing written --------------------------------
printf '%s\nrobot:\n  mass: 10\n' "$base" > unknown.yaml
expect 2 "unknown.yaml:6:3: robot.mass: mass: unknown key (did you mean 'mass_kg'?)" -- "$bin" run unknown.yaml --out o1
[ -e o1 ] && fail "bad scenario created its output directory"
# a misspelt required key is named with the nearest key, not reported as missing
printf '%s\n' "$base" | sed 's/^duration_s:/duraton_s:/' > typo.yaml
expect 2 "typo.yaml:2:1: duraton_s: duraton_s: unknown key (did you mean 'duration_s'?)" -- "$bin" validate typo.yaml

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

# --version: the project's version from CMake, on stdout, exit 0
v=$("$bin" --version 2>&1); rc=$?
[ "$rc" = 0 ] && [ "$v" = "nhtrack $(sed -n 's/^project(nhtrack VERSION \([0-9.]*\).*/\1/p' "$src/CMakeLists.txt")" ] ||
  fail "--version: exit $rc, printed '$v'"
expect 2 "scenario: nope.yaml: is neither an existing file nor a built-in scenario (line, garage, parallel, circle, regulation, figure_eight, waypoints_loop, park_parallel, park_garage, park_slot, park_bay, dock, field_circle, field_park, excite)" -- "$bin" validate nope.yaml
expect 2 "scenario: nope.yaml: is neither an existing file nor a built-in scenario (line, garage, parallel, circle, regulation, figure_eight, waypoints_loop, park_parallel, park_garage, park_slot, park_bay, dock, field_circle, field_park, excite)" -- "$bin" run nope.yaml
expect 2 "scenario: circel: is neither an existing file nor a built-in scenario (line, garage, parallel, circle, regulation, figure_eight, waypoints_loop, park_parallel, park_garage, park_slot, park_bay, dock, field_circle, field_park, excite); did you mean 'circle'?" -- "$bin" run circel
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
# obstacles are filled brown (#8d6e63) in panel (a) and listed in summary.json; none without
"$bin" run line --set 'reference={type: line, x0_m: 0, y0_m: 0, heading_rad: 0, speed_m_per_s: 0.5}' \
  --set 'initial_state={x_m: 0, y_m: 0, theta_rad: 0, v_m_per_s: 0.5, w_rad_per_s: 0}' \
  --set disturbance.enabled=false --set duration_s=6 \
  --set 'obstacles=[{center: [1.5, 1], size: [1, 0.5], yaw_rad: 0.3}, {points: [[3.5, -0.5], [4, -0.5], [3.7, 0.6]]}]' \
  --out obfig > /dev/null || fail "obstacle run with a figure"
/usr/bin/python3 "$src/tests/image_stats.py" colour obfig/figure.png 8d6e63 5000 1000000 || fail "the figure does not fill the obstacles"
/usr/bin/python3 "$src/tests/image_stats.py" colour good/figure.png 8d6e63 0 20 || fail "a figure without obstacles has their colour"
/usr/bin/python3 - obfig/summary.json <<'EOF' || fail "summary.json's obstacles are not the scenario's polygons"
import json, math, sys
o = json.load(open(sys.argv[1]))["obstacles"]
c, s = math.cos(0.3), math.sin(0.3)
box = [[1.5 + c * dx - s * dy, 1 + s * dx + c * dy] for dx, dy in [(-0.5, -0.25), (0.5, -0.25), (0.5, 0.25), (-0.5, 0.25)]]
assert len(o) == 2 and o[1] == [[3.5, -0.5], [4, -0.5], [3.7, 0.6]], o
# the rectangle's corners, in some order and starting point
assert sorted(map(tuple, (map(lambda p: round(p, 12), q) for q in o[0]))) == sorted(map(tuple, (map(lambda p: round(p, 12), q) for q in box))), o[0]
EOF
grep -q '"obstacles"' good/summary.json && fail "a run without obstacles lists some"
head -1 good/trace.csv | grep -q '^t_s,x_m,y_m,theta_rad' || fail "trace header lacks units"
[ "$(wc -l < good/trace.csv)" = 302 ] || fail "trace rows: $(wc -l < good/trace.csv) (want 301 + header)"
for k in scenario status t_end final_error max_abs_error_last_5s rms_error peak_abs_tau_bar \
  peak_abs_wheel_torque final_theta_hat final_tau_m_hat integrator wall_time_s rhs_evals; do
  grep -q "\"$k\"" good/summary.json || fail "summary.json lacks $k"
done
grep -Eq '^circle: (converged|not converged): [0-9.e+-]+ m and [0-9.e+-]+ rad from the reference at t = 3 s$' good.out || fail "stdout summary: $(head -1 good.out)"
grep -q '"outcome": "' good/summary.json || fail "summary.json lacks outcome"
grep -q '"warnings": \[' good/summary.json || fail "summary.json lacks warnings"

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
# the ideal-model ghost of an MJCF is that model's effective M and I (the tug: 25.4 kg,
# 1.304 kg m^2), not the scenario's 10 kg robot block
"$bin" run circle --plant mujoco:"$src/models/tug.xml" --set plant.chassis_body=tug_base --set plant.right_actuator=tug_drive_right --set plant.left_actuator=tug_drive_left --set control.rate_hz=1000 --set duration_s=1 --out mjtug --no-figure > /dev/null 2>&1 || fail "tug run"
/usr/bin/python3 - mjtug <<'EOF' || fail "the tug's ideal ghost is not the tug's effective M and I"
import json, sys
m = json.load(open(sys.argv[1] + "/summary.json"))["plant"]
g = json.load(open(sys.argv[1] + "/summary_ideal.json"))["plant"]
print("tug", m["effective_mass_kg"], m["effective_yaw_inertia_kg_m2"], "ghost", g["effective_mass_kg"], g["effective_yaw_inertia_kg_m2"])
assert abs(m["effective_mass_kg"] - 25.4) < 1e-6 and abs(m["effective_yaw_inertia_kg_m2"] - 1.3041666667) < 1e-6
assert g["effective_mass_kg"] == m["effective_mass_kg"] and g["effective_yaw_inertia_kg_m2"] == m["effective_yaw_inertia_kg_m2"]
EOF
grep -q "the MJCF's effective M = 25.4 kg, I = 1.304 kg m²" mjtug/replay.html || fail "the tug replay's title does not name the ghost's M and I"

# --- outcome, warnings and --strict ------------------------------------------------------
"$bin" run parallel --out par --no-figure > par.out; rc=$?
[ "$rc" = 0 ] || fail "parallel without --strict exited $rc"
[ "$(head -1 par.out)" = "parallel: not converged: 1.61 m and 0.114 rad from the reference at t = 40 s" ] || fail "parallel line: $(head -1 par.out)"
grep -q '"outcome": "not_converged"' par/summary.json || fail "parallel outcome"
"$bin" run parallel --out par --no-figure --strict > /dev/null; rc=$?
[ "$rc" = 4 ] || fail "parallel --strict exited $rc (want 4)"
"$bin" run line --out ln --no-figure --strict > ln.out; rc=$?
grep -q '"outcome": "converged"' ln/summary.json || fail "line outcome"
grep -q '"code": "estimate_negative"' ln/summary.json || fail "line estimate_negative warning"
[ "$rc" = 5 ] || fail "line --strict with a warning exited $rc (want 5)"
grep -q '^  warning: estimate_negative: ' ln.out || fail "warning not printed"
# a clean, converged run passes --strict: on its resting reference from the start
printf 'name: rest\nduration_s: 2\nreference: {type: fixed_pose, x_m: 1, y_m: 2, theta_rad: 0.5}\ninitial_state: {x_m: 1, y_m: 2, theta_rad: 0.5, v_m_per_s: 0, w_rad_per_s: 0}\ndisturbance: {enabled: false}\n' > rest.yaml
"$bin" run rest.yaml --out rest --no-figure --strict > /dev/null; rc=$?
[ "$rc" = 0 ] || fail "clean converged run --strict exited $rc"
# a wall across the line 30 m along it: outcome collided, --strict exits 6; a sweep counts it
wall='obstacles=[{center: [21.2, 21.2], size: [0.5, 40], yaw_rad: pi/4}]'
"$bin" run line --set "$wall" --set duration_s=10 --out lbox --no-figure --strict > lbox.out; rc=$?
[ "$rc" = 6 ] || fail "line into a box --strict exited $rc (want 6)"
grep -q '"outcome": "collided"' lbox/summary.json || fail "line into a box: outcome $(grep outcome lbox/summary.json)"
grep -Eq '^line: collided: the footprint met obstacles\[0\] at t = [0-9.]+ s$' lbox.out || fail "collided line: $(head -1 lbox.out)"
"$bin" sweep line --runs 2 --seed 1 --vary 'robot.mass_kg=rel(10%)' --set "$wall" --set duration_s=10 --out lboxsw --strict > /dev/null 2>&1; rc=$?
[ "$rc" = 6 ] || fail "sweep into a box --strict exited $rc (want 6)"
grep -q '"collided": 2' lboxsw/sweep.json || fail "sweep.json lacks the collided count"
# a box on a straight 0.5 m/s reference, started on it: the front (0.2 m ahead of the axle)
# reaches the box's face at x = 2 at (2 - 0.2) / 0.5 = 3.6 s, on both plants
printf 'name: boxline\nduration_s: 5\nreference: {type: line, x0_m: 0, y0_m: 0, heading_rad: 0, speed_m_per_s: 0.5}\ninitial_state: {x_m: 0, y_m: 0, theta_rad: 0, v_m_per_s: 0.5, w_rad_per_s: 0}\ndisturbance: {enabled: false}\nobstacles:\n  - {center: [2.5, 0], size: [1, 1], yaw_rad: 0}\n' > boxline.yaml
for p in ideal mujoco; do
  "$bin" run boxline.yaml --plant $p --out bl-$p --no-figure > /dev/null 2>&1 || fail "boxline on $p failed"
  /usr/bin/python3 -c "import json,sys; j=json.load(open('bl-$p/summary.json')); sys.exit(0 if j['outcome']=='collided' and abs(j['collided_at_s']-3.6)<1e-5 else 1)" ||
    fail "boxline on $p: $(grep -E 'outcome|collided_at' bl-$p/summary.json)"
done
# an infeasible slot (issue 18): park_slot's gap closed to 0.3 m, shorter than the footprint's
# 0.4 m length, is exit 2 before anything runs, naming the box, and writes nothing
narrow='obstacles=[{center: [-0.55, -0.6], size: [0.8, 0.54], yaw_rad: 0}, {center: [0.55, -0.6], size: [0.8, 0.54], yaw_rad: 0}, {center: [0, -1.1], size: [3, 0.2], yaw_rad: 0}]'
expect 2 "--set $narrow: obstacles[0]: 4 points: overlaps the goal footprint at [0, -0.6, 0] or comes closer to it than reference.min_clearance_m = 0.05 m" -- "$bin" run park_slot --set "$narrow" --out narrow
[ ! -e narrow ] || fail "an infeasible slot wrote narrow/"
# a sampled plan is the same in two processes (fixed seed, exact nearest neighbours, iteration stop)
"$bin" reference park_slot --out slot1 --no-figure > /dev/null && "$bin" reference park_slot --out slot2 --no-figure > /dev/null &&
  cmp slot1/reference.csv slot2/reference.csv || fail "park_slot's plan differs between two processes"
# the size limits of obstacles (checked before the quadratic polygon checks)
many=$(/usr/bin/python3 -c "print('obstacles=[' + ', '.join('{center: [%d, 50], size: [0.5, 0.5], yaw_rad: 0}' % i for i in range(257)) + ']')")
expect 2 "--set $many: obstacles: 257 obstacles: at most 256 are supported" -- "$bin" run line --set "$many" --out manyobs
[ ! -e manyobs ] || fail "257 obstacles wrote manyobs/"
# park_slot and park_bay plan around their boxes and keep clear of them on the ideal plant
for s in park_slot park_bay; do
  "$bin" run $s --out $s --no-figure > /dev/null || fail "$s failed"
  /usr/bin/python3 -c "import json,sys; j=json.load(open('$s/summary.json')); sys.exit(0 if j['collided_at_s'] is None and j['min_clearance_m'] > 0.02 else 1)" ||
    fail "$s: $(grep -E 'collided_at|min_clearance' $s/summary.json)"
done
# a type change of the velocity controller (docs/scenarios.md): the shared keys carry over, the
# new type's gains are its defaults, the old type's are not shown
"$bin" show park_parallel --set velocity_controller.type=kanayama > vk.yaml
grep -q '^  kx_per_s: 10$' vk.yaml && grep -q '^    max_heading_rad: 0.18$' vk.yaml && grep -q '^  final_approach: polar$' vk.yaml &&
  ! grep -q 'k0_per_s' vk.yaml || fail "velocity_controller type change: $(sed -n '/^velocity_controller/,/^torque/p' vk.yaml | tr '\n' ' ')"
"$bin" run garage --set velocity_controller.type=kanayama --out kg --no-figure > /dev/null
grep -q '"code": "implausible_torque"' kg/summary.json || fail "kanayama garage lacks implausible_torque"
# the goal section: show prints it, and it is applied
"$bin" show line | grep -q '^goal:' || fail "show lacks goal"
"$bin" run parallel --set goal.position_tolerance_m=2 --set goal.heading_tolerance_rad=0.4 --out par2 --no-figure > /dev/null
grep -q '"outcome": "converged"' par2/summary.json || fail "goal tolerances not applied"
expect 2 "--set goal.window_s=0: goal.window_s: 0: must be finite and > 0" -- "$bin" run line --set goal.window_s=0
# a diverged run says n/a for the last 5 s
grep -q 'max |error| last 5 s: n/a' <("$bin" run line --set integrator.method=rk4 --set integrator.step_s=0.1 --set 'torque_controller.kp=[10000, 10000]' --out div2 --no-figure 2>/dev/null) || fail "diverged run does not print n/a"

# --- messages a new user hit ----------------------------------------------------------------
"$bin" validate circle > val.out || fail "validate of a built-in name failed"
grep -q 'scenarios/circle.yaml: ok' val.out || fail "validate output: $(cat val.out)"
mkdir -p circle  # an output directory named like a built-in does not shadow it
"$bin" run circle --set duration_s=1 --out circle/run --no-figure > /dev/null 2> sh.err || fail "a directory shadowed the built-in: $(cat sh.err)"
[ -s sh.err ] && fail "note printed for a directory: $(cat sh.err)"
rm -rf circle
"$bin" show circle --set duration_s=2 > c.yaml && mv c.yaml circle  # a regular file does, and says so
"$bin" validate circle > /dev/null 2> sh.err || fail "validate of a file named circle failed"
[ "$(cat sh.err)" = "nhtrack: using the file $work/circle, not the built-in scenario 'circle'" ] || fail "shadow note: $(cat sh.err)"
rm -f circle
expect 2 "--vary: (missing): a sweep needs at least one --vary KEY=DIST (e.g. --vary 'robot.mass_kg=rel(20%)'); without one every run is the same" -- "$bin" sweep parallel --runs 10 --out sw0
"$bin" sweep circle --set duration_s=1 --runs 2 --seed 1 --vary 'robot.mass_kg=rel(50)' --out swrel > /dev/null 2> rel.err
grep -q "^nhtrack: warning: --vary robot.mass_kg=rel(50): F = 50 varies the value by +/-5000 %; did you mean rel(50%)?$" rel.err || fail "rel(50) warning: $(cat rel.err)"
"$bin" > noargs.out 2>&1; rc=$?
[ "$rc" = 2 ] || fail "no arguments exited $rc"
grep -q '^  sweep ' noargs.out && grep -q "nhtrack --help" noargs.out || fail "no-argument usage: $(cat noargs.out)"
expect 2 "--plant mujoco:nosuch.xml: plant.model: nosuch.xml: no such MJCF file" -- "$bin" run circle --plant mujoco:nosuch.xml --out mjx
[ -e mjx ] && fail "a missing MJCF file left output"

# --- sweep outcomes ----------------------------------------------------------------------------
head -1 swall/runs.csv | grep -q ',status,outcome,warnings,' || fail "runs.csv lacks outcome and warnings"
grep -q '"outcomes"' swall/sweep.json || fail "sweep.json lacks outcome counts"
$sw --threads 2 --out swall2 2> /dev/null | grep -Eq '^  final position error \[m\]: p50 [0-9.e+-]+, p90 [0-9.e+-]+, p99 [0-9.e+-]+, max [0-9.e+-]+; [0-9]+ converged, [0-9]+ not converged, 0 diverged, 0 rejected as bad input$' || fail "sweep percentile line"
"$bin" sweep circle --set duration_s=1 --runs 6 --seed 2 --vary 'robot.mass_kg=uniform(-10, 10)' --out swbad > /dev/null 2> swbad.err; rc=$?
[ "$rc" = 2 ] || fail "sweep with invalid runs exited $rc (want 2)"
grep -Eq '^nhtrack: sweep: [0-9]+ of 6 runs were rejected as bad input: runs [0-9]+ \(seed [0-9]+\)' swbad.err || fail "sweep bad-input message: $(cat swbad.err)"
grep -q '"invalid_input": [1-9]' swbad/sweep.json || fail "sweep.json does not count invalid runs"

# --- reference: sample without simulating; maneuvers ----------------------------------------
"$bin" reference figure_eight --out ref > ref.out || fail "reference failed"
head -1 ref/reference.csv | grep -q '^t_s,x_m,y_m,theta_rad,v_m_per_s,w_rad_per_s,v_dot_m_per_s2,w_dot_rad_per_s2,curvature_per_m$' || fail "reference.csv header"
[ -s ref/reference.png ] || fail "reference figure missing"
[ -e ref/trace.csv ] && fail "reference simulated"
# the preview of a manoeuvre around obstacles draws them, and its title counts the breakpoints
# (park_slot's plan has more than 8; listing them all ran off the figure)
if command -v gnuplot > /dev/null; then
  "$bin" reference park_slot --out refslot > /dev/null || fail "reference park_slot failed"
  grep -q '>obstacles<' refslot/reference.svg || fail "the reference figure does not draw the obstacles"
  grep -Eq 'park_slot: reference maneuver, [0-9.]+ s; [0-9]+ breakpoints from t = [0-9.]+ to [0-9.]+ s' refslot/reference.svg ||
    fail "the reference figure's title: $(grep -o 'park_slot: reference[^<]*' refslot/reference.svg | head -1)"
fi
init='initial_state: {x_m: 0, y_m: 0, theta_rad: 0, v_m_per_s: 0, w_rad_per_s: 0}'
printf 'name: m\nduration_s: 30\nreference: {type: maneuver, goal: [0, -1.5, 0], turning_radius_m: 1}\n%s\n' "$init" > man.yaml
"$bin" reference man.yaml --out man > man.out || fail "maneuver reference failed"
grep -q 'at rest from t = ' man.out || fail "maneuver does not come to rest: $(cat man.out)"
awk -F, 'NR > 1 && $5 < -0.01 { found = 1 } END { exit !found }' man/reference.csv || fail "a parallel-parking maneuver has no reverse stretch"
printf 'name: m\nduration_s: 5\nreference: {type: maneuver, goal: [1, 2], turning_radius_m: 1}\n%s\n' "$init" > man2.yaml
"$bin" run man2.yaml --out m2 > /dev/null 2> m2.err; [ $? = 2 ] || fail "short goal exit code"
grep -q 'reference.goal: \[1, 2\]: must have 3 entries (has 2)$' m2.err || fail "short goal message: $(cat m2.err)"
printf 'name: m\nduration_s: 5\nreference: {type: maneuver, goal: [1, 2, 0], turning_radius_m: 0}\n%s\n' "$init" > man3.yaml
"$bin" run man3.yaml --out m3 > /dev/null 2> m3.err; [ $? = 2 ] || fail "zero radius exit code"
grep -q 'reference.turning_radius_m: 0: must be finite and > 0$' m3.err || fail "zero radius message: $(cat m3.err)"
printf 'name: m\nduration_s: 2\nreference: {type: maneuver, start: [1, 1, 0.5], goal: [1, 1, 0.5]}\n%s\n' "$init" > man4.yaml
"$bin" reference man4.yaml --out m4 > m4.out || fail "start equal to goal is not an error"
[ -e m2 ] || [ -e m3 ] && fail "a bad maneuver wrote output"
# the parking built-ins (issue 10): bad poses and limits, in a file and through --set, exit 2
expect 2 "man2.yaml:3:35: reference.goal: [1, 2]: must have 3 entries (has 2)" -- "$bin" run man2.yaml --out m2
printf 'name: m\nduration_s: 5\nreference: {type: maneuver, start: [0, 0], goal: [1, 2, 0]}\n%s\n' "$init" > man5.yaml
expect 2 "man5.yaml:3:36: reference.start: [0, 0]: must have 3 entries (has 2)" -- "$bin" run man5.yaml --out m5
printf 'name: m\nduration_s: 5\nreference: {type: maneuver, goal: [1, 2, 0], max_speed_m_per_s: -1}\n%s\n' "$init" > man6.yaml
expect 2 "man6.yaml:3:65: reference.max_speed_m_per_s: -1: must be finite, from 1e-06 to 1e+06" -- "$bin" run man6.yaml --out m6
expect 2 "--set reference.turning_radius_m=-1: reference.turning_radius_m: -1: must be finite and > 0" -- "$bin" run park_parallel --set reference.turning_radius_m=-1 --out m7
expect 2 "--set reference.max_accel_m_per_s2=0: reference.max_accel_m_per_s2: 0: must be finite, from 1e-06 to 1e+06" -- "$bin" run dock --set reference.max_accel_m_per_s2=0 --out m7
expect 2 "--set reference.max_jerk_m_per_s3=-2: reference.max_jerk_m_per_s3: -2: must be finite and >= 1e-06" -- "$bin" run park_garage --set reference.max_jerk_m_per_s3=-2 --out m7
expect 2 "--set reference.max_lateral_accel_m_per_s2=0: reference.max_lateral_accel_m_per_s2: 0: must be finite, from 1e-06 to 1e+06" -- "$bin" run park_garage --set reference.max_lateral_accel_m_per_s2=0 --out m7
expect 2 "--set reference.goal=[1, 2, 3, 4]: reference.goal: [1, 2, 3, 4]: must have 3 entries (has 4)" -- "$bin" run park_parallel --set 'reference.goal=[1, 2, 3, 4]' --out m7
expect 2 "--set reference.goal=5: reference.goal: 5: must be a list of numbers" -- "$bin" run park_parallel --set reference.goal=5 --out m7
expect 2 "--set reference.goal=[1, x, 0]: reference.goal[1]: x: must be a number" -- "$bin" run park_parallel --set 'reference.goal=[1, x, 0]' --out m7
expect 2 "--set reference.start=abc: reference.start: abc: must be a list of numbers" -- "$bin" run park_parallel --set reference.start=abc --out m7
expect 2 "--set reference.start=[0, nan, 0]: reference.start[1]: nan: must be finite" -- "$bin" run park_parallel --set 'reference.start=[0, nan, 0]' --out m7
expect 2 "--set reference.goal[3]=1: reference.goal[3]: [0, -1.5, 0]: index 3 is out of range (reference.goal has 3 entries, [0] to [2])" -- "$bin" run park_parallel --set 'reference.goal[3]=1' --out m7
expect 2 "--vary: reference.goal[5]=uniform(0,1): key reference.goal[5]: index 5 is out of range (reference.goal has 3 entries, [0] to [2])" -- "$bin" sweep park_parallel --runs 2 --seed 1 --vary 'reference.goal[5]=uniform(0,1)' --out m7
# issue 29: denormal and absurd limits name their key (waypoints, manoeuvre, a 0.1 m radius);
# a huge radius names the radius; a far goal set by --set is located at that --set
expect 2 "--set reference.max_lateral_accel_m_per_s2=5e-324: reference.max_lateral_accel_m_per_s2: 5e-324: must be finite, from 1e-06 to 1e+06" -- "$bin" run waypoints_loop --set reference.max_lateral_accel_m_per_s2=5e-324 --out m7
expect 2 "--set reference.max_speed_m_per_s=5e-324: reference.max_speed_m_per_s: 5e-324: must be finite, from 1e-06 to 1e+06" -- "$bin" run dock --set reference.max_speed_m_per_s=5e-324 --out m7
expect 2 "--set reference.max_lateral_accel_m_per_s2=5e-324: reference.max_lateral_accel_m_per_s2: 5e-324: must be finite, from 1e-06 to 1e+06" -- "$bin" run dock --set reference.turning_radius_m=0.1 --set reference.max_lateral_accel_m_per_s2=5e-324 --out m7
expect 2 "--set reference.max_speed_m_per_s=1e300: reference.max_speed_m_per_s: 1e+300: must be finite, from 1e-06 to 1e+06" -- "$bin" run waypoints_loop --set reference.max_speed_m_per_s=1e300 --out m7
expect 2 "--set reference.turning_radius_m=1e6: reference.turning_radius_m: 1e+06: must be <= 1000 m (the planner works in units of the radius; a larger one makes every goal within 10000 m a fraction of a radius away)" -- "$bin" run park_parallel --set reference.turning_radius_m=1e6 --out m7
expect 2 "--set reference.goal=[1e6, 0, 0]: reference.goal: [1e+06, 0, 0]: is 1e+06 m from the start; at most 10000 m are supported" -- "$bin" run park_parallel --set 'reference.goal=[1e6, 0, 0]' --out m7
# the largest radius accepted plans a path that joins up (the reference alone, not a run)
"$bin" reference park_parallel --set reference.turning_radius_m=1000 --out bigr > /dev/null 2> bigr.err || fail "a 1000 m radius did not plan: $(cat bigr.err)"
[ -e m5 ] || [ -e m6 ] || [ -e m7 ] && fail "a bad parking input wrote output"
# start equal to goal: the reference holds from t = 0 and the robot stays there
"$bin" run park_garage --set 'reference.start=[1.5, -2.5, pi/2]' --set 'reference.goal=[1.5, -2.5, pi/2]' --set 'initial_state.x_m=1.5' --set 'initial_state.y_m=-2.5' --set 'initial_state.theta_rad=pi/2' --out hold --no-figure > /dev/null || fail "start equal to goal did not run"
grep -q '"rest_time_s": 0' hold/summary.json || fail "start equal to goal does not hold from t = 0"
grep -q '"outcome": "converged"' hold/summary.json || fail "holding at the goal did not stay within 1 cm"
# a goal entry through --set and a sweep over goal entries
"$bin" show park_parallel --set 'reference.goal[1]=-2' | grep -q 'goal: \[0, -2, 0\]' || fail "reference.goal[1] override"
"$bin" sweep park_parallel --runs 3 --seed 4 --vary 'reference.goal[0]=uniform(-0.5, 0.5)' --vary 'reference.goal[2]=uniform(-0.1, 0.1)' --out swg > /dev/null || fail "sweep over goal entries"
head -1 swg/runs.csv | grep -q '^run,seed,reference.goal\[0\],reference.goal\[2\],status' || fail "sweep runs.csv header: $(head -1 swg/runs.csv)"
# every run ok and within 1 cm of its goal (issue 18's shuffle ends a few hundredths of a radian
# off in heading, so the outcome is not_converged: docs/parking.md)
[ "$(grep -c ',ok,' swg/runs.csv)" = 3 ] || fail "a changed goal did not run: $(cat swg/runs.csv)"
/usr/bin/python3 -c "import csv,sys; r=list(csv.DictReader(open('swg/runs.csv'))); sys.exit(0 if all(float(x['final_position_error_m']) <= 0.01 for x in r) else 1)" || fail "a changed goal did not park: $(cat swg/runs.csv)"

# --- MuJoCo: a run that tips the chassis says so ------------------------------------------
"$bin" run garage --plant mujoco --out mjg --no-figure > /dev/null 2>&1
grep -q '"code": "tipped"' mjg/summary.json || fail "tipping garage on MuJoCo lacks the tipped warning"
grep -Eq '"tipped_at_s": [0-9]' mjg/summary.json || fail "summary lacks tipped_at_s"

# --- sensing and actuators: bad input names the field, nothing written; a sensed run ------
expect 2 "--set sensing.noise.position_sd_m=-1: sensing.noise.position_sd_m: -1: must be finite and >= 0" -- "$bin" run circle --set control.rate_hz=100 --set sensing.noise.position_sd_m=-1 --out s1
expect 2 "--set control.latency_s=2: control.latency_s: 2: must be between 0 and 1 s" -- "$bin" run circle --set control.rate_hz=100 --set control.latency_s=2 --out s1
expect 2 "--set control.latency_s=-0.01: control.latency_s: -0.01: must be between 0 and 1 s" -- "$bin" run circle --set control.rate_hz=100 --set control.latency_s=-0.01 --out s1
expect 2 "--set sensing.encoders.counts_per_rev=4096.5: sensing.encoders.counts_per_rev: 4096.5: must be an integer" -- "$bin" run circle --set control.rate_hz=100 --set sensing.encoders.counts_per_rev=4096.5 --out s1
expect 2 "--set sensing.localization.rate_hz=200: sensing.localization.rate_hz: 200: must not exceed control.rate_hz = 100 (fixes are taken at control samples)" -- "$bin" run circle --set control.rate_hz=100 --set sensing.localization.rate_hz=200 --out s1
expect 2 "--set actuator.coulomb_friction_n_m=0.1: actuator.coulomb_friction_n_m: 0.1: needs the sampled-data loop: set control.rate_hz (10 to 10000 Hz)" -- "$bin" run circle --set actuator.coulomb_friction_n_m=0.1 --out s1
[ -e s1 ] && fail "a bad sensing input created its output directory"
"$bin" run circle --set control.rate_hz=200 --set duration_s=5 --set sensing.pose=fused --set sensing.velocity=encoders \
  --set sensing.encoders.counts_per_rev=4096 --set sensing.localization.rate_hz=50 \
  --set sensing.localization.position_sd_m=0.001 --set actuator.coulomb_friction_n_m=0.05 --out sensed --no-figure --no-replay > /dev/null || fail "sensed run"
grep -q '"believed"' sensed/summary.json || fail "sensed summary lacks believed"
head -1 sensed/trace.csv | grep -q ',x_believed_m,y_believed_m,theta_believed_rad$' || fail "sensed trace lacks the believed pose"
"$bin" sweep circle --runs 3 --seed 5 --set control.rate_hz=100 --set duration_s=2 --set sensing.noise.position_sd_m=0.001 --vary 'sensing.seed=seed()' --out swn > /dev/null || fail "sweep over noise seeds"
[ "$(cut -d, -f3 swn/runs.csv | sort -u | wc -l)" = 4 ] || fail "noise seeds are not distinct: $(cut -d, -f3 swn/runs.csv)"

# issue 29: a sweep in which nothing converged never says that nothing failed
"$bin" sweep circle --runs 3 --seed 2 --set duration_s=2 --vary 'robot.mass_kg=rel(10%)' --out swnc > swnc.out 2>&1 || fail "sweep of short circles"
grep -q 'failed' swnc.out && fail "the sweep's summary speaks of failures: $(cat swnc.out)"
grep -q '^sweep circle: 3 runs (shard 1/1), 0 ended early (diverged, step limit or bad input), ' swnc.out || fail "sweep counts: $(head -1 swnc.out)"
grep -q '; 0 converged, 3 not converged, 0 diverged, 0 rejected as bad input$' swnc.out || fail "sweep outcomes: $(cat swnc.out)"

if [ "$fails" -gt 0 ]; then
  echo "$fails failure(s)"
  exit 1
fi
echo "all CLI checks passed"
