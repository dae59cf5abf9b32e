"""Seeded mutations of the built-in scenarios, expressions and samples for tests/property_test.sh.

usage: property_cases.py SOURCE_DIR OUT_DIR SEED FIRST N
Writes OUT_DIR/<i>/ for i in FIRST..FIRST+N-1: scenario.yaml (and samples.csv for a samples
case) and args (the nhtrack command line, one argument per line; @CASE@ stands for the case's
directory). Case i depends only on (SEED, i): the same seed gives the same cases on any machine.
"""
import os
import random
import re
import sys

HOSTILE = ["0", "-0", "-1", "1e-300", "1e-12", "-1e-12", "1e12", "-1e12", "1e300", "1e308",
           "nan", ".nan", "inf", ".inf", "-.inf", "18446744073709551616", "-9223372036854775809",
           "2147483648", "1e6", "1e9", "0x10", "1/0", "0/0", "pi*1e20", "1e-15", "3.5e7", "''",
           "[]", "{}", "~", "true", "\"\\0\"", "1e999"]
BYTES = ["\0", "\xff", "\t", ":", "[", "{", "&a ", "*a", "- ", "#", "\"", "'", "\\", ",", "\n",
         "é", "\r", "%", "!!binary ", "<<: *a"]
TYPES = ["line", "circle", "expression", "samples", "waypoints", "maneuver", "piecewise",
         "garage", "parallel_parking", "fixed_pose", "paper", "ideal", "mujoco", "arc", "hold"]
FUNCS = ["sin", "cos", "tan", "exp", "log", "sqrt", "abs", "atan", "tanh", "asin", "cosh"]
BASE_EXPR = ["2*sin(t/2)", "sin(t)", "t", "a*cos(k*t)", "0.1*t^2", "1/(t-1.1)", "tan(t)",
             "exp(t)", "sqrt(t)", "log(t+1)", "t*sin(t)", "cos(2024*t^2)"]
NUMBER = re.compile(r"(?<![A-Za-z_])-?\d+(\.\d+)?(e-?\d+)?")


def hostile_number(r):
    return r.choice(HOSTILE)


def mutate_text(r, text, numbers_only=False):
    """One mutation of a YAML or CSV text."""
    lines = text.split("\n")
    op = r.randrange(4 if numbers_only else 10)
    if op == 3:  # a number scaled: a plausible value, so that some cases run
        spans = [m.span() for m in NUMBER.finditer(text)]
        if spans:
            a, b = r.choice(spans)
            v = float(text[a:b]) * r.choice([0.1, 0.5, 0.9, 1.1, 2, 10, -1])
            return text[:a] + repr(v) + text[b:]
        return text
    if op in (0, 1, 2):  # a number replaced by a hostile one
        spans = [m.span() for m in NUMBER.finditer(text)]
        if spans:
            a, b = r.choice(spans)
            return text[:a] + hostile_number(r) + text[b:]
        return text
    i = r.randrange(len(lines))
    if op == 9:  # a line deleted
        del lines[i]
    elif op == 4:  # a line repeated
        lines.insert(i, lines[i])
    elif op == 5:  # two lines swapped
        j = r.randrange(len(lines))
        lines[i], lines[j] = lines[j], lines[i]
    elif op == 6:  # a byte or YAML token inserted
        s = lines[i]
        k = r.randrange(len(s) + 1)
        lines[i] = s[:k] + r.choice(BYTES) + s[k:]
    elif op == 7:  # a type name swapped for another
        spans = [m.span(1) for m in re.finditer(r"type: *([a-z_]+)", text)]
        if spans:
            a, b = r.choice(spans)
            return text[:a] + r.choice(TYPES) + text[b:]
        return text
    else:  # truncated
        return text[: r.randrange(len(text) + 1)]
    return "\n".join(lines)


def random_expression(r, depth):
    if depth == 0 or r.random() < 0.3:
        return r.choice(["t", "a", "k", r.choice(HOSTILE[:12]), str(r.uniform(-5, 5))])
    op = r.randrange(4)
    if op == 0:
        return "%s(%s)" % (r.choice(FUNCS), random_expression(r, depth - 1))
    if op == 1:
        return "(%s)%s(%s)" % (random_expression(r, depth - 1), r.choice("+-*/^"),
                               random_expression(r, depth - 1))
    if op == 2:  # deep nesting
        return "sin(" * (depth * 10) + "t" + ")" * (depth * 10)
    return r.choice(BASE_EXPR)


