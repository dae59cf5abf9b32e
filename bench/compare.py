"""Alternating timing of nhtrack and the SciPy peer on the five scenarios (see bench/compare)."""
import json
import os
import statistics
import subprocess
import sys

ROUNDS = int(sys.argv[1]) if len(sys.argv) > 1 else 5
SOLVE = os.environ.get("NHTRACK_SOLVE_TIME", "build/bench/nhtrack_solve_time")
PEER = ["/usr/bin/python3", "bench/peer/closed_loop.py"]
SCENARIOS = ["line", "garage", "parallel", "circle", "regulation"]
TOLS = [1e-8, 1e-10]
REF_TOL = 1e-12  # reference solution for the accuracy columns (nhtrack dopri5 at 1e-12)


def nhtrack(name, tol, repeat):
    out = subprocess.run([SOLVE, f"scenarios/{name}.yaml", str(tol), str(tol), str(repeat)],
                         check=True, capture_output=True, text=True).stdout
    return json.loads(out)


def peer(name, tol, repeat):
    out = subprocess.run(PEER + ["--scenario", name, "--rtol", str(tol), "--atol", str(tol),
                                 "--repeat", str(repeat)], check=True, capture_output=True, text=True).stdout
    return json.loads(out)


def err(a, b):
    return max(abs(x - y) for x, y in zip(a, b))


print(f"# nhtrack (dopri5) vs SciPy solve_ivp (DOP853), {ROUNDS} alternating rounds, median of rounds\n")
for name in SCENARIOS:
    ref = nhtrack(name, REF_TOL, 1)["final_state"]
    print(f"## {name}\n")
    print("| rtol = atol | nhtrack solve [ms] | SciPy solve [ms] | ratio | nhtrack rhs evals | SciPy rhs evals | "
          "max abs diff of final states | nhtrack error vs ref | SciPy error vs ref |")
    print("|---|---|---|---|---|---|---|---|---|")
    for tol in TOLS:
        tn, tp = [], []
        for _ in range(ROUNDS):
            a = nhtrack(name, tol, 3)
            b = peer(name, tol, 1)
            tn.append(a["solve_wall_time_s"])
            tp.append(b["solve_wall_time_s"])
        mn, mp = statistics.median(tn), statistics.median(tp)
        print(f"| {tol:g} | {mn * 1e3:.3f} | {mp * 1e3:.2f} | {mp / mn:.1f} | {a['rhs_evals']} | {b['nfev']} | "
              f"{err(a['final_state'], b['final_state']):.2e} | {err(a['final_state'], ref):.2e} | "
              f"{err(b['final_state'], ref):.2e} |")
    print()
print("The reference solution is nhtrack's dopri5 at rtol = atol = 1e-12. The nhtrack time is\n"
      "simulate() without a trace. It includes the summary statistics on the 10 ms output grid,\n"
      "which the peer does not compute.")
