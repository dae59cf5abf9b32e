# Sourced by scripts/make_identify.sh and tests/identify_test.sh: drive the built-in `excite`
# on a robot with the field sensing and actuation profile (its defaults: fused 50 Hz fixes of
# 1 mm / 0.2 deg, 4096-count encoders, 5 ms latency, 10 ms motor lag, Coulomb 0.1 N m and
# viscous 0.02 N m s per wheel, 100 Hz), then `nhtrack identify` the log twice: from the
# trace's wheel speeds, and from the wheel angles 4096-count encoders would report
# (tests/identify_encoder_log.py). The controller's nominals are 30 % above the truth.
#
#   excite_and_identify BIN DIR NAME M_KG I_KG_M2 R_WHEEL_M R_HALF_M TORQUE_LIMIT_N_M
# writes DIR/NAME/ (the run), DIR/NAME/speeds/identified.json and DIR/NAME/angles/identified.json.
# The latency and lag given to identify are the profile's (a motor's data, not M, I, c or d).
IDENTIFY_MOTOR=(--set identify.torque_latency_s=0.005 --set identify.torque_lag_s=0.01)
excite_and_identify() {
  local bin=$1 dir=$2 name=$3 m=$4 i=$5 r=$6 rr=$7 lim=$8
  local mn in_
  mn=$(/usr/bin/python3 -c "print(repr(1.3 * $m))")
  in_=$(/usr/bin/python3 -c "print(repr(1.3 * $i))")
  "$bin" run excite --out "$dir/$name" --no-figure --no-replay \
    --set robot.mass_kg="$m" --set robot.yaw_inertia_kg_m2="$i" \
    --set robot.wheel_radius_m="$r" --set robot.half_track_m="$rr" \
    --set torque_controller.nominal_mass_kg="$mn" --set torque_controller.nominal_yaw_inertia_kg_m2="$in_" \
    --set "torque_controller.theta_hat0=[$mn, $in_, 0, 0]" \
    --set actuator_limits.wheel_torque_n_m="$lim" > "$dir/$name.run.txt" || return 1
  /usr/bin/python3 "$IDENTIFY_SRC/tests/identify_encoder_log.py" "$dir/$name/trace.csv" \
    "$dir/$name/encoders.csv" "$r" "$rr" 4096 || return 1
  "$bin" identify "$dir/$name" --out "$dir/$name/speeds" "${IDENTIFY_MOTOR[@]}" \
    > "$dir/$name/speeds.txt" || return 1
  "$bin" identify "$dir/$name/encoders.csv" --out "$dir/$name/angles" "${IDENTIFY_MOTOR[@]}" \
    --set identify.signals=wheel_angles --set robot.wheel_radius_m="$r" \
    --set robot.half_track_m="$rr" > "$dir/$name/angles.txt" || return 1
}

# the robots: name M I r R torque limit (the paper's; three the project was not tuned for,
# among them the user's 18 kg robot)
IDENTIFY_ROBOTS=(
  "paper 10 5 0.1 0.25 5"
  "small 3 0.04 0.035 0.08 2"
  "user 18 0.9 0.08 0.22 6"
  "large 60 6 0.15 0.3 20"
)
