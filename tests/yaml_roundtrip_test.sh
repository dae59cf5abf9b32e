#!/usr/bin/env bash
# show's YAML survives a YAML 1.1 reader (issue 29): every built-in's `nhtrack show` output is
# loaded with PyYAML (YAML 1.1: it reads `off` as false, `1e-08` as a string), dumped again and
# checked with `nhtrack validate`; the dumped file must also show the same scenario as the
# original (show of the round trip equals show of the built-in).
# usage: yaml_roundtrip_test.sh NHTRACK_BIN SOURCE_DIR
set -u
bin=$1
src=$2
. "$src/tests/expect.sh"
py=/usr/bin/python3
"$py" -c 'import yaml' 2> /dev/null || { echo "FAIL: PyYAML (python3-yaml) is missing"; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp" "$src"/scenarios/.roundtrip_$$_*' EXIT
names=$(ls "$src/scenarios"/*.yaml | xargs -n1 basename | sed 's/\.yaml$//')
n=0
for name in $names; do
  "$bin" show "$name" > "$tmp/$name.yaml" 2> "$tmp/err" || { fail "show $name: $(cat "$tmp/err")"; continue; }
  # the round trip, written beside the built-in's own file so relative CSV paths resolve alike
  out="$src/scenarios/.roundtrip_$$_$name.yaml"
  "$py" - "$tmp/$name.yaml" "$out" <<'PY' || { fail "PyYAML round trip of $name"; continue; }
import sys, yaml
doc = yaml.safe_load(open(sys.argv[1]))
with open(sys.argv[2], "w") as f:
    yaml.safe_dump(doc, f, sort_keys=False)
PY
  if ! "$bin" validate "$out" > /dev/null 2> "$tmp/err"; then
    fail "validate of $name after PyYAML: $(cat "$tmp/err")"
  elif ! diff <("$bin" show "$out" | grep -v '^name:') <(grep -v '^name:' "$tmp/$name.yaml") > "$tmp/diff"; then
    fail "$name after PyYAML shows a different scenario: $(head -20 "$tmp/diff")"
  fi
  rm -f "$out"
  n=$((n + 1))
done
[ "$n" -ge 14 ] || fail "only $n built-ins round-tripped"
echo "$n built-ins round-tripped through PyYAML; $fails failures"
exit $((fails > 0))
