// 03: the controller without the simulator, as on a robot: a 100 Hz loop that reads a
// measurement, calls nhtrack::Controller::update (the object the simulator runs: velocity law,
// torque law, the estimates advanced exactly over the measured period, limits), and holds the
// wheel torques for one period. The "robot" here is the ideal model (6), (7a) with an 18 kg
// chassis the controller does not know, stepped by RK4 at 1 ms; the loop's period jitters by
// +-20 % (seeded), as a loop on a busy computer does. The loop measures the pose and velocity
// as a robot does: nhtrack::Odometry from the wheels' 32-bit encoder counters (16384 counts
// per revolution, starting near INT32_MAX so that they wrap), over the measured period.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <random>

#include "nhtrack/control/odometry.hpp"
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
  // the wheels' angles [rad] and what their encoders' 32-bit counters read
  const double r = robot.wheel_radius_m, R = robot.half_track_m;
  const std::int64_t cpr = 16384, start = 2147483647 - 100000;
  double phi_right = 0.0, phi_left = 0.0;
  auto counter = [&](double phi) {  // a 32-bit register: wraps from INT32_MAX to INT32_MIN
    const auto n = start + static_cast<std::int64_t>(std::floor(phi / (2 * kPi) * static_cast<double>(cpr)));
    return static_cast<std::int64_t>(static_cast<std::int32_t>(static_cast<std::uint32_t>(n)));
  };
  OdometryParams op;  // the controller's assumed geometry (here the true one)
  op.wheel_radius_right_m = op.wheel_radius_left_m = sc.robot.wheel_radius_m;
  op.half_track_m = sc.robot.half_track_m;
  op.counts_per_rev = cpr;
  Odometry odo(op);
  odo.reset(q, counter(phi_right), counter(phi_left));
  OdometryStep step;
  step.pose = q;  // the first measurement: the known initial pose, at rest
  double t_last = 0.0;

  std::mt19937_64 gen(7);
  std::uniform_real_distribution<double> jitter(0.8, 1.2);
  ControllerOutput out;
  double t = 0.0;
  long updates = 0;
  while (t < 60.0) {
    // read the counters, integrate the odometry over the measured period, update, write the
    // torques
    if (t > 0.0 && odo.update(counter(phi_right), counter(phi_left), t - t_last, step) != Status::kOk) {
      std::printf("bad period at t = %g s\n", t);
      return 1;
    }
    t_last = t;
    if (ctl.update({t, step.pose, step.velocity}, out) != Status::kOk) {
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
      // the wheel angles with the same stages: phi_R' = (v + R w) / r, phi_L' = (v - R w) / r
      const Velocity s1 = x2, s2{x2.v + 0.5 * h * a1(0), x2.w + 0.5 * h * a1(1)},
                     s3{x2.v + 0.5 * h * a2(0), x2.w + 0.5 * h * a2(1)},
                     s4{x2.v + h * a3(0), x2.w + h * a3(1)};
      const double v_mean = (s1.v + 2 * s2.v + 2 * s3.v + s4.v) / 6;
      const double w_mean = (s1.w + 2 * s2.w + 2 * s3.w + s4.w) / 6;
      phi_right += h * (v_mean + R * w_mean) / r;
      phi_left += h * (v_mean - R * w_mean) / r;
      x2 = {x2.v + h / 6 * (a1(0) + 2 * a2(0) + 2 * a3(0) + a4(0)),
            x2.w + h / 6 * (a1(1) + 2 * a2(1) + 2 * a3(1) + a4(1))};
    }
    t += period;
  }
  const TrackingError e = out.believed_error;
  // the odometry at the end of the last period against the truth: the counts' quantisation
  odo.update(counter(phi_right), counter(phi_left), t - t_last, step);
  const double odo_error = std::hypot(step.pose.x - q.x, step.pose.y - q.y);
  std::printf("odometry from counts against the true pose: %.3g m, %.3g rad\n", odo_error,
              step.pose.theta - q.theta);
  const ControllerState& s = ctl.state();
  std::printf("after %ld updates (%.1f s, jittered 100 Hz): x_e = %.3g m, y_e = %.3g m, theta_e = %.3g rad\n",
              updates, t, e.x_e, e.y_e, wrap_angle(e.theta_e));
  std::printf("estimates: M_hat = %.3g kg, I_hat = %.3g kg m^2 (true 18, 0.9)\n", s.theta_hat(0),
              s.theta_hat(1));
  const bool ok = std::hypot(e.x_e, e.y_e) < 0.05 && std::abs(wrap_angle(e.theta_e)) < 0.05 &&
                  odo_error < 0.01;
  std::printf("%s\n", ok ? "check passed" : "check FAILED");
  return ok ? 0 : 1;
}
