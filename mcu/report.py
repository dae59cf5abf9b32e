#!/usr/bin/python3
"""The tables of docs/deploy.md (the microcontroller and single precision), from what the
ctest tests mcu_* and float_controller_stays_near_the_double_one wrote:
   ctest --test-dir build -R 'mcu_|float_controller'
   /usr/bin/python3 mcu/report.py build"""
import json
import os
import subprocess
import sys

build = sys.argv[1]
fw = os.path.join(build, "mcu", "fw")
fl = os.path.join(build, "mcu", "float")


def load(path):
    with open(path) as f:
        return json.load(f)


print("### Instructions per update (QEMU, -icount shift=0; `circle` at 100 Hz)\n")
print("| board | scalar | run [s] | update: mean | max | odometry (measurement): mean | max | "
      "stack high-water mark [bytes] | final position error [m] | twin (host float) |")
print("|---|---|---|---|---|---|---|---|---|---|")
for board, scalar in [("an386", "float"), ("an500", "float"), ("an386", "double")]:
    j = load(os.path.join(fw, f"pil-{board}-{scalar}.json"))
    twin = (f"{j['twin_steps_bit_identical']} of {j['steps']} identical, max {j['twin_max_torque_difference_n_m']:.2g} N m"
            if "twin_steps_bit_identical" in j else "(none)")
    print(f"| mps2-{board} | {scalar} | {j['duration_s']:g} | {j['instructions_per_update_mean']:,.0f} | "
          f"{j['instructions_per_update_max']:,.0f} | {j['instructions_per_estimator_mean']:,.0f} | "
          f"{j['instructions_per_estimator_max']:,.0f} | {j.get('stack_bytes_max', 0):,} | "
          f"{j['final_position_error_m']:.3g} | {twin} |")
j = load(os.path.join(fw, "pil-an386-float-field-circle.json"))
print(f"\nThe board's pose filter in the loop (`mcu_pil_an386_float_field_circle`: `field_circle`, fused, "
      f"{j['duration_s']:g} s at 100 Hz on mps2-an386, float): update {j['instructions_per_update_mean']:,.0f} "
      f"instructions (mean), odometry and filter {j['instructions_per_estimator_mean']:,.0f} (mean) and "
      f"{j['instructions_per_estimator_max']:,.0f} (max) per measurement, {j['fixes_sent']:,} fixes; the twin "
      f"{j['twin_steps_bit_identical']} of {j['steps']} identical, max {j['twin_max_torque_difference_n_m']:.2g} N m; "
      f"final position error {j['final_position_error_m']:.3g} m (from its 5 m start, still closing).")
f = load(os.path.join(fw, "pil-an386-float.json"))
d = load(os.path.join(fw, "pil-an386-double.json"))
print(f"\nbinary64 in software costs {d['instructions_per_update_mean'] / f['instructions_per_update_mean']:.1f}x "
      "the instructions of float on the Cortex-M4F.\n")

print("### Code and RAM (`mcu/size_report.py`)\n")
for board, scalar in [("an386", "float"), ("an386", "double")]:
    print(f"`firmware-{board}-{scalar}`:\n")
    out = subprocess.run([sys.executable, os.path.join(os.path.dirname(__file__), "size_report.py"),
                          os.path.join(fw, f"firmware-{board}-{scalar}.map")], capture_output=True, text=True,
                         check=True).stdout.splitlines()
    print("| " + " | ".join(["part", "code [bytes]", "RAM [bytes]"]) + " |")
    print("|---|---|---|")
    for line in out[1:]:
        parts = line.rsplit(None, 2)
        print(f"| {parts[0].strip()} | {int(parts[1]):,} | {int(parts[2]):,} |")
    print()

print("### The float controller against the double one (natively, closed loop)\n")
print("| run | steps | max position difference [m] | max heading difference [rad] | "
      "max relative estimate difference | settled error, float [m] | settled error, double [m] |")
print("|---|---|---|---|---|---|---|")
for name, label in [("float-circle-100-hz", "circle, 10 min, 100 Hz"), ("float-circle-1000-hz", "circle, 10 min, 1 kHz"),
                    ("float-field-circle-1h", "field_circle, 1 h, 100 Hz")]:
    j = load(os.path.join(fl, name + ".json"))
    print(f"| {label} | {j['steps']:,} | {j['max_position_difference_vs_double_closed_loop_m']:.2g} | "
          f"{j['max_heading_difference_vs_double_closed_loop_rad']:.2g} | "
          f"{j['max_relative_estimate_difference_vs_double']:.2g} | {j['max_position_error_settled_m']:.3g} | "
          f"{j['double_closed_loop']['max_position_error_settled_m']:.3g} |")
