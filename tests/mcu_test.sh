#!/usr/bin/env bash
# The controller on a microcontroller (ctest mcu_*; docs/deploy.md):
#   mcu_test.sh build SRC OUT          the firmware for mps2-an386 (float, double) and mps2-an500
#                                      (float), with no heap and no unwinding in their link maps,
#                                      and no indirect call below Controller::update or
#                                      wire::RobotSide::measure
#   mcu_test.sh pil BOARD SCALAR SRC OUT BIN   processor in the loop: the emulated board runs the
#                                      controller, the host the plant; the host's float
#                                      controller runs alongside as the twin
#   mcu_test.sh fused BOARD SCALAR SRC OUT BIN   processor in the loop with the board's pose
#                                      filter: the first 20 s of field_circle at 100 Hz, with the
#                                      twin
#   mcu_test.sh refuse SRC OUT BIN     the boards' refusals of bad parameters (a controller value
#                                      on both float boards, robot-side values on the M4F), and
#                                      the host's of a robot-side index out of range
#   mcu_test.sh float SRC OUT BIN      the float controller (natively) against the double one,
#                                      closed loop, 10 min at 100 Hz and at 1 kHz, and
#                                      field_circle for 1 h at 100 Hz
# BIN is the build directory (nhtrack_pil_host, nhtrack_device_float). Every bound checked here
# is stated in docs/deploy.md with the numbers measured. The device measures with its own
# odometry from the encoder counts the host sends (and its pose filter for field_circle's fused
# pose): `circle` runs with the pose from odometry and the velocity from the encoders, of 4096
# counts per revolution on the boards (`odo`), of 10^6 in the float test (`fine`, the most the
# 'P' frame's integers carry: there the two closed loops are compared, and with 4096 counts a
# count that one loop reads and the other not, r q = 0.15 mm of wheel travel, parts them more
# than float does).
set -euo pipefail
mode=$1
py=/usr/bin/python3
odo=(--set sensing.pose=odometry --set sensing.velocity=encoders --set sensing.encoders.counts_per_rev=4096)
fine=(--set sensing.pose=odometry --set sensing.velocity=encoders --set sensing.encoders.counts_per_rev=1000000)

# check JSON VALUE OP BOUND...: fails with the quantity, its value and the bound
check() {
  "$py" - "$@" <<'EOF'
import json, sys
j = json.load(open(sys.argv[1]))
args = sys.argv[2:]
bad = []
for i in range(0, len(args), 3):
    key, op, bound = args[i], args[i + 1], float(args[i + 2])
    v = j[key]
    ok = v <= bound if op == "<=" else v >= bound if op == ">=" else v == bound
    print(f"{sys.argv[1]}: {key} = {v} ({op} {bound}: {'ok' if ok else 'FAILED'})")
    if not ok:
        bad.append(key)
sys.exit(1 if bad else 0)
EOF
}

# expect_refusal WHAT WANT CMD...: CMD exits 2 with the message WANT on its standard error
expect_refusal() {
  local what=$1 want=$2 msg rc
  shift 2
  set +e
  msg=$("$@" 2>&1 > /dev/null)
  rc=$?
  set -e
  if [ $rc -ne 2 ] || [ "$msg" != "$want" ]; then
    echo "mcu_test: $what: exit $rc, message [$msg], expected exit 2 and [$want]" >&2
    exit 1
  fi
  echo "$what: $msg"
}

qemu_cmd() {  # BOARD ELF
  echo "qemu-system-arm -M mps2-$1 -display none -monitor none -serial stdio" \
    "-semihosting-config enable=on,target=native -icount shift=0 -kernel $2"
}

