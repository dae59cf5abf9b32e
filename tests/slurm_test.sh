#!/usr/bin/env bash
# scripts/sweep_slurm.sbatch on a real Slurm: a one-node cluster on localhost (munged, slurmctld,
# slurmd from scripts/slurm_local.sh, generated slurm.conf and munge key in a temp dir) runs a
# sweep as an array of 8 shards and the dependent merge job, submitted as the script's header
# says. The merged runs.csv must equal the unsharded sweep's byte for byte. Then the faults:
#   - a shard task fails: the merge job is cancelled without running, nothing is merged, and a
#     merge by hand exits 2 naming the missing shard;
#   - that shard re-run alone (SHARDS=8): the merge gives the unsharded result again;
#   - the array cancelled (scancel) while it runs: the merge is cancelled, nothing is merged.
# Every daemon started is stopped on exit, failure included.
# Skips (exit 77) without Slurm, or fails instead when NHTRACK_REQUIRE_TOOLS=1 (CI).
#   usage: slurm_test.sh NHTRACK_BINARY SOURCE_DIR
set -euo pipefail
bin=$(realpath "$1")
src=$(realpath "$2")

for t in munged slurmctld slurmd sbatch scancel scontrol sinfo; do
  if ! command -v "$t" > /dev/null; then
    echo "SKIP: $t not found (apt-get install slurm-wlm munge); Slurm was not tested"
    [ "${NHTRACK_REQUIRE_TOOLS:-0}" = 1 ] && { echo "FAIL: NHTRACK_REQUIRE_TOOLS=1"; exit 1; }
    exit 77
  fi
done

tmp=$(mktemp -d)
# shellcheck source=../scripts/slurm_local.sh
source "$src/scripts/slurm_local.sh"
cleanup() {
  slurm_down
  rm -rf "$tmp"
}
trap cleanup EXIT
# a timeout's SIGTERM (ctest) or ^C: stop the daemons too
trap 'exit 1' INT TERM
fail() {
  echo "FAIL: $*" >&2
  for f in "$tmp"/slurm/slurmctld.log "$tmp"/slurm/slurmd.log; do
    [ -f "$f" ] && { echo "--- $f (end)" >&2; tail -n 15 "$f" >&2; }
  done
  exit 1
}
cd "$tmp"

same_json() {  # same_json A B: equal apart from the timing fields
  /usr/bin/python3 - "$1" "$2" <<'EOF'
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
for j in (a, b):
    for k in ("wall_time_s", "throughput_runs_per_s", "threads"):
        j.pop(k)
sys.exit(0 if a == b else 1)
EOF
}

sweep_args="circle --runs 40 --seed 5 --vary robot.mass_kg=rel(50%) --vary robot.yaw_inertia_kg_m2=uniform(2.5,7.5) --set duration_s=2"
read -r -a args <<< "$sweep_args"
"$bin" sweep "${args[@]}" --threads 2 --out "$tmp/whole" > /dev/null 2>&1

slurm_up "$tmp/slurm" || fail "Slurm did not come up"

# submit DIR NHTRACK ARRAY: the array of 8 shards (0-7, or with a throttle 0-7%N) and the
# merge, as the script's header says (one CPU per task, so that two run at once here); prints
# "ARRAY_JOB MERGE_JOB"
submit() {
  local out=$1 nh=$2 jid mid
  mkdir -p "$out"
  jid=$(OUT="$out" NHTRACK="$nh" SWEEP_ARGS="$sweep_args" sbatch --parsable --array="$3" \
        --cpus-per-task=1 --output="$out/task-%a.log" "$src/scripts/sweep_slurm.sbatch")
  mid=$(sbatch --parsable --dependency="afterok:$jid" --kill-on-invalid-dep=yes \
        --job-name=nhtrack-merge --output="$out/merge.log" --wrap "$bin merge $out/shards/* --out $out")
  echo "$jid $mid"
}
# count STATE JOB: how many of the job's tasks are in STATE
count() { slurm_states "$2" | grep -c "^$1\$" || true; }

# --- the sweep as 8 array tasks and the dependent merge (a throttle %N does not change M) --------
read -r jid mid <<< "$(submit "$tmp/ok" "$bin" 0-7%3)"
slurm_wait "$mid" || fail "the merge job did not finish"
[ "$(count COMPLETED "$jid")" -eq 8 ] || fail "array tasks: $(slurm_states "$jid" | sort | uniq -c | xargs)"
[ "$(slurm_states "$mid")" = COMPLETED ] || fail "merge job: $(slurm_states "$mid"); $(cat "$tmp/ok/merge.log")"
for k in $(seq 1 8); do
  n=$(($(wc -l < "$tmp/ok/shards/$k/runs.csv") - 1))
  [ "$n" -eq 5 ] || fail "shard $k/8 has $n runs, expected 5"
done
cmp "$tmp/whole/runs.csv" "$tmp/ok/runs.csv" || fail "merged runs.csv differs from the unsharded one"
same_json "$tmp/whole/sweep.json" "$tmp/ok/sweep.json" || fail "merged sweep.json differs"

