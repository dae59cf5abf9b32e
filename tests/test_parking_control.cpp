// Parking options of issue 10: the polar law, the hand-over, gains as bandwidths, projection
// (docs/derivation.md sections 9-12). Expected values come from independent formulas, closed
// forms or finite differences, never from the code under test.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "nhtrack/control/adaptive_torque.hpp"
#include "nhtrack/control/velocity_controller.hpp"
#include "nhtrack/core/error.hpp"
#include "nhtrack/io/scenario_io.hpp"
#include "nhtrack/sim/closed_loop.hpp"
#include "nhtrack/sim/simulator.hpp"
#include "test_util.hpp"

using namespace nhtrack;

namespace {

const ReferenceSample kGoal{1.0, -2.0, 0.7, 0.0, 0.0, 0.0, 0.0};

PolarControllerParams gains(double k_rho, double k_alpha, double h, ApproachDirection d,
                            double rho0 = 0.0) {
  PolarControllerParams p;
  p.k_rho_per_s = k_rho;
  p.k_alpha_per_s = k_alpha;
  p.h = h;
  p.direction = d;
  p.regularization_m = rho0;
  return p;
}

// polar coordinates of a pose with respect to kGoal, computed here from their definition
struct Polar {
  double rho, alpha, theta_a;
};
Polar polar_of(const Pose& q, double d) {
  const double c = std::cos(q.theta), s = std::sin(q.theta);
  const double dx = kGoal.x - q.x, dy = kGoal.y - q.y;
  const double x_e = c * dx + s * dy, y_e = -s * dx + c * dy;
  const double X = d * x_e, Y = d * y_e;
  const double alpha = std::atan2(Y, X);
  return {std::hypot(X, Y), alpha, wrap_angle(alpha - (kGoal.theta - q.theta))};
}

// the kinematic loop v = v*, w = w* towards kGoal, classical RK4 with step h
template <class Ctl>
Pose rk4_step(const Ctl& c, const Pose& q, double h) {
  auto f = [&](const Pose& p) {
    const Velocity u = c.command(0.0, p, kGoal);
    return Pose{u.v * std::cos(p.theta), u.v * std::sin(p.theta), u.w};
  };
  auto add = [](const Pose& a, const Pose& k, double s) {
    return Pose{a.x + s * k.x, a.y + s * k.y, a.theta + s * k.theta};
  };
  const Pose k1 = f(q), k2 = f(add(q, k1, h / 2)), k3 = f(add(q, k2, h / 2)), k4 = f(add(q, k3, h));
  return {q.x + h / 6 * (k1.x + 2 * k2.x + 2 * k3.x + k4.x),
          q.y + h / 6 * (k1.y + 2 * k2.y + 2 * k3.y + k4.y),
          q.theta + h / 6 * (k1.theta + 2 * k2.theta + 2 * k3.theta + k4.theta)};
}

Pose random_pose(test::Rng& rng, double spread) {
  return {kGoal.x + rng.uniform(-spread, spread), kGoal.y + rng.uniform(-spread, spread),
          rng.uniform(-3.0, 3.0)};
}

std::string error_of(const std::string& text, std::vector<Override> ov = {}) {
  return test::invalid_input_of([&] { load_scenario_text(text, "s.yaml", ov); });
}

const std::string kBase =
    "name: t\n"
    "duration_s: 10\n"
    "reference: {type: fixed_pose, x_m: 0, y_m: 0, theta_rad: 0}\n"
    "initial_state: {x_m: 1, y_m: 0, theta_rad: 0, v_m_per_s: 0, w_rad_per_s: 0}\n";

}  // namespace

// --- the polar law ---------------------------------------------------------------------------

TEST(PolarLaw, MatchesItsFormulaOnAHandExample) {
  const PolarVelocityController fwd(gains(0.7, 2.5, 1.5, ApproachDirection::kForward));
  const PolarVelocityController rev(gains(0.7, 2.5, 1.5, ApproachDirection::kReverse));
  const Pose q{0.2, -1.1, 0.3};
  for (const auto* c : {&fwd, &rev}) {
    const double d = c == &fwd ? 1.0 : -1.0;
    const Polar p = polar_of(q, d);
    const double x_e = std::cos(q.theta) * (kGoal.x - q.x) + std::sin(q.theta) * (kGoal.y - q.y);
    const Velocity u = c->command(0.0, q, kGoal);
    EXPECT_NEAR(u.v, 0.7 * x_e, 1e-14);
    EXPECT_NEAR(u.v, d * 0.7 * p.rho * std::cos(p.alpha), 1e-14);
    const double sinc2 = std::sin(2 * p.alpha) / (2 * p.alpha);
    EXPECT_NEAR(u.w, 2.5 * p.alpha + 0.7 * sinc2 * (p.alpha + 1.5 * p.theta_a), 1e-13);
    const PolarInternals in = c->internals(q, kGoal);
    EXPECT_NEAR(in.rho, p.rho, 1e-14);
    EXPECT_NEAR(in.alpha, p.alpha, 1e-14);
    EXPECT_NEAR(in.theta_a, p.theta_a, 1e-14);
  }
}

