#!/usr/bin/env bash
# A short fuzz run for ctest: builds the targets (fuzz/build.sh) and runs each for 25 s from
# the checked-in corpus (copied, so the tree is not changed). Exit 77 (skipped) without clang.
# usage: fuzz/run_short.sh OUT_DIR [SECONDS_PER_TARGET]
set -u
src=$(cd "$(dirname "$0")/.." && pwd)
out=$1
secs=${2:-25}
command -v clang++-14 > /dev/null || { echo "no clang++-14: skipped"; exit 77; }
ls /usr/lib/llvm-14/lib/clang/*/lib/linux/libclang_rt.fuzzer-x86_64.a > /dev/null 2>&1 ||
  { echo "no libFuzzer runtime (libclang-rt-14-dev): skipped"; exit 77; }
bash "$src/fuzz/build.sh" "$out" || exit 1
fails=0
for t in expression; do
  corpus=$(mktemp -d)
  cp "$src/fuzz/corpus/$t/"* "$corpus/"
  LSAN_OPTIONS="suppressions=$src/fuzz/lsan.supp" "$out/fuzz_$t" -artifact_prefix="$out/" \
    -max_total_time="$secs" -max_len=400 -timeout=60 \
    -rss_limit_mb=2048 -print_final_stats=1 "$corpus" > "$out/fuzz_$t.log" 2>&1 ||
    { echo "FAIL: fuzz_$t found something:"; tail -40 "$out/fuzz_$t.log"; fails=$((fails + 1)); }
  grep -E "stat::number_of_executed_units" "$out/fuzz_$t.log"
  rm -rf "$corpus"
done
exit $((fails > 0))
