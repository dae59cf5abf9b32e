#!/usr/bin/env bash
# Tests of what a person looks at: replay.html, compare.html, report.html in headless Chromium,
# the video of `nhtrack animate` checked with ffprobe, and animate's bad input.
# usage: replay_test.sh NHTRACK_BINARY SOURCE_DIR bad_input|browser|video
# Exits 77 (ctest: skipped) with a message when Chromium (browser) or ffmpeg (video) is absent,
# or fails instead when NHTRACK_REQUIRE_TOOLS=1 (CI, where setup.sh installs them).
set -u
bin=$(realpath "$1")
src=$(realpath "$2")
part=$3
py=/usr/bin/python3
stats="$src/tests/image_stats.py"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
. "$src/tests/expect.sh"
finish() {
  if [ "$fails" -gt 0 ]; then
    echo "$fails failure(s)"
    exit 1
  fi
  echo "all $part checks passed"
  exit 0
}

# --- animate and replay: bad input, exit 2, the field named, nothing written -------------
if [ "$part" = bad_input ]; then
  "$bin" run circle --set duration_s=3 --out good --no-figure > /dev/null || fail "good run"
  [ -s good/replay.html ] || fail "run wrote no replay.html"
  mkdir empty
  expect 2 "RUN_DIR: empty: has no trace.csv (is it a finished run directory? \`nhtrack run SCENARIO --out DIR\` makes one)" -- "$bin" animate empty --out v.mp4
  expect 2 "RUN_DIR: nodir: is not a directory" -- "$bin" animate nodir --out v.mp4
  expect 2 "--out: v.avi: must end in .mp4 or .gif (the container is chosen by the extension)" -- "$bin" animate good --out v.avi
  expect 2 "--out: v: must end in .mp4 or .gif (the container is chosen by the extension)" -- "$bin" animate good --out v
  expect 2 "--fps: 0: must be an integer from 1 to 120" -- "$bin" animate good --out v.mp4 --fps 0
  expect 2 "--speed: 0: must be > 0 and <= 1000 (simulated seconds per video second)" -- "$bin" animate good --out v.mp4 --speed 0
  expect 2 "--size: 641x360: must be WxH with even W in [160, 3840] and even H in [90, 2160] (e.g. 1280x720)" -- "$bin" animate good --out v.mp4 --size 641x360
  cp -r good badcsv && sed -i '3s/^\([^,]*\),[^,]*,/\1,abc,/' badcsv/trace.csv
  col=$(($(sed -n 3p badcsv/trace.csv | cut -d, -f1 | wc -c) + 1))
  expect 2 "badcsv/trace.csv:3:$col: x_m: abc: must be a number" -- "$bin" animate badcsv --out v.mp4
  cp -r good badjson && $py -c "import json; p='badjson/summary.json'; j=json.load(open(p)); del j['plant']['wheel_radius_m']; json.dump(j, open(p, 'w'))"
  expect 2 "badjson/summary.json: plant.wheel_radius_m: (missing): summary.json lacks it (written by an older nhtrack? run it again)" -- "$bin" animate badjson --out v.mp4
  cp -r good nohead && sed -i '1s/x_m/x/' nohead/trace.csv
  expect 2 "nohead/trace.csv:1:1: x_m: (missing): trace.csv must have this column" -- "$bin" animate nohead --out v.mp4
  ls v.* > /dev/null 2>&1 && fail "a bad animate wrote a video"
  # replay RUN_DIR: the same run-directory errors, its own --out; a trace with only some of the
  # believed-pose columns
  expect 2 "RUN_DIR: nodir: is not a directory" -- "$bin" replay nodir
  expect 2 "RUN_DIR: empty: has no trace.csv (is it a finished run directory? \`nhtrack run SCENARIO --out DIR\` makes one)" -- "$bin" replay empty
  expect 2 "--out: r.htm: must end in .html" -- "$bin" replay good --out r.htm
  expect 2 "nohead/trace.csv:1:1: x_m: (missing): trace.csv must have this column" -- "$bin" replay nohead --out r.html
  cp -r good halfbel && sed -i '1s/$/,x_believed_m/; 2,$s/$/,0/' halfbel/trace.csv
  expect 2 "halfbel/trace.csv:1:1: y_believed_m: (missing): trace.csv has some believed-pose columns: it must have all three" -- "$bin" replay halfbel --out r.html
  ls r.* > /dev/null 2>&1 && fail "a bad replay wrote a page"
  rm good/replay.html
  "$bin" replay good > /dev/null || fail "replay of a run directory"
  [ -s good/replay.html ] || fail "replay wrote no good/replay.html"
  "$bin" replay good --out page.html > /dev/null && [ -s page.html ] || fail "replay --out page.html"
  # run --no-replay removes an earlier replay.html; compare writes compare.html
  "$bin" run circle --set duration_s=3 --out good --no-figure --no-replay > /dev/null || fail "no-replay run"
  [ -e good/replay.html ] && fail "stale replay.html left by --no-replay"
  "$bin" run circle --set duration_s=3 --out good --no-figure > /dev/null
  "$bin" run circle --set duration_s=3 --set torque_controller.adaptive=false --out fixed --no-figure > /dev/null
  "$bin" compare good fixed --out cmp --no-figure > /dev/null || fail "compare"
  [ -s cmp/compare.html ] || fail "compare wrote no compare.html"
  finish