// dV/dt = -k_rho rho^2 cos^2(alpha) - k_alpha alpha^2 along the kinematic loop, V = 1/2 (rho^2 +
// alpha^2 + h theta_a^2); also the closed forms of drho/dt, dalpha/dt and dtheta_a/dt.
TEST(PolarLaw, LyapunovRateIsExactAlongTheKinematicLoop) {
  const double kr = 0.7, ka = 2.5, h = 1.5;
  test::Rng rng(50);
  for (ApproachDirection dir : {ApproachDirection::kForward, ApproachDirection::kReverse}) {
    const PolarVelocityController c(gains(kr, ka, h, dir));
    const double d = dir == ApproachDirection::kForward ? 1.0 : -1.0;
    int checked = 0;
    for (int i = 0; i < 400; ++i) {
      const Pose q = random_pose(rng, 3.0);
      const Polar p = polar_of(q, d);
      if (std::abs(std::abs(p.alpha) - kPi) < 0.05 || std::abs(std::abs(p.theta_a) - kPi) < 0.05)
        continue;  // too close to a branch cut for a central difference
      const Velocity u = c.command(0.0, q, kGoal);
      const double dt = 1e-6;
      const Polar pp = polar_of(test::unicycle(q, u.v, u.w, dt), d);
      const Polar pm = polar_of(test::unicycle(q, u.v, u.w, -dt), d);
      auto V = [&](const Polar& x) {
        return 0.5 * (x.rho * x.rho + x.alpha * x.alpha + h * x.theta_a * x.theta_a);
      };
      const double v_dot = (V(pp) - V(pm)) / (2 * dt);
      const double ca = std::cos(p.alpha), sa = std::sin(p.alpha);
      const double sinc2 = std::sin(2 * p.alpha) / (2 * p.alpha);
      EXPECT_NEAR(v_dot, -kr * p.rho * p.rho * ca * ca - ka * p.alpha * p.alpha, 1e-6) << i;
      EXPECT_NEAR((pp.rho - pm.rho) / (2 * dt), -kr * p.rho * ca * ca, 1e-7) << i;
      EXPECT_NEAR((pp.alpha - pm.alpha) / (2 * dt), -ka * p.alpha - kr * h * p.theta_a * sinc2,
                  1e-6)
          << i;
      EXPECT_NEAR((pp.theta_a - pm.theta_a) / (2 * dt), kr * sa * ca, 1e-6) << i;
      ++checked;
    }
    EXPECT_GT(checked, 300);
  }
}

// a sign error anywhere in the law breaks the Lyapunov rate
TEST(PolarLaw, LyapunovRateCatchesEverySignFlip) {
  const double kr = 0.7, ka = 2.5, h = 1.5;
  using Mutant = std::function<Velocity(const Velocity&, const Polar&)>;
  auto sinc2 = [](double a) { return std::sin(2 * a) / (2 * a); };
  const std::vector<std::pair<const char*, Mutant>> mutants = {
      {"sign of v*",
       [](const Velocity& u, const Polar&) {
         return Velocity{-u.v, u.w};
       }},
      {"sign of k_alpha alpha",
       [&](const Velocity& u, const Polar& p) {
         return Velocity{u.v, u.w - 2 * ka * p.alpha};
       }},
      {"sign of the cross term",
       [&](const Velocity& u, const Polar& p) {
         return Velocity{u.v, u.w - 2 * kr * sinc2(p.alpha) * (p.alpha + h * p.theta_a)};
       }},
      {"sign of h theta_a",
       [&](const Velocity& u, const Polar& p) {
         return Velocity{u.v, u.w - 2 * kr * sinc2(p.alpha) * h * p.theta_a};
       }},
      {"direction of the reverse law",
       [](const Velocity& u, const Polar&) {
         return Velocity{u.v, -u.w};
       }},
  };
  const PolarVelocityController c(gains(kr, ka, h, ApproachDirection::kReverse));
  test::Rng rng(51);
  for (const auto& [name, mutate] : mutants) {
    int caught = 0, tried = 0;
    for (int i = 0; i < 100; ++i) {
      const Pose q = random_pose(rng, 3.0);
      const Polar p = polar_of(q, -1.0);
      if (std::abs(std::abs(p.alpha) - kPi) < 0.05 || std::abs(std::abs(p.theta_a) - kPi) < 0.05)
        continue;
      ++tried;
      const Velocity u = mutate(c.command(0.0, q, kGoal), p);
      const double dt = 1e-6;
      const Polar pp = polar_of(test::unicycle(q, u.v, u.w, dt), -1.0);
      const Polar pm = polar_of(test::unicycle(q, u.v, u.w, -dt), -1.0);
      auto V = [&](const Polar& x) {
        return 0.5 * (x.rho * x.rho + x.alpha * x.alpha + h * x.theta_a * x.theta_a);
      };
      const double claimed =
          -kr * p.rho * p.rho * std::pow(std::cos(p.alpha), 2) - ka * p.alpha * p.alpha;
      if (std::abs((V(pp) - V(pm)) / (2 * dt) - claimed) > 1e-4) ++caught;
    }
    EXPECT_GE(caught, tried * 9 / 10) << name;
  }
}

