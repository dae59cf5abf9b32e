// Uses nhtrack's controller alone, as on a robot: parameters in code (no scenario file), a
// reference streamed sample by sample (the circle x = 5 sin 0.2t, y = -5 cos 0.2t), and a
// robot simulated here (the reduced model with a 12 kg chassis, RK4 at 1 ms) at 100 Hz.
// Exit 0 when the robot is within 1 cm and 0.01 rad of the reference after 60 s.
#include <cmath>
#include <cstdio>

#include "nhtrack/controller.hpp"

int main() {
  using namespace nhtrack;
  AdaptiveTorqueParams tp;  // the paper's gains, estimates starting at 10 kg, 5 kg m^2
  tp.theta_hat0 = Vec4(10.0, 5.0, 0.0, 0.0);
  RobotParams geometry;  // r = 0.1 m, R = 0.25 m: all the controller knows of the robot
  ControllerParams p{PaperVelocityController({4.0, 4.0, 1.0 / 3.0, 0.5, 0.0}),
                     AdaptiveTorqueController(tp), geometry, 20.0, true, 0.0,
                     EstimatorUpdate::kExactHold, 100.0, 0.0};
  ControllerState s0;
  s0.theta_hat = tp.theta_hat0;
  Controller ctl(p, s0);
  const double m = 12.0, inertia = 4.0, r = 0.1, R = 0.25;
  double x[5] = {0.2, -5.3, 0.1, 0.0, 0.0};
  auto rate = [&](const double* s, double tr, double tl, double* d) {
    d[0] = s[3] * std::cos(s[2]);
    d[1] = s[3] * std::sin(s[2]);
    d[2] = s[4];
    d[3] = (tr + tl) / r / m;
    d[4] = R * (tr - tl) / r / inertia;
  };
  ControllerOutput out;
  for (int k = 0; k <= 6000; ++k) {
    const double t = 0.01 * k;
    ReferenceSample ref;
    ref.x = 5.0 * std::sin(0.2 * t);
    ref.y = -5.0 * std::cos(0.2 * t);
    ref.theta = 0.2 * t;
    ref.v = 1.0;
    ref.w = 0.2;
    if (ctl.update({t, {x[0], x[1], x[2]}, {x[3], x[4]}}, ref, out) != Status::kOk) return 1;
    for (int j = 0; j < 10; ++j) {
      double k1[5], k2[5], k3[5], k4[5], y[5];
      const double h = 1e-3;
      rate(x, out.wheels.right_n_m, out.wheels.left_n_m, k1);
      for (int i = 0; i < 5; ++i) y[i] = x[i] + 0.5 * h * k1[i];
      rate(y, out.wheels.right_n_m, out.wheels.left_n_m, k2);
      for (int i = 0; i < 5; ++i) y[i] = x[i] + 0.5 * h * k2[i];
      rate(y, out.wheels.right_n_m, out.wheels.left_n_m, k3);
      for (int i = 0; i < 5; ++i) y[i] = x[i] + h * k3[i];
      rate(y, out.wheels.right_n_m, out.wheels.left_n_m, k4);
      for (int i = 0; i < 5; ++i) x[i] += h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
    }
  }
  const TrackingError& e = out.believed_error;
  std::printf("controller alone, 60 s at 100 Hz: error (%.3g m, %.3g m, %.3g rad); M_hat %.3g kg\n",
              e.x_e, e.y_e, e.theta_e, ctl.state().theta_hat(0));
  return std::hypot(e.x_e, e.y_e) < 0.01 && std::abs(e.theta_e) < 0.01 ? 0 : 1;
}