fi

# --- the pages in a real browser ----------------------------------------------------------------
if [ "$part" = browser ]; then
  chrome=$(command -v chromium || command -v chromium-browser || true)
  if [ -z "$chrome" ]; then
    echo "SKIP: chromium not found (apt-get install chromium); the pages were not checked in a browser"
    [ "${NHTRACK_REQUIRE_TOOLS:-0}" = 1 ] && { echo "FAIL: NHTRACK_REQUIRE_TOOLS=1"; exit 1; }
    exit 77
  fi
  browse() {  # browse OUT_STDOUT OUT_LOG ARGS...: one headless Chromium, a fresh profile
    local out=$1 log=$2
    shift 2
    local prof
    prof=$(mktemp -d "$work/profile.XXXXXX")
    timeout 120 "$chrome" --headless --no-sandbox --disable-gpu --disable-background-networking \
      --disable-component-update --disable-sync --no-first-run --hide-scrollbars \
      --force-device-scale-factor=1 --user-data-dir="$prof" --enable-logging=stderr --v=0 \
      --virtual-time-budget=5000 "$@" > "$out" 2> "$log"
  }
  # no console messages at all: the pages log nothing, so any line is an error or a warning
  console_clean() {  # console_clean LOG WHAT
    if grep -q ':CONSOLE' "$1"; then fail "$2: console messages: $(grep ':CONSOLE' "$1")"; fi
  }
  # the harness sees a page's errors (else the checks below could not fail)
  printf '<!doctype html><body><script>undefinedFunction();</script></body>\n' > broken.html
  browse broken.dom broken.log --dump-dom "file://$work/broken.html"
  grep -q ':CONSOLE.*Uncaught ReferenceError' broken.log || fail "the console check does not see a page's error: $(tail -3 broken.log)"

  "$bin" run parallel --out par > /dev/null || fail "parallel run"
  size=$(stat -c %s par/replay.html)
  echo "replay.html of a 40 s run at 10 ms: $size bytes"
  [ "$size" -lt 2000000 ] || fail "replay.html is $size bytes (limit 2 MB)"
  grep -q 'All 4001 rows of the trace (10 ms grid)' par/replay.html || fail "replay.html does not say it has every row"
  grep -Eq '(src|href)=["'"'"']?(https?:)?//' par/replay.html && fail "replay.html refers to the network"
  "$bin" run parallel --set output_dt_s=0.001 --out fine --no-figure > /dev/null || fail "1 ms run"
  size=$(stat -c %s fine/replay.html)
  echo "replay.html of a 40 s run at 1 ms (decimated): $size bytes"
  [ "$size" -lt 2000000 ] || fail "decimated replay.html is $size bytes"
  grep -q 'Decimated for the page: every 4th row of the trace (1 ms grid, shown at 4 ms), 10001 of 40001 rows' fine/replay.html ||
    fail "the decimated page does not say so"
  "$bin" run garage --out gp --no-figure > /dev/null
  "$bin" run garage --set velocity_controller.type=kanayama --out gk --no-figure > /dev/null
  "$bin" compare gp gk --out cmp --no-figure > /dev/null || fail "compare"
  echo "compare.html of two 40 s runs: $(stat -c %s cmp/compare.html) bytes"
  "$bin" sweep circle --set duration_s=20 --runs 12 --seed 5 --vary 'robot.mass_kg=rel(50%)' \
    --vary 'velocity_controller.k1_per_s=uniform(0.2,3)' --out sw > /dev/null 2>&1 || fail "sweep"

  # issue 29: at 1280x800 the page does not scroll sideways (its width fits the window), and
  # park_slot's close-up zooms in (it was 4.7 m across, nearly the overview)
  "$bin" run park_slot --out slot --no-figure > /dev/null || fail "park_slot run"
  for page in par/replay.html cmp/compare.html slot/replay.html; do
    browse "$page.800.dom" "$page.800.log" --window-size=1280,800 --dump-dom "file://$work/$page?t=1"
    console_clean "$page.800.log" "$page at 1280x800"
    wpx=$(grep -o 'data-page-width-px="[0-9]*"' "$page.800.dom" | cut -d'"' -f2)
    [ -n "$wpx" ] && [ "$wpx" -le 1280 ] || fail "$page is ${wpx:-?} px wide at a 1280 px window (it scrolls sideways)"
  done
  span=$(grep -o 'close-up following the [^,]*, [0-9.]* m across' slot/replay.html.800.dom | grep -o '[0-9.]* m across' | cut -d' ' -f1)
  $py -c "import sys; sys.exit(0 if 0 < float('${span:-0}') <= 2.0 else 1)" || fail "park_slot's close-up is ${span:-?} m across (want at most 2 m)"
  for page in par/replay.html cmp/compare.html; do
    for t in 0 20; do
      browse "$page.$t.dom" "$page.$t.log" --dump-dom "file://$work/$page?t=$t"
      console_clean "$page.$t.log" "$page?t=$t"
      dom="$page.$t.dom"
      grep -q 'data-ready="1"' "$dom" || fail "$page?t=$t did not finish rendering"
      grep -q 'data-error' "$dom" && fail "$page?t=$t reports an error: $(grep -o 'data-error="[^"]*"' "$dom")"
      grep -q "data-t=\"$t\"" "$dom" || fail "$page?t=$t shows another instant: $(grep -o 'data-t="[^"]*"' "$dom")"
      grep -q '<button id="play"' "$dom" || fail "$page: no play button"
      [ "$(grep -o '<option value="[0-9.]*"' "$dom" | tr -d '\n')" = '<option value="0.25"<option value="0.5"<option value="1"<option value="2"<option value="4"<option value="8"' ] ||
        fail "$page: speed choices"
      grep -q '<input id="time" type="range"' "$dom" || fail "$page: no time slider"
      [ "$(grep -o '<canvas class="panel"' "$dom" | wc -l)" = 4 ] || fail "$page: not four panels"
      grep -q '<table id="readout"><tbody><tr><th>at t</th>' "$dom" || fail "$page: no readout"
      browse /dev/null "$page.$t.shot.log" --window-size=1280,1000 --screenshot="$work/$page.$t.png" "file://$work/$page?t=$t"
      console_clean "$page.$t.shot.log" "$page?t=$t screenshot"
    done
    p0=$(grep -o 'data-robot-px="[^"]*"' "$page.0.dom" | cut -d'"' -f2)
    p20=$(grep -o 'data-robot-px="[^"]*"' "$page.20.dom" | cut -d'"' -f2)
    echo "$page: robot at $p0 (t = 0) and $p20 (t = 20 s)"
    $py "$stats" moved "$page.0.png" "$page.20.png" "$p0" "$p20" || fail "$page: screenshots at t = 0 and 20 s"
  done
  grep -q '"ideal":null' par/replay.html || fail "an ideal-plant replay has an ideal-model ghost"
  # least squares: the estimates' sd (-1 where not excited) for the +-2 sd band; the paper's
  # gradient estimator has none
  "$bin" run "$src/tests/data/learn_18kg.yaml" --set torque_controller.estimator.type=least_squares \
    --set duration_s=20 --out ls --no-figure > /dev/null || fail "least-squares run"
  grep -q '"sM":\[-1,' ls/replay.html || fail "the least-squares replay lacks the sd (not excited at t = 0)"
  grep -q '"sI":\[' ls/replay.html || fail "the least-squares replay lacks I_hat's sd"
  grep -q '"sM":' par/replay.html && fail "a gradient run's replay has an sd band"
  browse ls.dom ls.log --dump-dom "file://$work/ls/replay.html?t=15"
  console_clean ls.log "least-squares replay.html"
  grep -q 'data-ready="1"' ls.dom || fail "the least-squares replay did not finish rendering"
  # a MuJoCo run: the ideal model as a second ghost
  "$bin" run circle --plant mujoco --set duration_s=3 --out mj --no-figure > /dev/null 2>&1 || fail "mujoco run"
  grep -q '"ideal":{"t":\[0,' mj/replay.html || fail "the MuJoCo replay lacks the ideal model's track"
  browse mj.dom mj.log --dump-dom "file://$work/mj/replay.html?t=2"
  console_clean mj.log "MuJoCo replay.html"
  grep -q 'ideal model (ghost)' mj.dom || fail "the MuJoCo replay's legend lacks the ideal-model ghost"
  grep -q '<th>MuJoCo robot</th><th>ideal model</th>' mj.dom || fail "the MuJoCo replay's readout lacks the ideal model"
  # sensing on: the pose the controller believed as a second ghost (purple #7e57c2), in the
  # legend and drawn; a truth run has none
  "$bin" run circle --set duration_s=3 --set control.rate_hz=1000 --set sensing.pose=odometry \
    --set sensing.odometry.half_track_error=0.2 --out bel --no-figure > /dev/null || fail "sensed run"
  grep -q '"xb":\[' bel/replay.html || fail "the sensed replay lacks the believed pose"
  grep -q '"xb":' par/replay.html && fail "a truth run's replay has a believed pose"
  browse bel.dom bel.log --dump-dom "file://$work/bel/replay.html?t=2"
  console_clean bel.log "sensed replay.html"
  grep -q 'data-believed="1"' bel.dom || fail "the sensed replay draws no believed ghost"
  grep -q 'believed (ghost)' bel.dom || fail "the sensed replay's legend lacks the believed ghost"
  grep -q 'data-believed="0"' par/replay.html.0.dom || fail "a truth replay counts a believed ghost"
  browse /dev/null bel.shot.log --window-size=1280,1000 --screenshot="$work/bel.png" "file://$work/bel/replay.html?t=2"
  $py "$stats" colour bel.png 7e57c2 40 1000000 || fail "the believed ghost is not drawn in the sensed replay"
  $py "$stats" colour par/replay.html.20.png 7e57c2 0 0 || fail "a truth replay has the believed ghost's colour"
  grep -q '"label":"gk"' cmp/compare.html || fail "compare.html lacks the second run"
  [ "$(grep -o 'class="sw"' cmp/compare.html.0.dom | wc -l)" = 2 ] || fail "compare legend: not two robots"
  # without ?t the page opens at the run's end, paused (issue 29: a headless screenshot showed
  # t = 0.55 s); with ?play it plays: time has advanced and the button offers pause
  browse end.dom end.log --dump-dom "file://$work/par/replay.html"
  console_clean end.log "replay.html at its end"
  grep -q 'data-t="40"' end.dom && grep -q '<button id="play" type="button">play</button>' end.dom ||
    fail "replay.html does not open at the run's end, paused: $(grep -o 'data-t="[^"]*"' end.dom)"
  browse play.dom play.log --dump-dom "file://$work/par/replay.html?play"
  console_clean play.log "replay.html playing"
  t_play=$(grep -o 'data-t="[^"]*"' play.dom | cut -d'"' -f2)
  $py -c "import sys; sys.exit(0 if float('${t_play:-0}') > 0 else 1)" && grep -q '<button id="play" type="button">pause</button>' play.dom ||
    fail "replay.html does not play by itself (data-t=$t_play)"
  # a ?t outside the run is shown clamped, and said so
  browse late.dom late.log --dump-dom "file://$work/par/replay.html?t=99"
  grep -q 'data-t="40"' late.dom && grep -q '?t=99 is outside \[0, 40\] s; showing t = 40 s.' late.dom || fail "?t=99 not clamped with a note"

  # obstacles are drawn (brown #8d6e63, in both views) with the footprint's smallest clearance
  # in the caption: a box beside a straight line, 0.3434 m from the footprint (summary.json)
  "$bin" run line --set 'reference={type: line, x0_m: 0, y0_m: 0, heading_rad: 0, speed_m_per_s: 0.5}' \
    --set 'initial_state={x_m: 0, y_m: 0, theta_rad: 0, v_m_per_s: 0.5, w_rad_per_s: 0}' \
    --set disturbance.enabled=false --set duration_s=6 \
    --set 'obstacles=[{center: [2.8, 0.6], size: [1, 0.4], yaw_rad: 0.1}]' --out obx --no-figure > /dev/null || fail "obstacle run"
  browse obx.dom obx.log --dump-dom "file://$work/obx/replay.html?t=3"
  console_clean obx.log "replay.html with an obstacle"
  grep -q 'data-obstacles="1"' obx.dom || fail "the obstacle replay does not count its obstacle"
  cl=$($py -c "import json; print('%.4g' % json.load(open('obx/summary.json'))['min_clearance_m'])")
  grep -q "brown: obstacles, smallest clearance of the footprint line $cl m" obx.dom || fail "the obstacle replay's caption lacks the clearance $cl m"
  browse /dev/null obx.shot.log --window-size=1280,1000 --screenshot="$work/obx.png" "file://$work/obx/replay.html?t=3"
  $py "$stats" colour obx.png 8d6e63 2000 1000000 || fail "the obstacle is not drawn"
  grep -q 'data-obstacles="0"' par/replay.html.0.dom || fail "a replay without obstacles counts some"
  $py "$stats" colour par/replay.html.20.png 8d6e63 0 0 || fail "a replay without obstacles has their colour"

  # the torque panel: a coarse trace (0.5 s) misses the run's peak (6.07 N m against 5.15 on the
  # samples), and the panel says the summary's peak; on the 10 ms grid it holds it, and no note
  for g in 0.5 0.01; do
    "$bin" run circle --set duration_s=3 --set output_dt_s=$g --out "pk$g" --no-figure > /dev/null || fail "circle at output_dt_s=$g"
    browse "pk$g.dom" "pk$g.log" --dump-dom "file://$work/pk$g/replay.html?t=1"
    console_clean "pk$g.log" "replay.html at output_dt_s=$g"
  done
  want=$($py -c "import json; p = json.load(open('pk0.5/summary.json'))['peak_abs_wheel_torque']; print('%.4g' % max(p.values()))")
  note=$(grep -o '<canvas [^>]*id="panel-torque"[^>]*>' pk0.5.dom | grep -o 'data-note="[^"]*"')
  [ "$note" = "data-note=\"run peak $want N m, between trace samples (summary.json)\"" ] ||
    fail "torque panel of a coarse trace: $note (want the run peak $want N m)"
  note=$(grep -o '<canvas [^>]*id="panel-torque"[^>]*>' pk0.01.dom | grep -o 'data-note="[^"]*"')
  [ "$note" = 'data-note=""' ] || fail "torque panel of a 10 ms trace has a note: $note"

  browse sw.dom sw.log --dump-dom "file://$work/sw/report.html"
  console_clean sw.log report.html
  grep -q '<table id="percentiles">' sw.dom || fail "report: no percentile table"
  grep -q '<img id="plots" alt="sweep.png" src="data:image/png;base64,iVBORw0KGgo' sw.dom || fail "report: sweep.png not inline"
  browse /dev/null sw.shot.log --window-size=1280,1400 --screenshot="$work/sw.png" "file://$work/sw/report.html"
  console_clean sw.shot.log "report.html screenshot"
  # the re-run command of a run that did not converge reproduces that run
  $py - "$work/sw/report.html" "$work/sw/runs.csv" "$bin" <<'EOF' || fail "report: a re-run command does not reproduce its run"
import csv, html, json, re, shlex, subprocess, sys
page = open(sys.argv[1]).read()
rows = re.findall(r'<tr><td>(\d+)</td><td>\d+</td>.*?<code class="cmd">(.*?)</code>', page)
if not rows:
    sys.exit("no failures listed (the sweep is meant to have some)")
run, cmd = rows[0][0], shlex.split(html.unescape(rows[0][1]))
assert cmd[:2] == ["nhtrack", "run"], cmd
out = subprocess.run([sys.argv[3]] + cmd[1:] + ["--out", "rerun", "--no-figure", "--no-replay"], capture_output=True, text=True)
s = json.load(open("rerun/summary.json"))
want = next(float(r["final_position_error_m"]) for r in csv.DictReader(open(sys.argv[2])) if r["run"] == run)
got = s["convergence"]["final_position_error_m"]
print(f"run {run} re-run: final position error {got!r}, runs.csv {want!r}")
sys.exit(0 if abs(got - want) <= 1e-9 * max(1.0, abs(want)) else 1)
EOF
  finish
fi

# --- the video -----------------------------------------------------------------------------------
if [ "$part" = video ]; then
  if ! command -v ffmpeg > /dev/null || ! command -v ffprobe > /dev/null; then
    echo "SKIP: ffmpeg/ffprobe not found (apt-get install ffmpeg); the video was not checked"
    [ "${NHTRACK_REQUIRE_TOOLS:-0}" = 1 ] && { echo "FAIL: NHTRACK_REQUIRE_TOOLS=1"; exit 1; }
    exit 77
  fi
  "$bin" run parallel --out par --no-figure --no-replay > /dev/null || fail "parallel run"
  "$bin" run circle --set duration_s=3 --out short --no-figure --no-replay > /dev/null || fail "short run"
  probe() {  # probe FILE: "FRAMES DURATION"
    ffprobe -v error -select_streams v:0 -count_frames -show_entries stream=nb_read_frames \
      -show_entries format=duration -of default=nw=1:nk=1 "$1" | tr '\n' ' '
  }
  close() { $py -c "import sys; sys.exit(0 if abs(float('$1') - float('$2')) <= $3 else 1)"; }
  # 40 s at 30 fps: N = ceil(40 * 30 / 1) + 1 = 1201 frames, 40.033 s
  # the time: wall, and CPU (user + system, with ffmpeg's)
  TIMEFORMAT='%3R %3U %3S'
  { time "$bin" animate par --out par.mp4 --fps 30 > anim.out 2> anim.err; } 2> anim.time || fail "animate mp4: $(cat anim.err)"
  read -r wall cpu_u cpu_s < anim.time
  cpu=$($py -c "print(f'{$cpu_u + $cpu_s:.2f}')")
  echo "40 s run at 30 fps: $wall s wall, $cpu s CPU: $(cat anim.out)"
  # printed, not asserted: speed is measured in benchmarks, never in a timed test (a CPU budget
  # here failed at 20.19 s against 20 on a loaded machine)
  read -r frames dur <<< "$(probe par.mp4)"
  [ "$frames" = 1201 ] || fail "par.mp4 has $frames frames (want 1201)"
  close "$dur" 40.0333 0.05 || fail "par.mp4 lasts $dur s (want 40.033)"
  grep -q '^animate: \[=*\] 1201/1201 frames$' anim.err || fail "no progress on the terminal: $(tail -2 anim.err)"
  # a frame that differs from the first: the robot has moved at the last frame
  ffmpeg -v error -i par.mp4 -vf 'select=eq(n\,0)' -frames:v 1 -f rawvideo -pix_fmt rgb24 first.rgb
  ffmpeg -v error -sseof -0.2 -i par.mp4 -frames:v 1 -f rawvideo -pix_fmt rgb24 last.rgb
  $py "$stats" frames first.rgb last.rgb 1280 720 || fail "the last frame does not differ from the first in the (x, y) view"
  # sensing on: the believed ghost (purple #7e57c2) in the close-up (x 810-1270, y 64-364 of
  # 1280x720) and its legend; none in a truth run's video
  "$bin" run circle --set duration_s=3 --set control.rate_hz=1000 --set sensing.pose=odometry \
    --set sensing.odometry.half_track_error=0.2 --out bel --no-figure --no-replay > /dev/null || fail "sensed run"
  "$bin" animate bel --out bel.mp4 --fps 10 --speed 2 > /dev/null 2>&1 || fail "animate a sensed run"
  ffmpeg -v error -sseof -0.2 -i bel.mp4 -frames:v 1 -f rawvideo -pix_fmt rgb24 bel.rgb
  $py "$stats" colour bel.rgb:1280x720 7e57c2 30 1000000 810,64,1270,364 || fail "animate draws no believed ghost"
  $py "$stats" colour last.rgb:1280x720 7e57c2 0 0 || fail "a truth run's video has the believed ghost's colour"
  # obstacles: a box beside the end of a line (so that the close-up, a third of the overview
  # at most, holds it at the last frame), drawn brown (#8d6e63) in the overview (x 10-800, y 64-504)
  # and in the close-up; none in a run without obstacles
  "$bin" run line --set 'reference={type: line, x0_m: 0, y0_m: 0, heading_rad: 0, speed_m_per_s: 0.5}' \
    --set 'initial_state={x_m: 0, y_m: 0, theta_rad: 0, v_m_per_s: 0.5, w_rad_per_s: 0}' \
    --set disturbance.enabled=false --set duration_s=6 \
    --set 'obstacles=[{center: [2.8, 0.6], size: [1, 0.4], yaw_rad: 0.1}]' --out obx --no-figure --no-replay > /dev/null || fail "obstacle run"
  "$bin" animate obx --out obx.mp4 --fps 10 --speed 2 > /dev/null 2>&1 || fail "animate an obstacle run"
  ffmpeg -v error -sseof -0.2 -i obx.mp4 -frames:v 1 -f rawvideo -pix_fmt rgb24 obx.rgb
  $py "$stats" colour obx.rgb:1280x720 8d6e63 2000 1000000 10,64,800,504 || fail "animate draws no obstacle in the overview"
  $py "$stats" colour obx.rgb:1280x720 8d6e63 200 1000000 810,64,1270,364 || fail "animate draws no obstacle in the close-up"
  $py "$stats" colour last.rgb:1280x720 8d6e63 0 20 || fail "a video without obstacles has their colour (2 stray pixels of the parallel run match it)"
  # a 3 s run at 10 fps and 4x: ceil(3 * 10 / 4) + 1 = 9 frames, 0.9 s; GIF and MP4
  for ext in gif mp4; do
    "$bin" animate short --out "s.$ext" --fps 10 --speed 4 --size 640x360 > /dev/null 2>&1 || fail "animate $ext"
    read -r frames dur <<< "$(probe "s.$ext")"
    [ "$frames" = 9 ] || fail "s.$ext has $frames frames (want 9)"
    close "$dur" 0.9 0.02 || fail "s.$ext lasts $dur s (want 0.9)"
  done
  # the same run at 2x and 25 fps: ceil(3 * 25 / 2) + 1 = 39 frames, 1.56 s
  "$bin" animate short --out s2.mp4 --fps 25 --speed 2 --size 320x180 > /dev/null 2>&1 || fail "animate 2x"
  read -r frames dur <<< "$(probe s2.mp4)"
  [ "$frames" = 39 ] || fail "s2.mp4 has $frames frames (want 39)"
  close "$dur" 1.56 0.02 || fail "s2.mp4 lasts $dur s (want 1.56)"
  # issue 29: a trace that spans 1e-20 s (or 1e-15 s, or a tiny span far from 0) ends in bounded
  # time: the axis ticks were a loop that added a 2e-21 s step up to a 1e-9 s tolerance
  for span in 1e-20 1e-15 1e6+1e-9; do
    rm -rf tiny && cp -r short tiny
    $py - tiny/trace.csv "$span" <<'PY'
import csv, sys
path, span = sys.argv[1], sys.argv[2]
base, width = (1e6, 1e-9) if "+" in span else (0.0, float(span))
rows = list(csv.reader(open(path)))
T = float(rows[-1][0])
for r in rows[1:]:
    r[0] = repr(base + float(r[0]) * width / T)
csv.writer(open(path, "w"), lineterminator="\n").writerows(rows)
PY
    timeout 60 "$bin" animate tiny --out tiny.gif --fps 10 --size 320x180 > /dev/null 2> tiny.err
    rc=$?
    [ $rc = 0 ] || [ $rc = 2 ] || fail "animate of a trace spanning $span s: exit $rc (124: did not end in 60 s): $(tail -2 tiny.err)"
  done
  # ffmpeg missing: a clear error, nothing written
  expect 1 "nhtrack: animate: ffmpeg not found on PATH (install it with \`apt-get install ffmpeg\`); nothing written" -- env PATH=/nonexistent "$bin" animate short --out none.mp4
  [ -e none.mp4 ] && fail "a video without ffmpeg"
  # a failing ffmpeg leaves the earlier video in place and no temporary file
  mkdir fake && printf '#!/bin/sh\ncat > /dev/null\necho "fake ffmpeg failed" >&2\nexit 1\n' > fake/ffmpeg && chmod +x fake/ffmpeg
  before=$(md5sum < s.mp4)
  env PATH="$work/fake:$PATH" "$bin" animate short --out s.mp4 --fps 10 > /dev/null 2> fake.err
  [ $? = 1 ] || fail "a failing ffmpeg did not exit 1"
  grep -q '^nhtrack: animate: ffmpeg failed (exit status 1, see above); nothing written$' fake.err || fail "failing ffmpeg message: $(cat fake.err)"
  [ "$before" = "$(md5sum < s.mp4)" ] || fail "a failed animate changed the earlier video"
  ls -A | grep -q '\.tmp\.' && fail "temporary files left behind"
  finish
fi
echo "unknown part $part"
exit 2
