// 02: the torque layer does not care which velocity controller feeds it (paper Sec. 3.2).
// Kanayama's law on the circle, loaded from a shipped scenario and switched by an override.
#include <cmath>
#include <cstdio>
#include <vector>

#include "nhtrack/io/scenario_io.hpp"
#include "nhtrack/sim/simulator.hpp"

int main() {
  using namespace nhtrack;
  const std::string dir = builtin_scenario_dir();
  if (dir.empty()) {
    std::printf("scenario directory not found; set NHTRACK_SCENARIO_DIR\n");
    return 1;
  }
  const std::vector<Override> ov = {{"velocity_controller", "{type: kanayama, kx_per_s: 2, "
                                                            "ky_per_m2: 4, ktheta_per_m: 3}"}};
  const Scenario sc = load_scenario_file(dir + "/circle.yaml", ov);
  const Summary s = simulate(sc, {false}).summary;
  std::printf("kanayama on the circle: final |x_e| = %.3g m, |y_e| = %.3g m, |theta_e| = %.3g rad\n",
              std::abs(s.final_error.x_e), std::abs(s.final_error.y_e),
              std::abs(s.final_error.theta_e));
  const bool ok = s.status == Status::kOk && std::abs(s.final_error.x_e) < 0.1 &&
                  std::abs(s.final_error.y_e) < 0.1 && std::abs(s.final_error.theta_e) < 0.1;
  std::printf("%s\n", ok ? "check passed" : "check FAILED");
  return ok ? 0 : 1;
}
