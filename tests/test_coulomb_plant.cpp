// The ideal plant's Coulomb wheel friction (src/sim/coulomb_plant.hpp), driven through
// SampledPlant with torques held: the events solver against closed forms written here from
// Newton's law (rest below breakaway, a straight start, a coast to a stop with viscous
// friction, a pivot about a stuck wheel and that wheel's breakaway), the time-stepping scheme
// converging to the events solver at first order in its step, and the key's YAML checks.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "nhtrack/io/scenario_io.hpp"
#include "nhtrack/sim/plant.hpp"
#include "nhtrack/sim/simulator.hpp"
#include "test_util.hpp"

using namespace nhtrack;

namespace {

// M = 10 kg, I = 0.5 kg m^2, r = 0.1 m, R = 0.25 m, Coulomb c = 0.1 N m per wheel, no
// disturbance, 100 Hz; the initial velocity v0 [m/s]
Scenario robot(const std::string& solver, double v0, double viscous = 0.0, double step = 1e-4) {
  return load_scenario_file(
      test::scenario_path("circle"),
      std::vector<Override>{{"control.rate_hz", "100"},
                            {"duration_s", "4"},
                            {"disturbance.enabled", "false"},
                            {"robot.mass_kg", "10"},
                            {"robot.yaw_inertia_kg_m2", "0.5"},
                            {"robot.wheel_radius_m", "0.1"},
                            {"robot.half_track_m", "0.25"},
                            {"initial_state.x_m", "0"},
                            {"initial_state.y_m", "0"},
                            {"initial_state.theta_rad", "0"},
                            {"initial_state.v_m_per_s", std::to_string(v0)},
                            {"initial_state.w_rad_per_s", "0"},
                            {"actuator.coulomb_friction_n_m", "0.1"},
                            {"actuator.viscous_friction_n_m_s", std::to_string(viscous)},
                            {"actuator.friction_step_s", std::to_string(step)},
                            {"actuator.friction_solver", solver}});
}

constexpr double kM = 10.0, kI = 0.5, kR = 0.25, kr = 0.1, kc = 0.1;

// holds (right, left) for t_s seconds of 100 Hz periods
void hold(SampledPlant& p, double right, double left, double t_s) {
  std::string err;
  const long n = std::lround(t_s * 100.0);
  for (long k = 0; k < n; ++k) ASSERT_EQ(p.step({right, left}, err), Status::kOk) << err;
}

double wheel_right(const Velocity& x) { return (x.v + kR * x.w) / kr; }
double wheel_left(const Velocity& x) { return (x.v - kR * x.w) / kr; }

}  // namespace

// |u_i| < c on both wheels, either way: the robot never moves (at rest exactly, not creeping)
TEST(CoulombPlant, StaysAtRestBelowBreakaway) {
  SampledPlant p(robot("events", 0.0));
  hold(p, 0.09, -0.09, 1.0);
  hold(p, 0.099, 0.099, 1.0);
  EXPECT_EQ(p.true_velocity().v, 0.0);
  EXPECT_EQ(p.true_velocity().w, 0.0);
  EXPECT_EQ(p.true_pose().x, 0.0);
  EXPECT_EQ(p.true_pose().theta, 0.0);
}

// u = 0.3 N m on both wheels from rest: M v' = 2 (u - c) / r, so v = 2 (u - c) t / (M r) and
// x = v t / 2 (friction added instead of subtracted would give 2 (u + c) t / (M r))
TEST(CoulombPlant, StraightStartMatchesTheClosedForm) {
  const double a = 2.0 * (0.3 - kc) / (kM * kr), t = 2.0;
  SampledPlant e(robot("events", 0.0));
  hold(e, 0.3, 0.3, t);
  EXPECT_NEAR(e.true_velocity().v, a * t, 1e-12);
  EXPECT_NEAR(e.true_pose().x, 0.5 * a * t * t, 1e-10);
  EXPECT_NEAR(e.true_pose().y, 0.0, 1e-15);
  // the first-order time-stepping is O(h) off in x: a h t / 2 = 4e-5 m at h = 1e-4 s
  SampledPlant s(robot("time_stepping", 0.0));
  hold(s, 0.3, 0.3, t);
  EXPECT_NEAR(s.true_pose().x - 0.5 * a * t * t, 0.5 * a * 1e-4 * t, 1e-8);
}

// A coast with viscous b = 0.02 N m s and Coulomb c on both wheels: omega' = -k (omega + c/b),
// k = 2 b / (M r^2), so omega = (omega0 + c/b) e^{-kt} - c/b until it reaches 0 at
// t* = ln((omega0 + c/b)/(c/b)) / k; then the wheels stay at rest exactly
TEST(CoulombPlant, CoastsToAStopAtTheClosedFormTime) {
  const double b = 0.02, k = 2.0 * b / (kM * kr * kr), w0 = 0.5 / kr, cb = kc / b;
  const double t_stop = std::log((w0 + cb) / cb) / k;
  auto x_at = [&](double t) { return kr * ((w0 + cb) * (1.0 - std::exp(-k * t)) / k - cb * t); };
  SampledPlant p(robot("events", 0.5, b));
  hold(p, 0.0, 0.0, 1.0);
  EXPECT_NEAR(p.true_velocity().v, kr * ((w0 + cb) * std::exp(-k) - cb), 1e-10);
  EXPECT_NEAR(p.true_pose().x, x_at(1.0), 1e-10);
  ASSERT_LT(t_stop, 3.0);
  hold(p, 0.0, 0.0, 2.0);
  EXPECT_EQ(p.true_velocity().v, 0.0);
  EXPECT_EQ(p.true_velocity().w, 0.0);
  EXPECT_NEAR(p.true_pose().x, x_at(t_stop), 1e-9);
}