// Near the goal the loop is linear: rho decays at -k_rho, the angles at the slow root of
// s^2 + k_alpha s + k_rho^2 h. The fitted log slopes must match these closed forms, and
// ln(rho(t)/rho(0)) = -k_rho int cos^2(alpha) dt exactly along the way.
TEST(PolarLaw, ConvergesExponentiallyAtTheLinearizedRates) {
  struct Case {
    PolarControllerParams p;
    double rho_rate, angle_rate;  // closed forms [1/s]
    bool double_pole;             // angles ~ (A + B t) e^{angle_rate t}
    double ta, tb;                // fit window [s], before the angles reach round-off
  };
  PolarControllerParams bw;
  bw.bandwidth_rad_per_s = 0.4;  // rho at -0.4, a double angle pole at -0.8
  bw.regularization_m = 0.0;     // the plain law
  bw.direction = ApproachDirection::kForward;
  const double slow = (-3.0 + std::sqrt(9.0 - 4.0 * 0.25 * 2.0)) / 2.0;  // s^2 + 3 s + 0.5
  const Case cases[] = {
      {gains(0.5, 3.0, 2.0, ApproachDirection::kForward), -0.5, slow, false, 25, 35},
      {gains(0.5, 3.0, 2.0, ApproachDirection::kReverse), -0.5, slow, false, 25, 35},
      {bw, -0.4, -0.8, true, 10, 18}};
  for (const Case& k : cases) {
    const PolarVelocityController c(k.p);
    const double d = k.p.direction == ApproachDirection::kReverse ? -1.0 : 1.0;
    Pose q{kGoal.x - 2.0 * d * std::cos(kGoal.theta) + 0.5 * std::sin(kGoal.theta),
           kGoal.y - 2.0 * d * std::sin(kGoal.theta) - 0.5 * std::cos(kGoal.theta),
           kGoal.theta + 0.4};
    const double h = 1e-3;
    const double rho0 = polar_of(q, d).rho;
    double integral = 0.0, t = 0.0;
    double log_rho_a = 0, log_rho_b = 0, log_ang_a = 0, log_ang_b = 0;
    for (int i = 0; i < 35000; ++i) {
      const Polar p0 = polar_of(q, d);
      q = rk4_step(c, q, h);
      const Polar p1 = polar_of(q, d);
      integral += 0.5 * h * (std::pow(std::cos(p0.alpha), 2) + std::pow(std::cos(p1.alpha), 2));
      t += h;
      if (std::abs(t - 5.0) < h / 2) {
        EXPECT_NEAR(std::log(p1.rho / rho0), -k.p.gain_rho_per_s() * integral, 1e-6);
      }
      // log of the angles, divided by t for a double pole
      const double ang = std::log(std::hypot(p1.alpha, p1.theta_a) / (k.double_pole ? t : 1.0));
      if (std::abs(t - k.ta) < h / 2) log_rho_a = std::log(p1.rho), log_ang_a = ang;
      if (std::abs(t - k.tb) < h / 2) log_rho_b = std::log(p1.rho), log_ang_b = ang;
    }
    const double fitted_rho = (log_rho_b - log_rho_a) / (k.tb - k.ta);
    const double fitted_ang = (log_ang_b - log_ang_a) / (k.tb - k.ta);
    EXPECT_NEAR(fitted_rho, k.rho_rate, 0.02 * std::abs(k.rho_rate));
    EXPECT_NEAR(fitted_ang, k.angle_rate, 0.03 * std::abs(k.angle_rate));
    EXPECT_LT(polar_of(q, d).rho, 1e-4 * rho0);
  }
}

