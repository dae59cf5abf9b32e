// 03: the controller without the simulator, as on a robot: a 100 Hz loop that reads a
// measurement, calls nhtrack::Controller::update (the object the simulator runs: velocity law,
// torque law, the estimates advanced exactly over the measured period, limits), and holds the
// wheel torques for one period. The "robot" here is the ideal model (6), (7a) with an 18 kg
// chassis the controller does not know, stepped by RK4 at 1 ms; the loop's period jitters by
// +-20 % (seeded), as a loop on a busy computer does.
#include <cmath>
#include <cstdio>
#include <random>

#include "nhtrack/controller.hpp"
#include "nhtrack/io/scenario_io.hpp"
#include "nhtrack/model/robot.hpp"

int main() {
  using namespace nhtrack;
  // the controller's parameters: the built-in circle at 100 Hz, with the paper's estimates at 0
  const Override sets[] = {parse_override("control.rate_hz=100"),
                           parse_override("control.estimator_update=exact_hold"),
                           parse_override("disturbance.enabled=false"),
                           parse_override("actuator_limits.wheel_torque_n_m=20")};
  const Scenario sc = load_scenario("circle", sets);
  Controller ctl(sc);  // InvalidInput naming the field if the scenario is bad

  // the robot (its truth is not the controller's business)
  RobotParams robot = sc.robot;
  robot.mass_kg = 18.0;
  robot.yaw_inertia_kg_m2 = 0.9;
  Pose q{sc.initial_state.x_m, sc.initial_state.y_m, sc.initial_state.theta_rad};
  Velocity x2{0.0, 0.0};
  auto rate = [&](const Pose& p, const Velocity& v, const Vec2& tau_bar, Pose& dq, Vec2& a) {
    dq = pose_rate(p, v);
    a = velocity_rate(robot, v, tau_bar, Vec2::Zero());
  };

  std::mt19937_64 gen(7);
  std::uniform_real_distribution<double> jitter(0.8, 1.2);
  ControllerOutput out;
  double t = 0.0;
  long updates = 0;
  while (t < 60.0) {
    // read the sensors (here the truth), update, write the torques
    if (ctl.update({t, q, x2}, out) != Status::kOk) {
      std::printf("bad measurement at t = %g s\n", t);
      return 1;
    }
    ++updates;
    const Vec2 tau_bar = generalized_from_wheel_torques(robot, out.wheels);
    // the robot moves over the (jittered) period with the command held
    const double period = 0.01 * jitter(gen);
    const int n = static_cast<int>(std::ceil(period / 1e-3));
    const double h = period / n;
    for (int i = 0; i < n; ++i) {
      Pose d1, d2, d3, d4;
      Vec2 a1, a2, a3, a4;
      rate(q, x2, tau_bar, d1, a1);
      rate({q.x + 0.5 * h * d1.x, q.y + 0.5 * h * d1.y, q.theta + 0.5 * h * d1.theta},
           {x2.v + 0.5 * h * a1(0), x2.w + 0.5 * h * a1(1)}, tau_bar, d2, a2);
      rate({q.x + 0.5 * h * d2.x, q.y + 0.5 * h * d2.y, q.theta + 0.5 * h * d2.theta},
           {x2.v + 0.5 * h * a2(0), x2.w + 0.5 * h * a2(1)}, tau_bar, d3, a3);
      rate({q.x + h * d3.x, q.y + h * d3.y, q.theta + h * d3.theta},
           {x2.v + h * a3(0), x2.w + h * a3(1)}, tau_bar, d4, a4);
      q = {q.x + h / 6 * (d1.x + 2 * d2.x + 2 * d3.x + d4.x),
           q.y + h / 6 * (d1.y + 2 * d2.y + 2 * d3.y + d4.y),
           q.theta + h / 6 * (d1.theta + 2 * d2.theta + 2 * d3.theta + d4.theta)};
      x2 = {x2.v + h / 6 * (a1(0) + 2 * a2(0) + 2 * a3(0) + a4(0)),
            x2.w + h / 6 * (a1(1) + 2 * a2(1) + 2 * a3(1) + a4(1))};
    }
    t += period;
  }
  const TrackingError e = out.believed_error;
  const ControllerState& s = ctl.state();
  std::printf("after %ld updates (%.1f s, jittered 100 Hz): x_e = %.3g m, y_e = %.3g m, theta_e = %.3g rad\n",
              updates, t, e.x_e, e.y_e, wrap_angle(e.theta_e));
  std::printf("estimates: M_hat = %.3g kg, I_hat = %.3g kg m^2 (true 18, 0.9)\n", s.theta_hat(0),
              s.theta_hat(1));
  const bool ok = std::hypot(e.x_e, e.y_e) < 0.05 && std::abs(wrap_angle(e.theta_e)) < 0.05;
  std::printf("%s\n", ok ? "check passed" : "check FAILED");
  return ok ? 0 : 1;
}