def expression_case(r, src):
    text = open(os.path.join(src, "scenarios", "figure_eight.yaml")).read()
    x = random_expression(r, r.randrange(1, 6)) if r.random() < 0.7 else r.choice(BASE_EXPR)
    y = random_expression(r, r.randrange(1, 6)) if r.random() < 0.5 else "sin(t)"
    text = text.replace("x: 2*sin(t/2)", "x: \"%s\"" % x).replace("y: sin(t)", "y: \"%s\"" % y)
    if r.random() < 0.3:
        text = text.replace("type: expression", "type: expression\n  parameters: {a: %s, k: %s}"
                            % (hostile_number(r), hostile_number(r)))
    if r.random() < 0.2:
        text = mutate_text(r, text)
    return text


def samples_case(r, src, case_dir):
    csv = open(os.path.join(src, "tests", "data", r.choice(
        ["figure_eight_20hz.csv", "figure_eight_xy_20hz.csv", "cusp_v.csv"]))).read()
    for _ in range(r.randrange(1, 4)):
        csv = mutate_text(r, csv)
    path = os.path.join(case_dir, "samples.csv")
    with open(path, "w", encoding="utf-8", errors="surrogateescape") as f:
        f.write(csv)
    text = open(os.path.join(src, "tests", "data", "figure_eight_samples.yaml")).read()
    text = text.replace("file: figure_eight_20hz.csv", "file: samples.csv")
    if r.random() < 0.2:
        text = mutate_text(r, text, numbers_only=True)
    return text


def main():
    src, out, seed, first, n = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4]), int(sys.argv[5])
    names = sorted(f for f in os.listdir(os.path.join(src, "scenarios")) if f.endswith(".yaml"))
    for i in range(first, first + n):
        r = random.Random(seed * 1000003 + i)
        case_dir = os.path.join(out, str(i))
        os.makedirs(case_dir, exist_ok=True)
        kind = r.choice(["scenario", "scenario", "expression", "samples", "set"])
        sets = []
        if kind == "expression":
            text = expression_case(r, src)
        elif kind == "samples":
            text = samples_case(r, src, case_dir)
        else:
            text = open(os.path.join(src, "scenarios", r.choice(names))).read()
            if kind == "scenario":
                for _ in range(r.randrange(1, 4)):
                    text = mutate_text(r, text)
            else:  # --set KEY=VALUE with a key of the file and a hostile or mutated value
                keys, section = [], ""
                for line in text.split("\n"):  # top-level keys and section.key pairs
                    m = re.match(r"^( *)(\w+):", line)
                    if m and not m.group(1):
                        section = m.group(2)
                        keys.append(section)
                    elif m and len(m.group(1)) == 2:
                        keys.append(section + "." + m.group(2))
                    for k in re.findall(r"[{,] *(\w+):", line):
                        keys.append((section + "." if m and m.group(1) else m.group(2) + "." if m else "") + k)
                for _ in range(r.randrange(1, 3)):
                    key = r.choice(keys)
                    value = hostile_number(r) if r.random() < 0.7 else mutate_text(r, "[1, 2, 3]")
                    sets += ["--set", key + "=" + value]
        with open(os.path.join(case_dir, "scenario.yaml"), "w", encoding="utf-8",
                  errors="surrogateescape") as f:
            f.write(text)
        command = r.choice(["reference", "run"] if sets else ["validate", "reference", "run"])
        args = [command, "@CASE@/scenario.yaml"]
        if command != "validate":
            args += ["--out", "@CASE@/out", "--no-figure"] + sets
            if command == "run":
                args += ["--no-replay"]
        with open(os.path.join(case_dir, "args"), "w") as f:
            f.write("\n".join(a.replace("\n", "\\n").replace("\0", "") for a in args) + "\n")
        with open(os.path.join(case_dir, "kind"), "w") as f:
            f.write(kind + "\n")


if __name__ == "__main__":
    main()