// reverse arrives moving backwards (it backs in), forward arrives moving forwards, auto picks
// the side the goal is on
TEST(PolarLaw, ReverseBacksInAndAutoPicksTheSideOfTheGoal) {
  // the goal 2 m behind the robot, 0.4 m to its left, heading off by 0.3 rad
  const double c = std::cos(kGoal.theta), s = std::sin(kGoal.theta);
  const Pose start{kGoal.x + 2.0 * c + 0.4 * s, kGoal.y + 2.0 * s - 0.4 * c, kGoal.theta + 0.3};
  for (ApproachDirection dir :
       {ApproachDirection::kReverse, ApproachDirection::kForward, ApproachDirection::kAuto}) {
    const PolarVelocityController ctl(gains(0.5, 2.0, 4.0, dir));
    Pose q = start;
    double last_v = 0.0, min_v = 1e9, max_v = -1e9;
    for (int i = 0; i < 40000; ++i) {
      const Velocity u = ctl.command(0.0, q, kGoal);
      if (i > 30000) {  // the final approach
        min_v = std::min(min_v, u.v);
        max_v = std::max(max_v, u.v);
      }
      last_v = u.v;
      q = rk4_step(ctl, q, 1e-3);
    }
    (void)last_v;
    EXPECT_LT(std::hypot(q.x - kGoal.x, q.y - kGoal.y), 1e-3) << to_string(dir);
    EXPECT_LT(std::abs(wrap_angle(q.theta - kGoal.theta)), 1e-3) << to_string(dir);
    if (dir == ApproachDirection::kForward) {
      EXPECT_GT(min_v, 0.0);
    } else {
      EXPECT_LT(max_v, 0.0) << to_string(dir);  // reverse, and auto (goal behind)
    }
  }
  // auto in front of the goal drives forwards, without turning around
  const PolarVelocityController a(gains(0.5, 2.0, 4.0, ApproachDirection::kAuto));
  const Pose behind{kGoal.x - 2.0 * c, kGoal.y - 2.0 * s, kGoal.theta};
  EXPECT_GT(a.command(0.0, behind, kGoal).v, 0.0);
  EXPECT_NEAR(a.command(0.0, behind, kGoal).w, 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(a.internals(behind, kGoal).direction, 1.0);
  EXPECT_DOUBLE_EQ(a.internals(start, kGoal).direction, -1.0);
}

TEST(PolarLaw, OnTheGoalIsFiniteAndTurnsTowardsTheGoalHeading) {
  for (double rho0 : {0.0, 0.01}) {
    for (double err : {0.3, -0.3}) {
      const PolarVelocityController c(gains(0.5, 2.0, 4.0, ApproachDirection::kAuto, rho0));
      const Pose q{kGoal.x, kGoal.y, kGoal.theta - err};  // theta_e = err
      VelocityCommand cmd;
      c.compute(0.0, q, {0.4, -0.2}, kGoal, cmd);
      EXPECT_EQ(cmd.v, 0.0);
      // dtheta_e/dt = -w: w* has the sign of theta_e, and is (k_alpha + k_rho sinc(2 e)) e
      EXPECT_NEAR(cmd.w, (2.0 + 0.5 * std::sin(2 * err) / (2 * err)) * err, 1e-14);
      EXPECT_TRUE(std::isfinite(cmd.v_dot) && std::isfinite(cmd.w_dot));
      // v* = k_rho x_e is smooth there: its rate is k_rho dx_e/dt = -k_rho v
      EXPECT_NEAR(cmd.v_dot, -0.5 * 0.4, 1e-14);
    }
  }
}

// inside rho0 the regularized law is smooth and direction-free: v* = k_rho x_e,
// w* = (k_alpha + k_rho sinc(2 theta_e)) theta_e; its rate matches a central difference even
// for small velocities near the goal, and nothing jumps when the goal passes abeam
TEST(PolarLaw, RegularizedLawIsSmoothNearTheGoal) {
  const double rho0 = 0.02;
  const PolarVelocityController c(gains(0.5, 2.0, 4.0, ApproachDirection::kAuto, rho0));
  test::Rng rng(52);
  for (int i = 0; i < 300; ++i) {
    const Pose q = {kGoal.x + rng.uniform(-0.035, 0.035), kGoal.y + rng.uniform(-0.035, 0.035),
                    kGoal.theta + rng.uniform(-0.5, 0.5)};
    const Velocity x2{rng.uniform(-0.05, 0.05), rng.uniform(-0.1, 0.1)};
    const Polar p = polar_of(q, 1.0);
    const double te = kGoal.theta - q.theta;
    if (p.rho <= rho0) {
      const Velocity u = c.command(0.0, q, kGoal);
      const double x_e = std::cos(q.theta) * (kGoal.x - q.x) + std::sin(q.theta) * (kGoal.y - q.y);
      EXPECT_NEAR(u.v, 0.5 * x_e, 1e-15);
      EXPECT_NEAR(u.w, (2.0 + 0.5 * std::sin(2 * te) / (2 * te)) * te, 1e-14);
    }
    VelocityCommand cmd;
    c.compute(0.0, q, x2, kGoal, cmd);
    const double dt = 1e-7;
    const Velocity up = c.command(0.0, test::unicycle(q, x2.v, x2.w, dt), kGoal);
    const Velocity um = c.command(0.0, test::unicycle(q, x2.v, x2.w, -dt), kGoal);
    // skip the goal-abeam surface in the band, where auto switches sides
    const double x_e = std::cos(q.theta) * (kGoal.x - q.x) + std::sin(q.theta) * (kGoal.y - q.y);
    if (p.rho > rho0 && std::abs(x_e) < 1e-5) continue;
    EXPECT_NEAR(cmd.w_dot, (up.w - um.w) / (2 * dt), 1e-5 * (1 + std::abs(cmd.w_dot))) << i;
    EXPECT_NEAR(cmd.v_dot, (up.v - um.v) / (2 * dt), 1e-7) << i;
  }
  // the goal 5 mm abeam, robot 1e-9 m before and after it: the same command
  const Pose a{kGoal.x - 1e-9 * std::cos(kGoal.theta) + 0.005 * std::sin(kGoal.theta),
               kGoal.y - 1e-9 * std::sin(kGoal.theta) - 0.005 * std::cos(kGoal.theta), kGoal.theta};
  const Pose b{a.x + 2e-9 * std::cos(kGoal.theta), a.y + 2e-9 * std::sin(kGoal.theta), a.theta};
  EXPECT_NE(c.internals(a, kGoal).direction, c.internals(b, kGoal).direction);
  EXPECT_NEAR(c.command(0.0, a, kGoal).w, c.command(0.0, b, kGoal).w, 1e-8);
}

// --- hand-over ---------------------------------------------------------------------------------

TEST(Handover, BlendIsC2AndDependsOnTimeOnly) {
  const double ts = 4.0, T = 2.0;
  EXPECT_EQ(handover_weight(ts, ts, T).sigma, 0.0);
  EXPECT_EQ(handover_weight(ts - 1.0, ts, T).sigma, 0.0);
  EXPECT_EQ(handover_weight(ts + T, ts, T).sigma, 1.0);
  EXPECT_EQ(handover_weight(ts + 5.0, ts, T).sigma, 1.0);
  EXPECT_NEAR(handover_weight(ts + T / 2, ts, T).sigma, 0.5, 1e-15);
  for (double t = ts + 0.01; t < ts + T; t += 0.137) {
    const double dt = 1e-6;
    const double fd =
        (handover_weight(t + dt, ts, T).sigma - handover_weight(t - dt, ts, T).sigma) / (2 * dt);
    EXPECT_NEAR(handover_weight(t, ts, T).sigma_dot, fd, 1e-8);
  }
  // C^2: sigma_dot and its rate vanish at both ends
  const double e = 1e-4;
  EXPECT_LT(handover_weight(ts + e, ts, T).sigma_dot, 1e-6);
  EXPECT_LT(handover_weight(ts + T - e, ts, T).sigma_dot, 1e-6);
}

TEST(Handover, CommandIsThePrimaryBeforeThePolarAfterAndTheBlendBetween) {
  const PaperVelocityController paper{PaperControllerParams{}};
  const PolarVelocityController polar(gains(0.5, 2.0, 4.0, ApproachDirection::kAuto, 0.01));
  const HandoverVelocityController h(paper, polar, 10.0, {1.0, 2.0});
  EXPECT_DOUBLE_EQ(h.start_s(), 11.0);
  EXPECT_DOUBLE_EQ(h.end_s(), 13.0);
  const Pose q{0.3, -1.5, 0.2};
  const Velocity x2{0.3, -0.1};
  VelocityCommand a, b, c;
  for (double t : {5.0, 11.0}) {
    h.compute(t, q, x2, kGoal, a);
    paper.compute(t, q, x2, kGoal, b);
    EXPECT_EQ(a.v, b.v);
    EXPECT_EQ(a.w_dot, b.w_dot);
  }
  h.compute(13.5, q, x2, kGoal, a);
  polar.compute(13.5, q, x2, kGoal, b);
  EXPECT_EQ(a.w, b.w);
  EXPECT_EQ(a.v_dot, b.v_dot);
  const double t = 12.3;
  h.compute(t, q, x2, kGoal, a);
  paper.compute(t, q, x2, kGoal, b);
  polar.compute(t, q, x2, kGoal, c);
  const double u = (t - 11.0) / 2.0, s = u * u * u * (10 - 15 * u + 6 * u * u);
  const double sd = 30 * u * u * (1 - u) * (1 - u) / 2.0;
  EXPECT_NEAR(a.w, (1 - s) * b.w + s * c.w, 1e-14);
  EXPECT_NEAR(a.w_dot, (1 - s) * b.w_dot + s * c.w_dot + sd * (c.w - b.w), 1e-13);
  EXPECT_NEAR(a.v_dot, (1 - s) * b.v_dot + s * c.v_dot + sd * (c.v - b.v), 1e-13);
}

namespace {
Scenario scaled_parallel() {
  Scenario sc = test::builtin("parallel");
  sc.disturbance.amplitude = 0.1;
  sc.disturbance.offset = 1.0;
  sc.disturbance.transient_gain = 1.0;
  return sc;
}
void use_handover(Scenario& sc) {
  sc.velocity_controller.final_approach = FinalApproach::kPolar;
  sc.velocity_controller.polar.bandwidth_rad_per_s = 0.3;
  sc.velocity_controller.polar.regularization_m = 0.01;
  sc.velocity_controller.polar.direction = ApproachDirection::kAuto;
}
}  // namespace

// none is the paper, bit for bit; so is a hand-over that starts after the run has ended
TEST(Handover, LateHandoverChangesNothingBitForBit) {
  Scenario a = scaled_parallel();
  Scenario b = a;
  use_handover(b);
  b.velocity_controller.handover.delay_s = 100.0;  // t_s = 115.7 s > 40 s
  EXPECT_EQ(simulate(a, {false}).summary.final_state, simulate(b, {false}).summary.final_state);
}

// the torque is continuous where the blend starts and ends (no spike), and the hand-over does
// what it is for: the parked pose is reached
TEST(Handover, NoTorqueJumpAtEitherEndOfTheBlendAndTheRobotParks) {
  Scenario sc = scaled_parallel();
  use_handover(sc);
  sc.duration_s = kPi / 0.2 + 20.0;
  ClosedLoop loop(sc);
  const auto& h = std::get<HandoverVelocityController>(loop.velocity_controller());
  const SimResult r = simulate(sc);
  for (double tb : {h.start_s(), h.end_s()}) {
    // the state at tb from the trace grid (tb + 0 or the nearest grid point after it)
    const TraceRow* row = nullptr;
    for (const TraceRow& x : r.trace)
      if (x.t >= tb) {
        row = &x;
        break;
      }
    ASSERT_NE(row, nullptr);
    State s{};
    s[0] = row->pose.x, s[1] = row->pose.y, s[2] = row->pose.theta, s[3] = row->x2.v,
    s[4] = row->x2.w;
    for (int k = 0; k < 4; ++k) s[5 + k] = row->theta_hat(k);
    for (int k = 0; k < 4; ++k) s[9 + k] = row->tau_m_hat(k);
    loop.set_piece(loop.reference().piece_at(tb));
    const Observation before = loop.observe(s, tb - 1e-7), after = loop.observe(s, tb + 1e-7);
    EXPECT_LT((after.torque.tau_bar - before.torque.tau_bar).norm(), 1e-4) << tb;
  }
  EXPECT_LT(std::hypot(r.summary.final_error.x_e, r.summary.final_error.y_e), 0.01);
  EXPECT_LT(std::abs(r.summary.final_error.theta_e), 0.02);
}

TEST(Handover, NeedsAReferenceThatComesToRest) {
  EXPECT_EQ(error_of("name: t\nduration_s: 10\nreference: {type: circle}\n"
                     "initial_state: {x_m: 0, y_m: 0, theta_rad: 0, v_m_per_s: 0, w_rad_per_s: 0}\n"
                     "velocity_controller: {type: paper, final_approach: polar}\n"),
            "s.yaml:5:52: velocity_controller.final_approach: polar: the reference never comes to "
            "rest (no final hold), so there is no final approach to hand over to");
  EXPECT_EQ(
      error_of(kBase + "velocity_controller: {final_approach: polar, handover: {blend_s: 0}}\n"),
      "s.yaml:5:66: velocity_controller.handover.blend_s: 0: must be finite and > 0");
}

// --- YAML: keys, exclusivity, round trip ------------------------------------------------------

TEST(ParkingYaml, PolarKeysAndTheirErrors) {
  EXPECT_EQ(error_of(kBase + "velocity_controller: {type: polar, polar: {bandwidth_rad_per_s: 1, "
                             "k_rho_per_s: 2}}\n"),
            "s.yaml:5:65: velocity_controller.polar.bandwidth_rad_per_s: 1: cannot be given "
            "together with velocity_controller.polar.k_rho_per_s (the bandwidth sets k_rho_per_s, "
            "k_alpha_per_s and h)");
  EXPECT_EQ(error_of(kBase + "velocity_controller: {type: polar, polar: {direction: backwards}}\n"),
            "s.yaml:5:55: velocity_controller.polar.direction: backwards: must be one of forward, "
            "reverse, auto");
  EXPECT_EQ(error_of(kBase + "velocity_controller: {type: polar, polar: {regularization_m: -1}}\n"),
            "s.yaml:5:62: velocity_controller.polar.regularization_m: -1: must be finite and >= 0");
  EXPECT_EQ(error_of(kBase + "velocity_controller: {type: polar, polar: {h: 0}}\n"),
            "s.yaml:5:47: velocity_controller.polar.h: 0: must be finite and > 0");
  EXPECT_EQ(error_of(kBase + "velocity_controller: {type: polar, k0_per_s: 1}\n"),
            "s.yaml:5:36: velocity_controller.k0_per_s: k0_per_s: unknown key; valid keys: type, "
            "polar");
  // switching from a bandwidth to gains in a later layer starts from the bandwidth's gains
  const Scenario sc = load_scenario_text(
      kBase + "velocity_controller: {type: polar, polar: {bandwidth_rad_per_s: 0.5}}\n", "s.yaml",
      std::vector<Override>{{"velocity_controller.polar.h", "3"}});
  EXPECT_EQ(sc.velocity_controller.polar.bandwidth_rad_per_s, 0.0);
  EXPECT_EQ(sc.velocity_controller.polar.k_rho_per_s, 0.5);
  EXPECT_EQ(sc.velocity_controller.polar.k_alpha_per_s, 2.0);
  EXPECT_EQ(sc.velocity_controller.polar.h, 3.0);
}

TEST(ParkingYaml, BandwidthIsExclusiveWithKpAndNeedsBothNominals) {
  EXPECT_EQ(error_of(kBase + "torque_controller: {kp: [20, 5], bandwidth_rad_per_s: 3}\n"),
            "s.yaml:5:55: torque_controller.bandwidth_rad_per_s: 3: cannot be given together with "
            "torque_controller.kp (K_p is either bandwidth_rad_per_s * diag(nominal_mass_kg, "
            "nominal_yaw_inertia_kg_m2) or kp)");
  EXPECT_EQ(error_of(kBase + "torque_controller: {bandwidth_rad_per_s: 3, nominal_mass_kg: 10}\n"),
            "s.yaml: torque_controller.nominal_yaw_inertia_kg_m2: (missing): is required when "
            "torque_controller.bandwidth_rad_per_s is set (K_p = bandwidth_rad_per_s * "
            "diag(nominal_mass_kg, nominal_yaw_inertia_kg_m2))");
  EXPECT_EQ(error_of(kBase + "torque_controller: {nominal_mass_kg: 10}\n"),
            "s.yaml:5:38: torque_controller.nominal_mass_kg: 10: is used only with "
            "torque_controller.bandwidth_rad_per_s (K_p = bandwidth_rad_per_s * "
            "diag(nominal_mass_kg, nominal_yaw_inertia_kg_m2)), with estimator.type composite or "
            "least_squares, or with projection or a leakage (the scale of their defaults); set one of "
            "them or remove this key");
  EXPECT_EQ(error_of(kBase + "torque_controller: {bandwidth_rad_per_s: -3}\n"),
            "s.yaml:5:42: torque_controller.bandwidth_rad_per_s: -3: must be finite and > 0");
  // K_p = omega diag(M_nominal, I_nominal)
  const std::string bw = kBase +
                         "torque_controller: {bandwidth_rad_per_s: 3, nominal_mass_kg: 25.4, "
                         "nominal_yaw_inertia_kg_m2: 1.3}\n";
  const Scenario sc = load_scenario_text(bw, "s.yaml");
  const AdaptiveTorqueController ctl(sc.torque_controller);
  EXPECT_DOUBLE_EQ(ctl.kp()(0, 0), 3 * 25.4);
  EXPECT_DOUBLE_EQ(ctl.kp()(1, 1), 3 * 1.3);
  EXPECT_EQ(ctl.kp()(0, 1), 0.0);
  // a later layer's kp replaces the bandwidth (and its nominals)
  const Scenario back =
      load_scenario_text(bw, "s.yaml", std::vector<Override>{{"torque_controller.kp", "[7, 6]"}});
  EXPECT_EQ(back.torque_controller.bandwidth_rad_per_s, 0.0);
  EXPECT_EQ(AdaptiveTorqueController(back.torque_controller).kp()(1, 1), 6.0);
}

TEST(ParkingYaml, ProjectionKeysAndTheirErrors) {
  const std::string on = "torque_controller: {projection: {enabled: true, ";
  EXPECT_EQ(error_of(kBase + on + "mass_kg: [0, 30]}}\n"),
            "s.yaml: torque_controller.projection.yaw_inertia_kg_m2: (missing): is required "
            "when torque_controller.projection.enabled is true ([min, max]), unless "
            "torque_controller.nominal_yaw_inertia_kg_m2 is given (the box is then [nominal / 3, 3 nominal])");
  EXPECT_EQ(error_of(kBase + on + "mass_kg: [30, 0], yaw_inertia_kg_m2: [0, 9]}}\n"),
            "s.yaml:5:58: torque_controller.projection.mass_kg: [30, 0]: must be [min, max] with "
            "finite min < max");
  EXPECT_EQ(error_of(kBase + on + "mass_kg: [1, 30], yaw_inertia_kg_m2: [0, 9]}}\n"),
            "s.yaml: torque_controller.theta_hat0: [0, 0]: M_hat(0) = 0 is outside "
            "torque_controller.projection.mass_kg = [1, 30]; the projection keeps the estimate in "
            "its box, so it must start there");
  EXPECT_EQ(error_of(kBase + "torque_controller: {gamma: [[1, 0.5], [0.5, 1]], projection: "
                             "{enabled: true, mass_kg: [0, 30], yaw_inertia_kg_m2: [0, 9]}}\n"),
            "s.yaml:5:28: torque_controller.gamma: [[1, 0.5], [0.5, 1]]: must not couple M or I "
            "with another parameter when projection is enabled (the projection works per "
            "coordinate; see docs/derivation.md)");
  EXPECT_EQ(error_of(kBase + on + "mass_kg: [0, 30, 60], yaw_inertia_kg_m2: [0, 9]}}\n"),
            "s.yaml:5:58: torque_controller.projection.mass_kg: [0, 30, 60]: must have 2 entries "
            "(has 3)");
}

TEST(ParkingYaml, ShowOutputOfEveryNewKeyLoadsToTheSameScenario) {
  std::vector<Scenario> scs;
  Scenario a = scaled_parallel();
  use_handover(a);
  a.velocity_controller.handover = {0.5, 3.0};
  a.torque_controller.bandwidth_rad_per_s = 2.0;
  a.torque_controller.nominal_mass_kg = 12.5;
  a.torque_controller.nominal_yaw_inertia_kg_m2 = 4.25;
  a.torque_controller.projection = true;
  a.torque_controller.projection_mass_kg = Vec2(0.0, 30.0);
  a.torque_controller.projection_yaw_inertia_kg_m2 = Vec2(0.0, 15.0);
  scs.push_back(a);
  Scenario b = test::builtin("regulation");
  b.velocity_controller.kind = VelocityControllerKind::kPolar;
  b.velocity_controller.polar = gains(0.3, 1.7, 2.5, ApproachDirection::kReverse, 0.005);
  scs.push_back(b);
  Scenario c = test::builtin("garage");
  c.velocity_controller.kind = VelocityControllerKind::kKanayama;
  c.velocity_controller.final_approach = FinalApproach::kPolar;
  c.velocity_controller.polar.direction = ApproachDirection::kForward;
  scs.push_back(c);
  for (const Scenario& sc : scs) {
    const std::string text = scenario_to_yaml(sc);
    const Scenario back = load_scenario_text(text, "show.yaml");
    EXPECT_EQ(scenario_to_yaml(back), text);
    EXPECT_EQ(simulate(sc, {false}).summary.final_state,
              simulate(back, {false}).summary.final_state);
  }
  // the paper's scenarios print no hand-over or bandwidth key; since issue 30 show prints the
  // effective projection, wheel friction and robust keys at their defaults (off)
  const std::string p = scenario_to_yaml(test::builtin("parallel"));
  for (const char* key : {"final_approach", "polar", "bandwidth", "nominal"})
    EXPECT_EQ(p.find(key), std::string::npos) << key;
  EXPECT_NE(p.find("  projection:\n    enabled: false\n"), std::string::npos) << p;
  EXPECT_NE(p.find("  wheel_friction:\n    enabled: false\n"), std::string::npos) << p;
  EXPECT_NE(p.find("  robust:\n    leakage: none\n"), std::string::npos) << p;
}

// --- projection in a simulation ---------------------------------------------------------------

// The circle with a quarter of the paper's disturbance drives I_hat below 0 without projection;
// with the box [0, 20] x [0, 10] (the truth 10, 5 inside) the estimates never leave it.
TEST(Projection, EstimatesNeverLeaveTheBoxInASimulation) {
  Scenario sc = test::builtin("circle");
  const SimResult free = simulate(sc);
  double min_free = 1e9;
  for (const TraceRow& r : free.trace) min_free = std::min(min_free, r.theta_hat(1));
  sc.torque_controller.projection = true;
  sc.torque_controller.projection_mass_kg = Vec2(0.0, 20.0);
  sc.torque_controller.projection_yaw_inertia_kg_m2 = Vec2(0.0, 10.0);
  for (int rate : {0, 1000}) {
    sc.control.rate_hz = rate;
    const SimResult r = simulate(sc);
    ASSERT_EQ(r.summary.status, Status::kOk);
    double lo[2] = {1e9, 1e9}, hi[2] = {-1e9, -1e9};
    for (const TraceRow& x : r.trace)
      for (int k = 0; k < 2; ++k) {
        lo[k] = std::min(lo[k], x.theta_hat(k));
        hi[k] = std::max(hi[k], x.theta_hat(k));
      }
    // continuous: up to the integrator's accuracy (the rate is discontinuous on a face, the
    // stepper overshoots it by ~1e-6 kg); sampled: at most one Euler step outside
    const double tol = rate == 0 ? 1e-5 : 1e-2;
    EXPECT_GE(lo[0], -tol) << rate;
    EXPECT_GE(lo[1], -tol) << rate;
    EXPECT_LE(hi[0], 20.0 + tol) << rate;
    EXPECT_LE(hi[1], 10.0 + tol) << rate;
    if (min_free < -0.01) {
      EXPECT_LT(lo[1], 0.01) << "the box is never reached";
    }
  }
}