# --- a shard task that fails (its node dies, say): shard 4 exits 1 before running -----------------
cat > "$tmp/flaky" <<EOF
#!/bin/bash
case " \$* " in *" --shard 4/8 "*) echo "simulated node failure" >&2; exit 1 ;; esac
exec "$bin" "\$@"
EOF
chmod +x "$tmp/flaky"
read -r jid mid <<< "$(submit "$tmp/fault" "$tmp/flaky" 0-7)"
slurm_wait "$jid" || fail "the array with a failing task did not finish"
slurm_wait "$mid" || fail "the merge after a failed task is still pending"
[ "$(count COMPLETED "$jid")" -eq 7 ] && [ "$(count FAILED "$jid")" -eq 1 ] ||
  fail "array with a failing task: $(slurm_states "$jid" | sort | uniq -c | xargs)"
[ "$(slurm_states "$mid")" = CANCELLED ] || fail "merge after a failed task: $(slurm_states "$mid"), not CANCELLED"
[ ! -e "$tmp/fault/merge.log" ] || fail "the merge job ran after a failed task: $(cat "$tmp/fault/merge.log")"
[ ! -e "$tmp/fault/runs.csv" ] && [ ! -e "$tmp/fault/sweep.json" ] || fail "something was merged after a failed task"
[ ! -e "$tmp/fault/shards/4" ] || fail "the failed task left a shard"
# a merge by hand names the missing shard and writes nothing
rc=0
"$bin" merge "$tmp/fault/shards/"* --out "$tmp/fault" > /dev/null 2> "$tmp/err" || rc=$?
[ "$rc" -eq 2 ] || fail "merge without shard 4: exit $rc, expected 2"
grep -q "4/8" "$tmp/err" || fail "merge without shard 4 does not name it: $(cat "$tmp/err")"
[ ! -e "$tmp/fault/runs.csv" ] || fail "a failed merge wrote runs.csv"

# --- the failed shard re-run alone, then the merge again ---------------------------------------
rid=$(OUT="$tmp/fault" NHTRACK="$bin" SWEEP_ARGS="$sweep_args" SHARDS=8 sbatch --parsable --array=3 \
      --cpus-per-task=1 --output="$tmp/fault/rerun-%a.log" "$src/scripts/sweep_slurm.sbatch")
mid=$(sbatch --parsable --dependency="afterok:$rid" --kill-on-invalid-dep=yes --output="$tmp/fault/merge.log" \
      --wrap "$bin merge $tmp/fault/shards/* --out $tmp/fault")
slurm_wait "$mid" || fail "the merge after the re-run did not finish"
[ "$(slurm_states "$rid")" = COMPLETED ] || fail "re-run of shard 4: $(slurm_states "$rid"); $(cat "$tmp/fault/rerun-3.log")"
[ "$(slurm_states "$mid")" = COMPLETED ] || fail "merge after the re-run: $(slurm_states "$mid"); $(cat "$tmp/fault/merge.log")"
cmp "$tmp/whole/runs.csv" "$tmp/fault/runs.csv" || fail "runs.csv after the re-run differs from the unsharded one"
same_json "$tmp/whole/sweep.json" "$tmp/fault/sweep.json" || fail "sweep.json after the re-run differs"

# --- the array cancelled while it runs: shard 1 finishes, the others are slow -----------------------
cat > "$tmp/slow" <<EOF
#!/bin/bash
case " \$* " in *" --shard 1/8 "*) ;; *) sleep 60 ;; esac
exec "$bin" "\$@"
EOF
chmod +x "$tmp/slow"
read -r jid mid <<< "$(submit "$tmp/cancel" "$tmp/slow" 0-7)"
for _ in $(seq 600); do [ -f "$tmp/cancel/shards/1/sweep.json" ] && break; sleep 0.1; done
[ -f "$tmp/cancel/shards/1/sweep.json" ] || fail "shard 1 of the array to cancel did not finish in 60 s"
scancel "$jid"
slurm_wait "$jid" || fail "the cancelled array did not end"
slurm_wait "$mid" || fail "the merge after a cancelled array is still pending"
[ "$(count CANCELLED "$jid")" -ge 1 ] || fail "cancelled array: $(slurm_states "$jid" | sort | uniq -c | xargs)"
[ "$(slurm_states "$mid")" = CANCELLED ] || fail "merge after a cancelled array: $(slurm_states "$mid"), not CANCELLED"
[ ! -e "$tmp/cancel/runs.csv" ] && [ ! -e "$tmp/cancel/sweep.json" ] || fail "something was merged after scancel"
[ ! -e "$tmp/cancel/merge.log" ] || fail "the merge job ran after scancel"

# every daemon started is gone
pids=("${slurm_pids[@]}")
slurm_down
for p in "${pids[@]}"; do ! kill -0 "$p" 2> /dev/null || fail "daemon $p still runs after slurm_down"; done
echo "slurm: ok"
