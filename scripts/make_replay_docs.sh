#!/usr/bin/env bash
# Regenerates docs/replay.md, its screenshots (docs/figures/replay_*.png, compare_garage.png,
# sweep_report.png) and the README's animation (docs/figures/parallel_replay.gif): runs the
# scenarios, takes the screenshots with headless Chromium and renders the GIF with
# `nhtrack animate`. Needs a built nhtrack (bash scripts/setup.sh), chromium and ffmpeg.
#   NHTRACK_BUILD_DIR   build directory (default build)
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
bin="$root/${NHTRACK_BUILD_DIR:-build}/nhtrack"
[ -x "$bin" ] || { echo "make_replay_docs: $bin not found; run bash scripts/setup.sh first" >&2; exit 1; }
chrome=$(command -v chromium) || { echo "make_replay_docs: chromium not found (apt-get install chromium)" >&2; exit 1; }
command -v ffmpeg > /dev/null || { echo "make_replay_docs: ffmpeg not found (apt-get install ffmpeg)" >&2; exit 1; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fig="$root/docs/figures"

shot() {  # shot PAGE QUERY OUT.png HEIGHT
  local prof
  prof=$(mktemp -d "$work/profile.XXXXXX")
  "$chrome" --headless --no-sandbox --disable-gpu --disable-background-networking \
    --disable-component-update --disable-sync --no-first-run --hide-scrollbars \
    --force-device-scale-factor=1 --user-data-dir="$prof" --virtual-time-budget=5000 \
    --window-size=1280,"$4" --screenshot="$3" "file://$1$2" > /dev/null 2>&1
  echo "  $3"
}
size_kb() { echo $(( ($(stat -c %s "$1") + 512) / 1024 )); }

cd "$work"
echo "runs"
"$bin" run parallel --out parallel > parallel.out
# control.estimator_update pinned to euler: the default when these tables were measured; exact_hold is the default since issue 30, and these tables are not regenerated with it yet
"$bin" run circle --plant mujoco --set control.estimator_update=euler --set disturbance.amplitude=0.1 --set disturbance.offset=1 \
  --set disturbance.transient_gain=1 --out mujoco > mujoco.out 2> /dev/null
"$bin" run garage --out paper --no-figure > /dev/null
"$bin" run garage --set velocity_controller.type=kanayama --out kanayama --no-figure > /dev/null
"$bin" compare paper kanayama --out compare --no-figure > /dev/null
"$bin" sweep parallel --runs 64 --seed 1 --vary 'robot.mass_kg=rel(50%)' \
  --vary 'velocity_controller.k1_per_s=uniform(1,8)' --out sweep > sweep.out 2> /dev/null

echo "screenshots"
shot "$work/parallel/replay.html" "?t=20" "$fig/replay_parallel.png" 1000
shot "$work/mujoco/replay.html" "?t=12" "$fig/replay_mujoco.png" 1000
shot "$work/compare/compare.html" "?t=10" "$fig/compare_garage.png" 1000
shot "$work/sweep/report.html" "" "$fig/sweep_report.png" 1500

echo "animation"
start=$(date +%s.%N)
"$bin" animate parallel --out "$fig/parallel_replay.gif" --fps 10 --speed 4 --size 800x450 > gif.out 2> /dev/null
gif_s=$(python3 -c "print(f'{$(date +%s.%N) - $start:.1f}')")
load=$(cut -d' ' -f1 /proc/loadavg)
TIMEFORMAT='%R %U %S'
{ time "$bin" animate parallel --out parallel.mp4 --fps 30 > mp4.out 2> /dev/null; } 2> mp4.time
read -r mp4_s mp4_u mp4_sys < mp4.time
mp4_s=$(python3 -c "print(f'{$mp4_s:.1f}')")
mp4_cpu=$(python3 -c "print(f'{$mp4_u + $mp4_sys:.1f}')")
echo "  $fig/parallel_replay.gif"

replay_kb=$(size_kb parallel/replay.html)
mujoco_kb=$(size_kb mujoco/replay.html)
compare_kb=$(size_kb compare/compare.html)
report_kb=$(size_kb sweep/report.html)
gif_kb=$(size_kb "$fig/parallel_replay.gif")
mp4_mb=$(python3 -c "print(f'{$(stat -c %s parallel.mp4) / 1e6:.1f}')")
cpus=$(nproc)

cat > "$root/docs/replay.md" << EOF
# Watching a run: replay pages, videos and the sweep report

Every \`nhtrack run\` writes \`replay.html\` beside \`figure.png\`; \`nhtrack compare\` writes
\`compare.html\`; \`nhtrack sweep\` writes \`sweep.png\` and \`report.html\`; \`nhtrack animate\`
renders a run to an MP4 or a GIF. The pages are single files with their data, CSS and
JavaScript inline: they open from disk, offline, in any browser. Regenerate this page and its
pictures with \`bash scripts/make_replay_docs.sh\`.

## replay.html

\`\`\`sh
build/nhtrack run parallel      # out/parallel/replay.html
\`\`\`

![replay of parallel parking at t = 20 s](figures/replay_parallel.png)

*\`out/parallel/replay.html?t=20\` (${replay_kb} kB). The paper's Case 3 with zero initial estimates,
which does not converge (see [results.md](results.md)).*

- **The (x, y) plane** holds the whole run; a close-up follows the robot. The footprint is to
  scale: each wheel is drawn as long as its diameter \`2 r\`, and the wheels are \`2 R\` apart
  (\`robot.wheel_radius_m\`, \`robot.half_track_m\`, also in \`summary.json\`'s \`plant\`); the
  chassis outline is schematic, since the model has no chassis size. Where the footprint is under 6 pixels
  across, a ring marks it. The reference is the grey ghost, and the trail so far is solid
  over the faint whole path. When the reference is off the close-up, a line points to it
  with the distance.
- **The readout** has, at the current time, x_e, y_e, θ_e, the position error
  √(x_e² + y_e²), both wheel torques and the estimates M̂, Î.
- **Four panels** with a cursor at the current time: the position error on a log scale with
  the goal's tolerance, the heading error, the wheel torques (clipped, and said so, when one
  peak is more than 3 times the 99th percentile), and the estimates beside the plant's M and I.
- **Controls:** play/pause (or the space bar), speed 0.25× to 8×, and the time slider.
  \`replay.html?t=12.5\` shows that instant, paused: a link to a moment.
- **Size:** a 40 s run on the 10 ms grid has 4001 rows and makes a ${replay_kb} kB page. At
  most 12000 rows over all robots go into a page. A longer trace is thinned by a common stride,
  and the page says so: a 40 s run on a 1 ms grid keeps every 4th row. \`--no-replay\` skips
  the page.

For a MuJoCo run the ideal model under the same controller, rate and limits is a second,
red dashed ghost, and every panel and the readout show both:

![MuJoCo replay with the ideal model as a ghost](figures/replay_mujoco.png)

*\`nhtrack run circle --plant mujoco\` with the scaled disturbance of [physics.md](physics.md),
at t = 12 s (${mujoco_kb} kB).*

## compare.html

\`\`\`sh
build/nhtrack run garage --out out/paper
build/nhtrack run garage --set velocity_controller.type=kanayama --out out/kanayama
build/nhtrack compare out/paper out/kanayama --out out/compare   # out/compare/compare.html
\`\`\`

![the paper's law against Kanayama's on the garage manoeuvre](figures/compare_garage.png)

*The paper's law (blue) against Kanayama's (red) backing into the garage, at t = 10 s
(${compare_kb} kB). The reference ghost is the first run's. Kanayama's run has implausible
torque peaks (its \`implausible_torque\` warning is listed under the panels), so the torque
panel is clipped and says so.*

## nhtrack animate

\`\`\`sh
build/nhtrack animate out/parallel --out parallel.mp4            # 1280x720, 30 fps, 1x
build/nhtrack animate out/parallel --out parallel.gif --fps 10 --speed 4 --size 800x450
\`\`\`

The same view, drawn with Cairo and encoded by ffmpeg. The video has
\`ceil((T1 − T0) fps / speed) + 1\` frames, so a 40 s run at 30 fps and 1× is 1201 frames and
40.03 s; the last frame is the run's end. The file is written under a temporary name and
renamed when ffmpeg has finished; progress goes to the terminal. Without ffmpeg, animate
says so and exits 1.

When this page was made, on ${cpus} cores shared with other work (load average ${load}), the
40 s run took ${mp4_s} s to render at 30 fps (1201 frames, MP4 of ${mp4_mb} MB) and ${mp4_cpu} s
of CPU, ffmpeg's included. The drawing (nhtrack) and the encoding (ffmpeg, x264 ultrafast)
run side by side, so the wall time depends on what else the machine runs, the CPU time much
less. The README's GIF took ${gif_s} s (101 frames, ${gif_kb} kB).

## sweep.png and report.html

\`\`\`sh
build/nhtrack sweep parallel --runs 64 --seed 1 --vary 'robot.mass_kg=rel(50%)' \\
  --vary 'velocity_controller.k1_per_s=uniform(1,8)'     # out/sweep-parallel/report.html
\`\`\`

![the sweep report](figures/sweep_report.png)

*The report (${report_kb} kB with sweep.png inline): the run counts by outcome, the
percentiles of sweep.json, the histogram of the final position error and one scatter per
varied key, coloured by outcome, and the runs that did not converge with their seeds, their
drawn values and the command that re-runs each one alone.*

A re-run command is \`nhtrack run SCENARIO\` with the sweep's own \`--plant\` and \`--set\`, then
the run's drawn values as runs.csv has them (shortest round-trip decimals), so the run
reproduces the sweep's row. \`nhtrack merge\` does not write a report: the shards' files do
not record the sweep's \`--set\` and \`--plant\` that the commands need.
EOF
echo "wrote docs/replay.md"
