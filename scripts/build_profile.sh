#!/usr/bin/env bash
# Profiles the README's first command, `bash scripts/setup.sh --cli && build/nhtrack run parallel`,
# from a clean copy of each given git revision (git archive, so nothing cached and no build dir),
# without ccache: every compile and link runs through this script as the CMake launcher, which
# records its CPU time (user + sys, robust to the load of a shared machine) and its wall time.
# Prints the Markdown of docs/build.md's profile: per stage (configure and
# build-tool overhead, compile CPU total, link, the estimated quiet 2-core wall time, the first
# run), the translation units by compile CPU time, and the headers by estimated cost.
#   usage: bash scripts/build_profile.sh REV [REV...]     e.g. bash scripts/build_profile.sh 1bca427 HEAD
#   NHTRACK_PROFILE_KEEP=DIR keeps the copies and logs in DIR (default: a temporary directory);
#   with NHTRACK_PROFILE_REUSE=1, a revision already profiled in DIR is not built again (only
#   the tables are made again, with the header probes).
# The quiet wall time is estimated as: (setup.sh CPU - compile and link CPU, counted as serial)
# + the makespan of the compile and link jobs list-scheduled on 2 workers in the order they
# started, with the build tool's dependencies (Makefiles: a target's objects wait for the targets
# it links; Ninja: only its link waits) + the first run's CPU time.
set -euo pipefail

# launcher mode: scripts/build_profile.sh --launch COMPILER ARGS... (set by the profiled build)
if [ "${1:-}" = "--launch" ]; then
  shift
  out=?
  prev=
  for a in "$@"; do
    [ "$prev" = "-o" ] && out=$a
    prev=$a
  done
  kind=link
  for a in "$@"; do [ "$a" = "-c" ] && kind=compile; done
  t=$(mktemp)
  start=$(date +%s.%N)
  rc=0
  /usr/bin/time -f '%U %S %e' -o "$t" "$@" || rc=$?
  read -r u s e < "$t"
  rm -f "$t"
  # one JSON line per job; the command line is kept for the header probes
  /usr/bin/python3 -c 'import json,sys,os; print(json.dumps({"kind":sys.argv[1],"out":sys.argv[2],"dir":os.getcwd(),"cpu_s":float(sys.argv[3])+float(sys.argv[4]),"wall_s":float(sys.argv[5]),"start":float(sys.argv[6]),"argv":sys.argv[7:]}))' \
    "$kind" "$out" "$u" "$s" "$e" "$start" "$@" >> "$NHTRACK_PROFILE_LOG"
  exit $rc
fi

