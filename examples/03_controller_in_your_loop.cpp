// 03: the controllers without the simulator, as on a robot: a 1 kHz loop that samples the
// state, computes the wheel torques, holds them for one period, and integrates the estimates.
// The "robot" here is the ideal model stepped with explicit Euler at 0.1 ms.
#include <cmath>
#include <cstdio>

#include "nhtrack/control/adaptive_torque.hpp"
#include "nhtrack/control/velocity_controller.hpp"
#include "nhtrack/disturbance/disturbance.hpp"
#include "nhtrack/model/robot.hpp"

int main() {
  using namespace nhtrack;
  const RobotParams robot;  // the plant's true M, I (unknown to the controller)
  const Reference ref = Reference::circle({0, 0, 5, 1, true, 0});
  const PaperVelocityController vel({4.0, 4.0, 1.0 / 3.0, 0.5, 0.0});
  AdaptiveTorqueParams tp;
  tp.kp = Vec2(10.0, 8.0).asDiagonal();
  const AdaptiveTorqueController torque(tp);
  const Disturbance dist{DisturbanceParams{}};

  Pose q{0, 0, 0};
  Velocity x2{0, 0};
  Vec4 theta_hat = Vec4::Zero();  // controller state, owned by the caller
  Vec4 tau_m_hat = Vec4::Zero();  // q entries used (the paper's 3)
  const double dt = 1e-3, sub = 1e-4;
  VelocityCommand cmd;
  TorqueOutput out;
  double t = 0;
  for (int k = 0; k < 30000; ++k, t = k * dt) {
    // sample, compute, hold
    vel.compute(t, q, x2, ref.sample(t), cmd);
    torque.compute(x2, cmd, theta_hat, tau_m_hat, out);
    const WheelTorques wheels = wheel_torques_from_generalized(robot, out.tau_bar);
    const Vec2 tau_bar = generalized_from_wheel_torques(robot, wheels);
    theta_hat += dt * out.theta_hat_dot;
    tau_m_hat += dt * out.tau_m_hat_dot;
    for (int i = 0; i < 10; ++i) {
      const double ts = t + i * sub;
      const Pose dq = pose_rate(q, x2);
      const Vec2 a = velocity_rate(robot, x2, tau_bar, dist.tau_bar_d(ts));
      q = {q.x + sub * dq.x, q.y + sub * dq.y, q.theta + sub * dq.theta};
      x2 = {x2.v + sub * a(0), x2.w + sub * a(1)};
    }
  }
  const TrackingError e = tracking_error(q, ref.sample(t));
  std::printf("after %.0f s at 1 kHz: x_e = %.3g m, y_e = %.3g m, theta_e = %.3g rad\n", t, e.x_e,
              e.y_e, wrap_angle(e.theta_e));
  const bool ok = std::abs(e.x_e) < 0.1 && std::abs(e.y_e) < 0.3 && std::abs(e.theta_e) < 0.2;
  std::printf("%s\n", ok ? "check passed" : "check FAILED");
  return ok ? 0 : 1;
}
