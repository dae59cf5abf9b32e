#!/usr/bin/env bash
# Issue 19: a 7200 s run on an expression reference against the same circle as the built-in:
# the wall time of `nhtrack run` (median of 3 each) and their ratio (the bound is 3).
# usage: measure_expression_speed.sh NHTRACK_BINARY
set -eu
bin=$(realpath "$1")
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
"$bin" show circle > circle.yaml
/usr/bin/python3 - <<'PY'
s = open("circle.yaml").read()
s = s.replace("duration_s: 30", "duration_s: 7200", 1)
a, b = s.index("\nreference:\n") + 1, s.index("\nvelocity_controller:") + 1
open("circle7200.yaml", "w").write(s)
open("expr7200.yaml", "w").write(
    s[:a] + "reference:\n  type: expression\n  x: 5*sin(0.2*t)\n  y: -5*cos(0.2*t)\n" + s[b:])
PY
median() {  # median FILE.yaml: the median wall time [s] of 3 runs
  for i in 1 2 3; do
    /usr/bin/time -f '%e' -o t "$bin" run "$1" --out o --no-figure --no-replay > /dev/null
    tail -n 1 t
  done | sort -g | sed -n 2p
}
c=$(median circle7200.yaml)
e=$(median expr7200.yaml)
echo "7200 s run: built-in circle $c s, the circle as an expression $e s (medians of 3); ratio $(awk -v a="$e" -v b="$c" 'BEGIN { printf "%.2f", a / b }')"
