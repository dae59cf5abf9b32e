#!/usr/bin/python3
"""Code and RAM of a firmware by part, from its link map (mcu/build.sh writes it):
   mcu/size_report.py FIRMWARE.map
The parts: the controller's update (controller, laws, torque law, robot model), the robot
side's odometry and pose filter (their RAM, the filter's ring, is the board loop's), its parameter
checks and messages, the wire format and the board's loop, libstdc++'s number formatting
(std::to_chars, for the checks' messages), the maths library, the compiler's run time (soft
double, 64-bit division), and the rest of the C library. mcu/build.sh compiles each of the
first four parts as one unity translation unit, PART.o: update, odometry, checks, board."""
import collections
import re
import sys

PARTS = [
    ("controller update", r"/update\.o$"),
    ("odometry and pose filter", r"/odometry\.o$"),
    ("parameter checks and messages", r"/checks\.o$"),
    ("wire format and board loop", r"/board\.o$"),
    ("libstdc++ (to_chars, strings)", r"libstdc\+\+"),
    ("libm", r"libm\.a"),
    ("libgcc (soft double, division)", r"libgcc\.a"),
    ("libc", r"lib(c|g)(_nano)?\.a"),
]


def part_of(obj):
    for name, pattern in PARTS:
        if re.search(pattern, obj):
            return name
    return "other"


def main():
    text = open(sys.argv[1]).read()
    # the memory map section: input sections as " .text.x  0xADDR  0xSIZE  OBJECT", the name
    # and the numbers on one line or (long names) on the next
    body = text[text.index("Linker script and memory map"):]
    code = collections.Counter()
    ram = collections.Counter()
    for m in re.finditer(r"^ (\.(?:text|rodata|data|bss)[^\s]*)\s*\n?\s+0x([0-9a-f]+)\s+0x([0-9a-f]+)\s+(\S+)",
                         body, re.M):
        section, size, obj = m.group(1), int(m.group(3), 16), m.group(4)
        if size == 0:
            continue
        kind = "ram" if section.startswith((".data", ".bss")) else "code"
        (ram if kind == "ram" else code)[part_of(obj)] += size
        if section.startswith(".data"):
            code[part_of(obj)] += size  # its initial values are in flash too
    print(f"{'part':34s} {'code [bytes]':>12s} {'RAM [bytes]':>12s}")
    for name in [p for p, _ in PARTS] + ["other"]:
        if code[name] or ram[name]:
            print(f"{name:34s} {code[name]:12d} {ram[name]:12d}")
    print(f"{'total':34s} {sum(code.values()):12d} {sum(ram.values()):12d}")


main()