case $mode in
  build)
    src=$2 out=$3
    command -v qemu-system-arm > /dev/null || { echo "mcu_test: qemu-system-arm not found (scripts/setup.sh installs it)" >&2; exit 1; }
    mkdir -p "$out"
    for b in "an386 float" "an500 float" "an386 double"; do
      # shellcheck disable=SC2086
      bash "$src/mcu/build.sh" $b "$out"
      set -- $b
      # no indirect call (virtual, or through a function pointer) anywhere below update, nor
      # below the robot side's measurement (odometry, filter)
      "$py" "$src/mcu/check_calls.py" "$out/firmware-$1-$2.elf"
      "$py" "$src/mcu/check_calls.py" "$out/firmware-$1-$2.elf" \
        "nhtrack::wire::RobotSide::measure(nhtrack::wire::MeasurementFrame const&, nhtrack::ControllerMeasurement&)"
    done
    # the check sees one where there is one: the board's loop calls its port's function pointers
    if "$py" "$src/mcu/check_calls.py" "$out/firmware-an386-float.elf" "nhtrack::device::run(nhtrack::device::Port const&)" > /dev/null; then
      echo "mcu_test: check_calls.py found no indirect call in the board's loop, which has some" >&2
      exit 1
    fi
    ;;
  pil)
    board=$2 scalar=$3 src=$4 out=$5 bin=$6
    elf=$out/firmware-$board-$scalar.elf
    [ -f "$elf" ] || { echo "mcu_test: $elf missing (the mcu_firmware test builds it)" >&2; exit 1; }
    json=$out/pil-$board-$scalar.json
    if [ "$scalar" = float ]; then
      # (every board: the stack's high-water mark since reset, measured by the board's paint,
      # is above 256 bytes, so the measurement works, and within 3/4 of its 16 KiB in mps2.ld)
      # the circle at 100 Hz, the twin being the host's float controller: 60 s on the M4F board,
      # which checks the settled error too; 30 s on the M7 (the same firmware source on another
      # core: the torques against the twin and the double controller, which decide the settled
      # error, are checked; the emulated line costs about 5 ms a period)
      dur=60
      settled=(final_position_error_m "<=" 0.01 max_position_error_last_10_s_m "<=" 0.01)
      if [ "$board" = an500 ]; then dur=30; settled=(); fi
      "$bin/mcu/nhtrack_pil_host" --scenario circle "${odo[@]}" --set control.rate_hz=100 --set duration_s=$dur \
        --device "$(qemu_cmd "$board" "$elf")" --twin "$bin/mcu/nhtrack_device_float" --json "$json" > /dev/null
      check "$json" device_exit_status == 0 twin_exit_status == 0 allocated_bytes_after_setup_max == 0 \
        "${settled[@]}" \
        twin_max_torque_difference_n_m "<=" 1e-4 max_torque_difference_vs_double_n_m "<=" 1e-3 \
        max_position_difference_vs_double_closed_loop_m "<=" 1e-3 \
        instructions_per_update_mean ">=" 500 instructions_per_update_mean "<=" 20000 \
        instructions_per_estimator_mean ">=" 50 instructions_per_estimator_mean "<=" 4000 \
        stack_bytes_max ">=" 256 stack_bytes_max "<=" 12288
    else
      # binary64 in software: the cost per update against the float board's, on the first 20 s of
      # the same run (the cost does not depend on the run's length; the emulated line costs about
      # 5 ms a period, so the 60 s run is kept for the float boards, which check the settled error)
      "$bin/mcu/nhtrack_pil_host" --scenario circle "${odo[@]}" --set control.rate_hz=100 --set duration_s=20 \
        --device "$(qemu_cmd "$board" "$elf")" --json "$json" > /dev/null
      check "$json" device_exit_status == 0 allocated_bytes_after_setup_max == 0 \
        max_torque_difference_vs_double_n_m "<=" 1e-4 instructions_per_update_mean ">=" 5000 \
        instructions_per_estimator_mean ">=" 500 \
        stack_bytes_max ">=" 256 stack_bytes_max "<=" 12288
    fi
    ;;
  fused)
    board=$2 scalar=$3 src=$4 out=$5 bin=$6
    elf=$out/firmware-$board-$scalar.elf
    [ -f "$elf" ] || { echo "mcu_test: $elf missing (the mcu_firmware test builds it)" >&2; exit 1; }
    json=$out/pil-$board-$scalar-field-circle.json
    # field_circle as built in (the pose fused from 4096-count encoders and 50 Hz fixes by the
    # board's PoseFilter), at 100 Hz for 20 s (about 12 s of wall time at the emulated line's
    # 5 ms a period), the twin being the host's float controller. The run starts 5 m from the
    # circle and is still closing on it at 20 s (it settles within 1 cm after about 60 s: the
    # float test's hour), so the error is bounded, not settled: the final error within 2 m (of
    # the 5 m at the start), and the device's run within 0.2 m of the double controller's
    # closed loop. The twin's torques (the same filter and controller in float, natively) within
    # 1e-3 N m of the board's, the double controller's on the same frames within 5e-3 N m.
    dur=20
    # the fixes: taken at j / 50 s, j = 0, 1, ... (every second 100 Hz sample, from t = 0), with
    # no latency each arrives at the sample it is taken at, and the last sample is t = dur
    fixes=$((50 * dur + 1))
    "$bin/mcu/nhtrack_pil_host" --scenario field_circle --set control.rate_hz=100 --set duration_s=$dur \
      --device "$(qemu_cmd "$board" "$elf")" --twin "$bin/mcu/nhtrack_device_float" --json "$json" > /dev/null
    check "$json" device_exit_status == 0 twin_exit_status == 0 allocated_bytes_after_setup_max == 0 \
      fused == 1 fixes_sent == $fixes \
      twin_max_torque_difference_n_m "<=" 1e-3 max_torque_difference_vs_double_n_m "<=" 5e-3 \
      max_position_difference_vs_double_closed_loop_m "<=" 0.2 final_position_error_m "<=" 2 \
      instructions_per_estimator_mean ">=" 500 instructions_per_estimator_mean "<=" 8000 \
      stack_bytes_max ">=" 256 stack_bytes_max "<=" 12288
    ;;
  float)
    src=$2 out=$3 bin=$4
    mkdir -p "$out"
    dev=$bin/mcu/nhtrack_device_float
    for rate in 100 1000; do
      json=$out/float-circle-$rate-hz.json
      "$bin/mcu/nhtrack_pil_host" --scenario circle "${fine[@]}" --set control.rate_hz=$rate --set duration_s=600 \
        --device "$dev" --json "$json" > /dev/null
      check "$json" device_exit_status == 0 max_position_difference_vs_double_closed_loop_m "<=" 1e-3 \
        max_heading_difference_vs_double_closed_loop_rad "<=" 1e-3 max_position_error_last_10_s_m "<=" 0.01 \
        max_relative_estimate_difference_vs_double "<=" 0.05
    done
    # a scenario whose sensing the device cannot reproduce (the truth) is refused before the run
    expect_refusal "the host's refusal of sensing.pose truth" \
      "nhtrack_pil_host: sensing.pose: truth: must be odometry or fused: the device measures with its odometry from the counts" \
      "$bin/mcu/nhtrack_pil_host" --scenario circle --set control.rate_hz=100 --device true
    json=$out/float-field-circle-1h.json
    "$bin/mcu/nhtrack_pil_host" --scenario field_circle --set duration_s=3600 --set control.rate_hz=100 \
      --device "$dev" --json "$json" > /dev/null
    # the board's filter corrects with every fix: 50 Hz for 3600 s from t = 0, 180,001
    check "$json" device_exit_status == 0 max_position_error_settled_m "<=" 0.01 fused == 1 fixes_sent == 180001
    ;;
  refuse)
    # the boards' refusals of bad parameters, each with the message a host build throws
    # (tests/test_wire.cpp); each run is 1 s of its scenario, so that a board that accepted a
    # value would fail soon. Short, so that CI runs it under its command trace (.ci/run: the
    # emulated boards' closed loops, mcu_pil_*, run untraced)
    src=$2 out=$3 bin=$4
    for board in an386 an500; do
      elf=$out/firmware-$board-float.elf
      [ -f "$elf" ] || { echo "mcu_test: $elf missing (the mcu_firmware test builds it)" >&2; exit 1; }
      # a parameter the board's own checks refuse (the paper law's k0_per_s, value 3 of the
      # frame), with the message a host build throws (tests/test_wire.cpp)
      expect_refusal "the board's refusal of k0_per_s = -4" \
        "nhtrack_pil_host: the device refused the parameters: velocity_controller.k0_per_s: -4: must be finite and > 0" \
        "$bin/mcu/nhtrack_pil_host" --scenario circle "${odo[@]}" --set control.rate_hz=100 --set duration_s=1 \
        --device "$(qemu_cmd "$board" "$elf")" --param-value 3=-4
    done
    board=an386 elf=$out/firmware-an386-float.elf
    # robot-side values the board's own checks refuse (the 'P' frame's last values, counted from
    # the first of them: 11 the filter's quantisation sd; 0 the odometry's counts per revolution,
    # negative, and 0, its angle mode, which the side's count frames cannot feed; 14 the fixes'
    # position sd, which the side squares), each with the message a host build throws
    # (tests/test_wire.cpp); INDEX=VALUE|FIELD: VALUE: RULE
    for c in "11=-0.25|pose_filter.quantisation_sd_rad: -0.25: must be finite and >= 0" \
        "0=-4096|odometry.counts_per_rev: -4096: must be >= 0 (0 = the encoders give angles: update_angles)" \
        "14=-0.001|pose_filter.fix_position_sd_m: -0.001: must be finite and >= 0" \
        "0=0|odometry.counts_per_rev: 0: must be > 0 on the robot side (its measurement frames carry the encoders' counts)"; do
      expect_refusal "the board's refusal of robot-side value ${c%%|*}" \
        "nhtrack_pil_host: the device refused the parameters: ${c#*|}" \
        "$bin/mcu/nhtrack_pil_host" --scenario field_circle --set control.rate_hz=100 --set duration_s=1 \
        --device "$(qemu_cmd "$board" "$elf")" --robot-param-value "${c%%|*}"
    done
    # the host's own refusal of an index beyond the robot side's values (no device started)
    expect_refusal "the host's refusal of --robot-param-value 16=1" \
      "nhtrack_pil_host: --robot-param-value: 16=1: must be INDEX=VALUE with 0 <= INDEX < 16 (the robot side's values)
usage: nhtrack_pil_host --scenario NAME_OR_FILE [--set KEY=VALUE]... --device CMD [--twin CMD] [--json FILE] [--param-value INDEX=VALUE] [--robot-param-value INDEX=VALUE]" \
      "$bin/mcu/nhtrack_pil_host" --scenario field_circle --device false --robot-param-value 16=1
    ;;
  *)
    echo "mcu_test: mode: $mode: must be build, pil, fused, refuse or float" >&2
    exit 2
    ;;
esac