cd "$(dirname "$0")/.."
[ $# -ge 1 ] || { echo "usage: bash scripts/build_profile.sh REV [REV...]" >&2; exit 2; }
root=${NHTRACK_PROFILE_KEEP:-$(mktemp -d)}
mkdir -p "$root"
[ -n "${NHTRACK_PROFILE_KEEP:-}" ] || trap 'rm -rf "$root"' EXIT
self="$root/build_profile.sh"
cp "$0" "$self"
chmod +x "$self"
unset CMAKE_CXX_COMPILER_LAUNCHER CMAKE_C_COMPILER_LAUNCHER CMAKE_GENERATOR CCACHE_DISABLE

for rev in "$@"; do
  sha=$(git rev-parse --short "$rev")
  src="$root/$sha"
  if [ -n "${NHTRACK_PROFILE_REUSE:-}" ] && [ -f "$root/$sha.deps" ]; then
    echo "build_profile: $rev ($sha): reusing $root/$sha.*" >&2
    continue
  fi
  rm -rf "$src"
  mkdir -p "$src"
  git archive "$sha" | tar -x -C "$src"
  log="$root/$sha.jobs.jsonl"
  : > "$log"
  echo "build_profile: $rev ($sha): setup.sh --cli in $src" >&2
  cut -d' ' -f1-3 /proc/loadavg > "$root/$sha.load_before"
  # the README's command, timed as a whole (its children included)
  (cd "$src" && NHTRACK_PROFILE_LOG="$log" /usr/bin/time -f '%U %S %e' -o "$root/$sha.setup.time" \
    bash scripts/setup.sh --cli -DCMAKE_CXX_COMPILER_LAUNCHER="$self;--launch" \
    -DCMAKE_CXX_LINKER_LAUNCHER="$self;--launch" > "$root/$sha.setup.log" 2>&1) \
    || { tail -40 "$root/$sha.setup.log" >&2; exit 1; }
  (cd "$src" && mkdir -p run && cd run && /usr/bin/time -f '%U %S %e' -o "$root/$sha.run.time" \
    ../build/nhtrack run parallel > "$root/$sha.run.log" 2>&1) || true
  # configure alone, in a second fresh build dir with the same generator (seconds)
  gen=$(sed -n 's/^CMAKE_GENERATOR:INTERNAL=//p' "$src/build/CMakeCache.txt")
  (cd "$src" && /usr/bin/time -f '%U %S %e' -o "$root/$sha.configure.time" \
    cmake -S . -B build-configure -G "$gen" -DCMAKE_BUILD_TYPE=Release > /dev/null 2>&1)
  cut -d' ' -f1-3 /proc/loadavg > "$root/$sha.load_after"
  # which headers each compiled translation unit read
  if [ -f "$src/build/build.ninja" ]; then
    ninja -C "$src/build" -t deps > "$root/$sha.deps"
  else
    find "$src/build" -name '*.o.d' -exec cat {} + > "$root/$sha.deps"
  fi
done

/usr/bin/python3 - "$root" "$@" <<'PY'
import json, os, re, subprocess, sys, tempfile, time
root, revs = sys.argv[1], sys.argv[2:]

def rd(p):
    return open(p).read().split()

def target_of(job):
    m = re.search(r"CMakeFiles/([^/]+)\.dir/", job["out"])
    return m.group(1) if m else os.path.basename(job["out"])

def makespan(jobs, gen, workers=2):
    # list scheduling in start order on `workers` workers; Makefiles build one target after the
    # other (a target's objects wait for the previous target), Ninja lets the objects of all
    # targets run together; a link waits for everything started before it
    free = [0.0] * workers
    end = barrier = 0.0
    last = None
    for j in sorted(jobs, key=lambda j: j["start"]):
        key = target_of(j) if j["kind"] == "compile" else "link:" + j["out"]
        if j["kind"] == "link" or (gen != "Ninja" and last is not None and key != last):
            barrier = end
        last = key
        free.sort()
        s = max(free[0], barrier)
        free[0] = s + j["cpu_s"]
        end = max(end, free[0])
    return end

rows = {}
for rev in revs:
    sha = subprocess.run(["git", "rev-parse", "--short", rev], capture_output=True, text=True).stdout.strip()
    jobs = [json.loads(l) for l in open(f"{root}/{sha}.jobs.jsonl") if l.strip()]
    jobs = [j for j in jobs if "CMakeScratch" not in j["dir"] and "CMakeTmp" not in j["dir"]]
    su, ss, sw = map(float, rd(f"{root}/{sha}.setup.time"))
    ru, rs, rw = map(float, rd(f"{root}/{sha}.run.time"))
    cu, cs, cw = map(float, rd(f"{root}/{sha}.configure.time"))
    src = f"{root}/{sha}"
    gen = open(f"{src}/build/CMakeCache.txt").read().split("CMAKE_GENERATOR:INTERNAL=")[1].split("\n")[0]
    comp = [j for j in jobs if j["kind"] == "compile"]
    link = [j for j in jobs if j["kind"] == "link"]
    comp_cpu = sum(j["cpu_s"] for j in comp)
    link_cpu = sum(j["cpu_s"] for j in link)
    overhead = su + ss - comp_cpu - link_cpu
    span = makespan(jobs, gen)
    rows[rev] = dict(sha=sha, gen=gen, configure=cu + cs, overhead=overhead, comp_cpu=comp_cpu,
                     n=len(comp), link=link_cpu, span=span, run=ru + rs, setup_wall=sw, run_wall=rw,
                     quiet=overhead + span + ru + rs, comp=comp, link_jobs=link, src=src,
                     load=(open(f"{root}/{sha}.load_before").read().strip(), open(f"{root}/{sha}.load_after").read().strip()))

print(f"Measured {time.strftime('%Y-%m-%dT%H:%M:%SZ', time.gmtime())} on {os.cpu_count()} cores, g++ "
      + subprocess.run(["g++", "-dumpfullversion"], capture_output=True, text=True).stdout.strip()
      + "; CPU times are user + sys (load average before / after each profile: "
      + "; ".join(f"`{r['sha']}` {r['load'][0]} / {r['load'][1]}" for r in rows.values()) + ").\n")
print("| stage | " + " | ".join(f"`{r['sha']}` ({rev})" for rev, r in rows.items()) + " |")
print("|---|" + "---|" * len(rows))
def line(label, key, fmt="{:.1f} s"):
    print(f"| {label} | " + " | ".join(fmt.format(r[key]) if not callable(key) else key(r) for r in rows.values()) + " |")
line("generator", lambda r: r["gen"])
line("configure alone (CPU)", "configure")
line("setup.sh CPU outside compile and link (configure, package check, build tool)", "overhead")
line("translation units compiled", lambda r: str(r["n"]))
line("compile CPU, total", "comp_cpu")
line("link CPU", "link")
line("compile + link on 2 workers (estimated makespan)", "span")
line("first run `nhtrack run parallel` (CPU)", "run")
line("**estimated quiet 2-core wall time, setup.sh --cli + first run**", lambda r: f"**{r['quiet']:.1f} s**")
line("**measured wall time, setup.sh --cli + first run**", lambda r: f"**{r['setup_wall'] + r['run_wall']:.1f} s**")
print()

for rev, r in rows.items():
    print(f"Translation units of `{r['sha']}` ({rev}) by compile CPU time, slowest first (link: "
          + ", ".join(f"{os.path.basename(j['out'])} {j['cpu_s']:.1f} s" for j in r["link_jobs"]) + "):\n")
    print("| translation unit | target | CPU [s] |\n|---|---|---|")
    for j in sorted(r["comp"], key=lambda j: -j["cpu_s"]):
        tu = re.sub(r"^.*CMakeFiles/[^/]+\.dir/", "", j["out"])
        tu = re.sub(r"\.o$", "", tu)
        print(f"| {tu} | {target_of(j)} | {j['cpu_s']:.1f} |")
    print()

# header probes: one TU that includes only the header, compiled with the library's command line
# (its optimisation level, C++20, the same include dirs); cost = its CPU time minus an empty TU's, times the number
# of the build's TUs that read the header (nested headers are counted in both, so the costs
# overlap: e.g. GiNaC's includes <iostream>, and the project's headers include Eigen)
probes = [
    ("Eigen/Core", "Eigen/Core"), ("Eigen/Dense (LU, Cholesky, ...)", "Eigen/Dense"),
    ("Boost odeint", "boost/numeric/odeint.hpp"), ("yaml-cpp", "yaml-cpp/yaml.h"),
    ("nlohmann json", "nlohmann/json.hpp"), ("CLI11", "CLI/CLI.hpp"), ("GiNaC", "ginac/ginac.h"),
    ("muparser", "muParser.h"), ("OMPL Reeds-Shepp", "ompl/base/spaces/ReedsSheppStateSpace.h"),
    ("Cairo", "cairo.h"), ("MuJoCo", "mujoco/mujoco.h"), ("<iostream>", "iostream"),
    ("<filesystem>", "filesystem"),
    ("nhtrack/sim/scenario.hpp (project)", "nhtrack/sim/scenario.hpp"),
    ("nhtrack/sim/simulator.hpp (project)", "nhtrack/sim/simulator.hpp"),
]
for rev, r in list(rows.items())[:1]:  # the first revision's (the "before"), cached in the directory
    cache = f"{root}/{r['sha']}.headers.json"
    if os.path.exists(cache):
        empty, out = json.load(open(cache))
    else:
        deps = open(f"{root}/{r['sha']}.deps").read()
        # split per output: Makefile depfiles start "OBJ: \", ninja -t deps "OBJ: #deps ..."
        per_obj = re.split(r"\n(?=\S[^\n]*\.(?:o|gch):)", deps)
        # a library and a command compile command to probe with
        lib = next(j for j in r["comp"] if "/nhtrack.dir/" in j["out"])
        cli = next((j for j in r["comp"] if "/nhtrack_cli.dir/" in j["out"]), lib)
        def probe(header, base):
            argv = list(base["argv"])
            i = argv.index("-o"); del argv[i:i + 2]
            keep = []
            for k, a in enumerate(argv):
                if a in ("-c", "-MD", "-MMD", "-MF", "-MT") or (k > 0 and argv[k - 1] in ("-MF", "-MT")):
                    continue
                if a.endswith((".cpp", ".cc")):
                    continue
                keep.append(a)
            with tempfile.TemporaryDirectory() as d:
                f = os.path.join(d, "probe.cpp")
                open(f, "w").write(f"#include <{header}>\n" if header else "\n")
                t = os.path.join(d, "t")
                subprocess.run(["/usr/bin/time", "-f", "%U %S", "-o", t] + keep + ["-c", f, "-o", os.path.join(d, "p.o")],
                               cwd=base["dir"], check=True, capture_output=True)
                u, s = map(float, open(t).read().split())
                return u + s
        empty = probe("", lib)
        out = []
        for label, h in probes:
            n = sum(1 for o in per_obj if re.search(re.escape("/" + h) + r"(\s|$)", o))
            base = cli if h.startswith(("CLI/", "cairo")) else lib
            try:
                c = max(0.0, probe(h, base) - empty)
            except subprocess.CalledProcessError:
                c = float("nan")
            out.append((c * n, label, c, n))
        json.dump([empty, out], open(cache, "w"))
    print(f"Headers of `{r['sha']}` ({rev}): the CPU time of a translation unit that includes only the "
          f"header (compiled once, with the library's command line, or the command's for CLI11 and Cairo), "
          f"above an empty one's ({empty:.2f} s), and the number of the build's {r['n']} translation "
          "units that read it (from the compiler's dependency files). Nested headers count in both "
          "rows (the project's headers include Eigen and the standard library):\n")
    print("| header | alone [s] | TUs reading it | ≈ total [s] |\n|---|---|---|---|")
    for tot, label, c, n in sorted(out, key=lambda x: -(x[0] if x[0] == x[0] else 0)):
        print(f"| {label} | {c:.2f} | {n} | {tot:.1f} |")
    print()
PY
