// Work-precision and duration-scaling tables for docs/performance.md (Markdown on stdout).
// Time is the median of 7 solves (simulate() without a trace); the error is the largest
// absolute difference of the final state from dopri5 at rtol = atol = 1e-12.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "nhtrack/io/scenario_io.hpp"
#include "nhtrack/sim/simulator.hpp"

using namespace nhtrack;

namespace {
Scenario builtin(const std::string& name) {
  return load_scenario_file(std::string(NHTRACK_SOURCE_DIR) + "/scenarios/" + name + ".yaml");
}
struct Timed {
  Summary s;
  double median_s;
};
Timed solve(const Scenario& sc, int reps = 7) {
  std::vector<double> t;
  Summary s;
  for (int i = 0; i < reps; ++i) {
    s = simulate(sc, {false}).summary;
    t.push_back(s.wall_time_s);
  }
  std::sort(t.begin(), t.end());
  return {s, t[t.size() / 2]};
}
double gap(const State& a, const State& b) {
  double g = 0;
  for (std::size_t i = 0; i < a.size(); ++i) g = std::max(g, std::abs(a[i] - b[i]));
  return g;
}
}  // namespace

int main() {
  for (const char* name : {"parallel", "garage"}) {
    Scenario sc = builtin(name);
    Scenario ref = sc;
    ref.integrator.rtol = ref.integrator.atol = 1e-12;
    const State truth = simulate(ref, {false}).summary.final_state;
    std::printf("### %s (%g s)\n\n| integrator | setting | steps | rhs evals | median time [ms] | "
                "final-state error |\n|---|---|---|---|---|---|\n",
                name, sc.duration_s);
    for (double tol : {1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11}) {
      Scenario x = sc;
      x.integrator.rtol = x.integrator.atol = tol;
      const Timed r = solve(x);
      std::printf("| dopri5 | rtol = atol = %g%s | %ld | %ld | %.3f | %.1e |\n", tol,
                  tol == 1e-8 ? " (default)" : "", r.s.integrator.steps, r.s.integrator.rhs_evals,
                  r.median_s * 1e3, gap(r.s.final_state, truth));
    }
    for (double h : {1e-2, 5e-3, 2e-3, 1e-3, 5e-4}) {
      Scenario x = sc;
      x.integrator.kind = IntegratorKind::kRk4;
      x.integrator.step_s = h;
      const Timed r = solve(x, 3);
      std::printf("| rk4 | step = %g s | %ld | %ld | %.3f | %.1e |\n", h, r.s.integrator.steps,
                  r.s.integrator.rhs_evals, r.median_s * 1e3, gap(r.s.final_state, truth));
    }
    std::printf("\n");
  }
  std::printf("### Cost against simulated duration (regulation, dopri5 at the default tolerance)\n\n"
              "| duration [s] | steps | rhs evals | median time [ms] | time per simulated second [ms] |\n"
              "|---|---|---|---|---|\n");
  for (double d : {10.0, 30.0, 100.0, 300.0, 1000.0}) {
    Scenario x = builtin("regulation");
    x.duration_s = d;
    const Timed r = solve(x, 5);
    std::printf("| %g | %ld | %ld | %.2f | %.3f |\n", d, r.s.integrator.steps,
                r.s.integrator.rhs_evals, r.median_s * 1e3, r.median_s * 1e3 / d);
  }
  return 0;
}
