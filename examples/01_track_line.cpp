// 01: the paper's Case 1 in code: adaptive computed torque on the straight line, with the
// paper's disturbance and zero initial estimates. Ends with a check of the final error.
#include <cmath>
#include <cstdio>

#include "nhtrack/sim/simulator.hpp"

int main() {
  using namespace nhtrack;
  Scenario sc;  // defaults: M = 10 kg, I = 5 kg m^2, eps = 1/3, gamma = 0.5, paper disturbance
  sc.name = "line";
  sc.reference.kind = ReferenceKind::kLine;
  sc.reference.line = {0.0, 0.0, kPi / 4, 10.0};  // x_r = y_r = 10 t / sqrt 2
  sc.initial_state = {2.0, 0.0, kPi, 0.0, 0.0};
  sc.velocity_controller.paper.k0_per_s = 4.0;
  sc.velocity_controller.paper.k1_per_s = 4.0;
  sc.torque_controller.kp = Vec2(10.0, 8.0).asDiagonal();
  sc.duration_s = 30.0;

  const SimResult r = simulate(sc);
  const Summary& s = r.summary;
  std::printf("status %s, final error x_e = %.3g m, y_e = %.3g m, theta_e = %.3g rad\n",
              to_string(s.status), s.final_error.x_e, s.final_error.y_e, s.final_error.theta_e);
  std::printf("M_hat = %.3f kg, I_hat = %.3f kg m^2 after %.0f s\n", s.final_theta_hat(0),
              s.final_theta_hat(1), s.t_end);
  const bool ok = s.status == Status::kOk && std::abs(s.final_error.x_e) < 0.05 &&
                  std::abs(s.final_error.y_e) < 0.05 && std::abs(s.final_error.theta_e) < 0.05;
  std::printf("%s\n", ok ? "check passed: the robot is on the line" : "check FAILED");
  return ok ? 0 : 1;
}
