#!/usr/bin/env bash
# Cross-compiles the controller firmware for QEMU's mps2 boards with Debian's gcc-arm-none-eabi
# and newlib (nano), and reports its code and RAM sizes.
#   mcu/build.sh BOARD SCALAR OUT_DIR
#     BOARD   an386 (Cortex-M4F: -mcpu=cortex-m4 -mfpu=fpv4-sp-d16 -mfloat-abi=hard)
#             an500 (Cortex-M7 with the single-precision FPU of an STM32F746: -mfpu=fpv5-sp-d16)
#     SCALAR  float (NHTRACK_FLOAT, the FPU) or double (binary64, in software on these FPUs)
# Writes OUT_DIR/firmware-BOARD-SCALAR.elf, .map and a line of sizes (.size: text data bss).
# Fails when the link map shows a heap (newlib's _malloc_r, _sbrk; board.cpp's malloc only stops the board) or exception unwinding (__cxa_throw,
# __gxx_personality_v0, _Unwind_*): the firmware is built to need neither.
set -euo pipefail
cd "$(dirname "$0")/.."
board=${1:?board: an386 or an500}
scalar=${2:?scalar: float or double}
out=${3:?output directory}
case $board in
  an386) cpu=(-mcpu=cortex-m4 -mfpu=fpv4-sp-d16 -mfloat-abi=hard) ;;
  an500) cpu=(-mcpu=cortex-m7 -mfpu=fpv5-sp-d16 -mfloat-abi=hard) ;;
  *) echo "mcu/build.sh: board: $board: must be an386 or an500" >&2; exit 2 ;;
esac
case $scalar in
  float) real=(-DNHTRACK_FLOAT -fsingle-precision-constant) ;;
  double) real=() ;;
  *) echo "mcu/build.sh: scalar: $scalar: must be float or double" >&2; exit 2 ;;
esac
cxx=${ARM_CXX:-arm-none-eabi-g++}
command -v "$cxx" > /dev/null || { echo "mcu/build.sh: $cxx not found (scripts/setup.sh installs gcc-arm-none-eabi)" >&2; exit 1; }
mkdir -p "$out"
name=$out/firmware-$board-$scalar
# the sources in four groups, the parts of mcu/size_report.py (its code and RAM table reads the
# link map by object: PART.o)
declare -A groups=(
  [update]="src/control/controller.cpp src/control/velocity_controller.cpp src/control/adaptive_torque.cpp src/control/estimator.cpp src/model/robot.cpp"
  [odometry]="src/control/odometry.cpp src/control/pose_filter.cpp"
  [checks]="src/control/adaptive_torque_params.cpp src/core/error.cpp"
  [board]="mcu/mps2/board.cpp mcu/device.cpp src/control/wire.cpp")
flags=("${cpu[@]}" -mthumb "${real[@]}" -std=c++20 -O2 -ffp-contract=off -DNDEBUG -DEIGEN_NO_DEBUG
  -fno-exceptions -fno-rtti -fno-unwind-tables -fno-asynchronous-unwind-tables
  -fno-threadsafe-statics -ffunction-sections -fdata-sections
  -Iinclude -isystem /usr/include/eigen3
  -DNHTRACK_NO_THREADS -Wall -Wextra -Wno-psabi)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# each group one unity translation unit (every source includes the same Eigen, which each would
# otherwise parse and instantiate again; the sources are written to be concatenated,
# cmake/NhtrackBuildSpeed.cmake), two at a time (the machine's two cores), then linked
for g in "${!groups[@]}"; do
  for f in ${groups[$g]}; do echo "#include \"$PWD/$f\""; done > "$tmp/$g.cpp"
done
printf '%s\n' "${!groups[@]}" | xargs -P 2 -I{} "$cxx" "${flags[@]}" -c "$tmp/{}.cpp" -o "$tmp/{}.o"
"$cxx" "${flags[@]}" --specs=nano.specs -nostartfiles -T mcu/mps2/mps2.ld \
  -Wl,--gc-sections -Wl,-Map="$tmp/fw.map" "$tmp"/*.o -lm -o "$tmp/fw.elf"
# no heap, no unwinding: none of these may be linked
bad=$(grep -oE '\b(_malloc_r|_free_r|_sbrk|_sbrk_r|__malloc_av_|__cxa_throw|__cxa_begin_catch|__gxx_personality_v0|_Unwind_[A-Za-z_]+)\b' "$tmp/fw.map" | sort -u || true)
if [ -n "$bad" ]; then
  echo "mcu/build.sh: $name: the link map shows a heap or exception unwinding:" $bad >&2
  exit 1
fi
mv "$tmp/fw.map" "$name.map"
mv "$tmp/fw.elf" "$name.elf"
arm-none-eabi-size -A "$name.elf" | awk -v n="$(basename "$name")" '
  $1==".text"||$1==".ARM.exidx"{text+=$2} $1==".data"{data+=$2} $1==".bss"{bss+=$2} $1==".stack"{stack+=$2}
  END{printf "%s: code %d bytes (.text, .rodata, .ARM.exidx), data %d bytes, bss %d bytes, stack %d bytes\n", n, text, data, bss, stack}' | tee "$name.size"