// u = (0, 0.6) N m from rest. The right wheel's required friction is |A_RL / A_RR| (u_L - c) =
// 0.056 N m < c, so it sticks and the robot pivots about it: with omega_R = 0 the kinetic
// energy is J omega_L^2 / 2, J = r^2 (M + I/R^2) / 4, and the constraint does no work, so
// omega_L = (u_L - c) t / J; the heading turns clockwise (w = -r omega_L / (2R)) and the right
// wheel's contact point (x, y) + R (sin theta, -cos theta) stays where it was.
TEST(CoulombPlant, PivotsAboutAStuckWheel) {
  const double j = kr * kr * (kM + kI / (kR * kR)) / 4.0, t = 1.0;
  const double wl = (0.6 - kc) * t / j;
  SampledPlant p(robot("events", 0.0));
  hold(p, 0.0, 0.6, t);
  const Velocity x = p.true_velocity();
  EXPECT_NEAR(wheel_right(x), 0.0, 1e-12);
  EXPECT_NEAR(wheel_left(x), wl, 1e-9 * wl);
  const Pose q = p.true_pose();
  EXPECT_NEAR(q.theta, -kr / (2.0 * kR) * 0.5 * wl * t, 1e-9);
  EXPECT_LT(q.theta, -0.1);
  EXPECT_NEAR(q.x + kR * std::sin(q.theta), 0.0, 1e-9);
  EXPECT_NEAR(q.y - kR * std::cos(q.theta), -kR, 1e-9);
}

// u = (0, 1.5) N m: now u_L - c exceeds c |A_RR / A_RL|, the right wheel breaks away at once
// and slips backwards, and both wheels accelerate at the constant omega' = A (u - c sigma),
// sigma = (-1, +1): (-1.25, 31.25) rad/s^2 for this robot
TEST(CoulombPlant, TheStuckWheelBreaksAwayBackwards) {
  const double im = 1.0 / kM, ii = kR * kR / kI;
  const double arr = (im + ii) / (kr * kr), arl = (im - ii) / (kr * kr);
  const double ar = arr * (0.0 + kc) + arl * (1.5 - kc), al = arl * (0.0 + kc) + arr * (1.5 - kc);
  ASSERT_NEAR(ar, -1.25, 1e-12);
  SampledPlant p(robot("events", 0.0));
  hold(p, 0.0, 1.5, 1.0);
  EXPECT_NEAR(wheel_right(p.true_velocity()), ar, 1e-9);
  EXPECT_NEAR(wheel_left(p.true_velocity()), al, 1e-9);
}

// The time-stepping scheme converges to the events solver at first order: on field_circle's
// robot (lag, viscous and Coulomb friction, disturbance) in closed loop with truth sensing,
// the largest position difference over 5 s falls tenfold with each tenfold finer step
TEST(CoulombPlant, TimeSteppingConvergesToTheEventsSolverAtFirstOrder) {
  auto run = [](const std::string& solver, const std::string& step) {
    const std::vector<Override> ov = {{"duration_s", "5"},
                                      {"sensing.pose", "truth"},
                                      {"sensing.velocity", "truth"},
                                      {"sensing.encoders.counts_per_rev", "0"},
                                      {"sensing.localization.rate_hz", "0"},
                                      {"control.latency_s", "0"},
                                      {"actuator.friction_solver", solver},
                                      {"actuator.friction_step_s", step}};
    return simulate(load_scenario_file(test::scenario_path("field_circle"), ov), {true});
  };
  const SimResult e = run("events", "1e-4");
  ASSERT_EQ(e.summary.status, Status::kOk) << e.summary.message;
  EXPECT_EQ(e.summary.integrator.name, "coulomb_events_dop853");
  double diff[3];
  const char* steps[3] = {"1e-4", "1e-5", "1e-6"};
  for (int i = 0; i < 3; ++i) {
    const SimResult s = run("time_stepping", steps[i]);
    ASSERT_EQ(s.summary.status, Status::kOk);
    EXPECT_EQ(s.summary.integrator.name, "coulomb_time_stepping");
    ASSERT_EQ(s.trace.size(), e.trace.size());
    diff[i] = 0.0;
    for (std::size_t k = 0; k < e.trace.size(); ++k)
      diff[i] = std::max(diff[i], std::hypot(s.trace[k].pose.x - e.trace[k].pose.x,
                                             s.trace[k].pose.y - e.trace[k].pose.y));
  }
  RecordProperty("diff_1e-4_m", std::to_string(diff[0]));
  RecordProperty("diff_1e-6_m", std::to_string(diff[2]));
  for (int i = 0; i < 2; ++i) {
    EXPECT_GT(diff[i] / diff[i + 1], 7.0) << diff[i] << " " << diff[i + 1];
    EXPECT_LT(diff[i] / diff[i + 1], 13.0) << diff[i] << " " << diff[i + 1];
  }
  EXPECT_LT(diff[2], 2e-5);
}

TEST(CoulombPlant, SolverKeyIsChecked) {
  EXPECT_EQ(test::invalid_input_of([] { robot("exact", 0.0); }),
            "--set actuator.friction_solver=exact: actuator.friction_solver: exact: must be one of "
            "events, time_stepping");
  EXPECT_EQ(to_string(ActuatorSpec{}.friction_solver), std::string("events"));
}
