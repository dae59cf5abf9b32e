#!/usr/bin/env bash
# sweep.png plots what each run's outcome was judged on: r = max(position error / tolerance,
# heading error / tolerance) over the judgement window, so a run that failed on heading alone is
# above r = 1, never among the converged runs. The gnuplot script is captured by a gnuplot on
# PATH that saves it and then runs the real one; its data blocks are checked against runs.csv.
# Also: the title and report.html state the heading tolerance, the legend is below the panels,
# the count axis has integer ticks and the labels are plain (%g: 0.1, not 0.10000).
#   usage: sweep_report_test.sh NHTRACK_BINARY
set -euo pipefail
bin=$1
gp=$(command -v gnuplot || true)
if [ -z "$gp" ]; then
  echo "SKIP: gnuplot not found"
  [ "${NHTRACK_REQUIRE_TOOLS:-0}" = 1 ] && { echo "FAIL: NHTRACK_REQUIRE_TOOLS=1"; exit 1; }
  exit 77
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cd "$tmp"
fail() { echo "FAIL: $*" >&2; exit 1; }
mkdir bin
cat > bin/gnuplot <<EOF
#!/bin/bash
cp "\$1" "$tmp/sweep.gp"
exec "$gp" "\$@"
EOF
chmod +x bin/gnuplot

# the position tolerance is loose (1 m): every failure here is a heading failure
PATH="$tmp/bin:$PATH" "$bin" sweep circle --runs 30 --seed 3 --threads 2 --set duration_s=40 \
  --set goal.position_tolerance_m=1 --set goal.window_s=2 \
  --vary 'goal.heading_tolerance_rad=uniform(0.0001,0.05)' --out sw > /dev/null 2>&1 || true
[ -s sw/sweep.png ] || fail "no sweep.png"
[ -s sweep.gp ] || fail "the gnuplot script was not captured"

/usr/bin/python3 - sw/runs.csv sweep.gp <<'EOF' || fail "plotted data"
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
gp = open(sys.argv[2]).read()
# $S0: drawn value, plotted r, outcome code (0 converged, 1 not converged, 2 diverged)
block = gp.split("$S0 << EOD\n")[1].split("EOD\n")[0].split("\n")[:-1]
pts = [tuple(float(v) for v in l.split()) for l in block]
assert len(pts) == len(rows), (len(pts), len(rows))
heading_failures = 0
for (x, r, o), row in zip(pts, rows):
    tol = float(row["goal.heading_tolerance_rad"])
    assert abs(x - tol) <= 1e-12 * tol, (x, tol)
    p = float(row["window_max_position_error_m"]) / 1.0
    h = float(row["window_max_heading_error_rad"]) / tol
    assert abs(r - max(p, h)) <= 1e-9 * max(p, h), (r, p, h)
    if row["outcome"] == "converged":
        assert o == 0 and r <= 1, (row["run"], r)
    else:
        assert o == 1 and r > 1, (row["run"], r)
        heading_failures += p <= 1
assert heading_failures >= 3, f"only {heading_failures} runs failed on heading alone"
assert any(row["outcome"] == "converged" for row in rows), "no run converged"
EOF
grep -qF "heading within uniform(0.0001,0.05) rad over the last 2 s" sweep.gp || fail "the title does not state the heading tolerance"
grep -q "^set key below" sweep.gp || fail "the legend is not below the panels"
grep -q "key top right\|key inside" sweep.gp && fail "a legend inside a panel"
grep -qE "^set ytics 0, [0-9]+$" sweep.gp || fail "the count axis has no integer tick step"
grep -q "^set format x '%g'" sweep.gp || fail "x labels are not %g"
grep -qF "heading within uniform(0.0001,0.05) rad" sw/report.html || fail "report.html does not state the heading tolerance"
echo "sweep report: ok"
