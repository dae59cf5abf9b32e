#!/usr/bin/env bash
# Two processes, address-space randomisation on, same scenario on a parameterised expression
# reference: reference.csv and trace.csv must be byte-identical (issue 19, determinism).
# usage: reference_determinism_test.sh NHTRACK_BINARY [PAIRS]
set -u
bin=$(realpath "$1")
pairs=${2:-3}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
if [ "$(cat /proc/sys/kernel/randomize_va_space 2>/dev/null || echo 2)" = 0 ]; then
  echo "address-space randomisation is off on this machine; nothing to test"
  exit 77
fi
# a lemniscate of Gerono scaled by parameters, and a parameterised sum of sines
cat > lem.yaml <<'YAML'
name: lemniscate
duration_s: 6
reference:
  type: expression
  x: a*cos(w*t)/(1 + sin(w*t)^2) + b*sin(2*w*t) - c*t
  y: a*sin(w*t)*cos(w*t)/(1 + sin(w*t)^2) + d*cos(3*w*t)*sin(w*t) + 0.1*t
  parameters: {a: 3.3, w: 0.37, b: 0.21, c: 0.013, d: 0.17}
initial_state: {x_m: 3.0, y_m: 0.1, theta_rad: 1.2, v_m_per_s: 0, w_rad_per_s: 0}
YAML
fails=0
for i in $(seq 1 "$pairs"); do
  for k in a b; do
    "$bin" run lem.yaml --out "$k" --no-figure --no-replay > /dev/null || { echo "FAIL: run failed"; exit 1; }
    "$bin" reference lem.yaml --out "$k" --no-figure > /dev/null || { echo "FAIL: reference failed"; exit 1; }
  done
  for f in reference.csv trace.csv; do
    [ -s "a/$f" ] || { echo "FAIL: a/$f was not written"; exit 1; }
    if ! cmp -s "a/$f" "b/$f"; then
      echo "FAIL: pair $i: $f differs between two processes"
      fails=$((fails + 1))
    fi
  done
  rm -rf a b
done
[ "$fails" = 0 ] && echo "ok: $pairs pairs identical"
exit $((fails > 0))
