#!/usr/bin/python3
"""No indirect call in Controller::update: walks the call graph of the firmware from the streamed
update, through every direct call and tail branch, and fails at any indirect branch with link
(`blx rN`: a virtual call, or a call through a function pointer such as a std::visit table).
   mcu/check_calls.py FIRMWARE.elf [ROOT]   (ROOT: another function, demangled)"""
import re
import subprocess
import sys

ROOT = sys.argv[2] if len(sys.argv) > 2 else "nhtrack::Controller::update(nhtrack::ControllerMeasurement const&, nhtrack::ReferenceSample const&, nhtrack::ControllerOutput&)"

dis = subprocess.run(["arm-none-eabi-objdump", "-dC", "--no-show-raw-insn", sys.argv[1]],
                     capture_output=True, text=True, check=True).stdout
funcs = {}  # name -> list of instruction lines
addr_name = {}
current = None
for line in dis.splitlines():
    m = re.match(r"^([0-9a-f]+) <(.*)>:$", line)
    if m:
        current = m.group(2)
        addr_name[int(m.group(1), 16)] = current
        funcs[current] = []
    elif current and re.match(r"^\s+[0-9a-f]+:", line):
        funcs[current].append(line)
if ROOT not in funcs:
    sys.exit(f"check_calls: {ROOT}: not in {sys.argv[1]}")
seen, todo, bad = set(), [ROOT], []
while todo:
    f = todo.pop()
    if f in seen:
        continue
    seen.add(f)
    for ins in funcs.get(f, []):
        if re.search(r"\sblx\s+r\d+|\sblx\s+(ip|lr|sl|fp)", ins):
            bad.append(f"{f}: {ins.strip()}")
        m = re.search(r"\s(bl|b|b\.w|b\w\w|b\w\w\.w)\s+[0-9a-f]+ <([^>+]+)>", ins)
        if m and m.group(2) != f:
            todo.append(m.group(2))
print(f"check_calls: {len(seen)} functions reachable from {ROOT.split('(')[0]}, "
      f"{len(bad)} indirect calls")
for b in bad:
    print("  " + b)
sys.exit(1 if bad else 0)
