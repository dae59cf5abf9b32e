#!/usr/bin/env bash
# A short fuzz run for ctest: builds the targets (fuzz/build.sh) and runs each of the four
# (expression, samples_csv, scenario, merge) from the checked-in corpus fuzz/corpus/<target>/
# (copied, so the tree is not changed). Exit 77 (skipped) without clang.
# The run is reproducible: a fixed seed (-seed=1) and a fixed number of executions per target
# (about 25 s each on the 2-core CI machine), so two CI runs of one commit mutate the same
# inputs; SECONDS_PER_TARGET only caps a slower machine. Long, random runs are for fuzz/README.md.
# A finding: a crash, a sanitizer report, an exception other than InvalidInput, an input
# taking over 60 s (the instrumented build runs about 6x slower than Release: 10 s there),
# or more than 1 GB of memory.
# usage: fuzz/run_short.sh OUT_DIR [SECONDS_PER_TARGET]
set -u
src=$(cd "$(dirname "$0")/.." && pwd)
out=$1
secs=${2:-60}
command -v clang++-14 > /dev/null || { echo "no clang++-14: skipped"; exit 77; }
ls /usr/lib/llvm-14/lib/clang/*/lib/linux/libclang_rt.fuzzer-x86_64.a > /dev/null 2>&1 ||
  { echo "no libFuzzer runtime (libclang-rt-14-dev): skipped"; exit 77; }
bash "$src/fuzz/build.sh" "$out" || exit 1
fails=0
# inputs up to the size of the biggest seed (scenarios, shards), at least 400 bytes
declare -A max_len=([expression]=400 [samples_csv]=8192 [scenario]=4096 [merge]=8192)
declare -A runs=([expression]=300 [samples_csv]=30000 [scenario]=12000 [merge]=15000)
for t in expression samples_csv scenario merge; do
  corpus=$(mktemp -d)
  cp "$src/fuzz/corpus/$t/"* "$corpus/"
  dict=()
  [ -e "$src/fuzz/$t.dict" ] && dict=(-dict="$src/fuzz/$t.dict")
  LSAN_OPTIONS="suppressions=$src/fuzz/lsan.supp" "$out/fuzz_$t" -artifact_prefix="$out/" "${dict[@]}" \
    -seed=1 -runs="${runs[$t]}" -max_total_time="$secs" -max_len="${max_len[$t]}" -timeout=60 \
    -rss_limit_mb=1024 -print_final_stats=1 "$corpus" > "$out/fuzz_$t.log" 2>&1 ||
    { echo "FAIL: fuzz_$t found something:"; tail -40 "$out/fuzz_$t.log"; fails=$((fails + 1)); }
  grep -E "stat::number_of_executed_units" "$out/fuzz_$t.log"
  rm -rf "$corpus"
done
exit $((fails > 0))
