// The heading-bounded shuffle law (polar.max_heading_rad, docs/derivation.md section 17) and the
// parking built-ins' swing bound (issue 18). Expected values come from the law's formula written
// out here, from finite differences, or from the stated bounds, never from the code under test.
#include <gtest/gtest.h>

#include <cmath>

#include "nhtrack/control/velocity_controller.hpp"
#include "nhtrack/core/error.hpp"
#include "nhtrack/io/scenario_io.hpp"
#include "nhtrack/sim/simulator.hpp"
#include "test_util.hpp"

namespace nhtrack {
namespace {

const ReferenceSample kGoal{1.0, -2.0, 0.7, 0.0, 0.0, 0.0, 0.0};

PolarControllerParams shuffle(double phi, ApproachDirection d, double k_x = 0.8,
                              double k_psi = 2.0, double rho0 = 0.002, double period = 6.0) {
  PolarControllerParams p;
  p.k_rho_per_s = k_x;
  p.k_alpha_per_s = k_psi;
  p.direction = d;
  p.regularization_m = rho0;
  p.max_heading_rad = phi;
  p.shuffle_period_s = period;
  return p;
}

// goal-frame coordinates of a pose, from their definition (the robot seen from kGoal)
struct GoalFrame {
  double x, y, psi;
};
GoalFrame goal_frame(const Pose& q) {
  const double c = std::cos(kGoal.theta), s = std::sin(kGoal.theta);
  const double dx = q.x - kGoal.x, dy = q.y - kGoal.y;
  return {c * dx + s * dy, -s * dx + c * dy, wrap_angle(q.theta - kGoal.theta)};
}
Pose from_goal_frame(double x, double y, double psi) {
  const double c = std::cos(kGoal.theta), s = std::sin(kGoal.theta);
  return {kGoal.x + c * x - s * y, kGoal.y + s * x + c * y, kGoal.theta + psi};
}

// the kinematic loop v = v*, w = w* from t0 for T seconds, RK4 at step h; records max |psi|
struct LoopEnd {
  Pose q;
  double max_abs_psi;
};
LoopEnd kinematic_loop(const PolarVelocityController& c, Pose q, double t0, double T,
                       double h = 1e-3) {
  auto f = [&](double t, const Pose& p) {
    const Velocity u = c.command(t, p, kGoal);
    return Pose{u.v * std::cos(p.theta), u.v * std::sin(p.theta), u.w};
  };
  auto add = [](const Pose& a, const Pose& k, double s) {
    return Pose{a.x + s * k.x, a.y + s * k.y, a.theta + s * k.theta};
  };
  double worst = std::abs(goal_frame(q).psi);
  const int n = static_cast<int>(std::lround(T / h));
  for (int i = 0; i < n; ++i) {
    const double t = t0 + i * h;
    const Pose k1 = f(t, q), k2 = f(t + h / 2, add(q, k1, h / 2)),
               k3 = f(t + h / 2, add(q, k2, h / 2)), k4 = f(t + h, add(q, k3, h));
    q = {q.x + h / 6 * (k1.x + 2 * k2.x + 2 * k3.x + k4.x),
         q.y + h / 6 * (k1.y + 2 * k2.y + 2 * k3.y + k4.y),
         q.theta + h / 6 * (k1.theta + 2 * k2.theta + 2 * k3.theta + k4.theta)};
    worst = std::max(worst, std::abs(goal_frame(q).psi));
  }
  return {q, worst};
}

}  // namespace

// v* and w* against the formula of velocity_controller.hpp, written out in goal coordinates:
// beyond the band plus rho0 (gate 1), in the fade (gate between 0 and 1) and inside the band
TEST(ShuffleLaw, MatchesItsFormulaOnAHandExample) {
  const double phi = 0.15, kx = 0.8, kpsi = 2.0, rho0 = 0.01, period = 6.0;
  for (const double y_tol : {-1.0, 0.0, 0.015}) {  // -1: the default, the band is rho0
    const double band = y_tol < 0.0 ? rho0 : y_tol;
    for (auto d : {ApproachDirection::kForward, ApproachDirection::kReverse}) {
      PolarControllerParams p = shuffle(phi, d, kx, kpsi, rho0, period);
      p.lateral_tolerance_m = y_tol;
      const PolarVelocityController c(p);
      const double s = d == ApproachDirection::kForward ? -1.0 : 1.0, t = 2.3;
      int faded = 0, full = 0;
      for (const double y : {-0.05, -0.03, 0.021, 0.026, 0.004}) {
        const Pose q = from_goal_frame(0.03, y, 0.05);
        const GoalFrame g = goal_frame(q);
        const double y_abs = std::sqrt(g.y * g.y + rho0 * rho0) - rho0;
        const double u = (y_abs - band) / rho0;
        const double gate = u <= 0 ? 0.0 : u >= 1 ? 1.0 : u * u * u * (10 - 15 * u + 6 * u * u);
        faded += gate > 0.0 && gate < 1.0;
        full += gate == 1.0;
        const double a = gate * y_abs / std::tan(phi), om = 2 * kPi / period;
        const double v = -kx * (g.x - s * a * (1 - std::cos(om * t)) / 2) +
                         s * a * om / 2 * std::sin(om * t);
        const double psi_d = -phi * gate * std::tanh(g.y / rho0) * std::tanh(v / (kx * rho0));
        const Velocity c_u = c.command(t, q, kGoal);
        EXPECT_NEAR(c_u.v, v, 1e-12) << y << " " << y_tol;
        EXPECT_NEAR(c_u.w, kpsi * (psi_d - g.psi), 1e-12) << y << " " << y_tol;
        if (gate == 0.0) {  // inside the band: no stroke, no steering; x_g and psi decay
          EXPECT_NEAR(c_u.v, -kx * g.x, 1e-12);
          EXPECT_NEAR(c_u.w, -kpsi * g.psi, 1e-12);
        }
      }
      EXPECT_GE(faded, 1) << y_tol;  // the example visits the fade and the full stroke
      EXPECT_GE(full, 1) << y_tol;
    }
  }
}

// the exact rate from the duals against a central difference along the true motion
TEST(ShuffleLaw, RateOfCommandMatchesCentralDifference) {
  for (auto d : {ApproachDirection::kForward, ApproachDirection::kReverse, ApproachDirection::kAuto}) {
    // rho0 = band = 2 cm: the smooth |y| is 1.6 cm (inside the band), 2.9 cm (in the fade), 5.3 cm
    for (const double y : {0.03, 0.045, 0.07}) {
      const PolarVelocityController c(shuffle(0.15, d, 0.8, 2.0, 0.02));
      const Pose q = from_goal_frame(0.05, y, -0.08);
      const Velocity x2{0.07, -0.2};
      const double t = 1.7, h = 1e-6;
      VelocityCommand out;
      c.compute(t, q, x2, kGoal, out);
      auto at = [&](double dt) {
        const Pose p{q.x + x2.v * std::cos(q.theta) * dt, q.y + x2.v * std::sin(q.theta) * dt,
                     q.theta + x2.w * dt};
        return c.command(t + dt, p, kGoal);
      };
      const Velocity a = at(h), b = at(-h);
      EXPECT_NEAR(out.v_dot, (a.v - b.v) / (2 * h), 1e-6) << y;
      EXPECT_NEAR(out.w_dot, (a.w - b.w) / (2 * h), 1e-6) << y;
    }
  }
}

// A robot abeam of the goal (5 cm lateral, on the goal axis' normal) parks with the heading
// inside goal +- phi_max all the way and the lateral error removed; the polar law turns it by
// more than a radian from the same start. A flipped sign of psi_d (the robot steering away from
// the axis) would grow |y|; a flipped heading gain would leave the bound.
TEST(ShuffleLaw, AbeamRobotParksWithoutLeavingTheHeadingBound) {
  const double phi = 0.15;
  for (auto d : {ApproachDirection::kForward, ApproachDirection::kReverse}) {
    // the built-ins' stroke and heading gains and period
    const PolarVelocityController c(shuffle(phi, d, 2.0, 4.0, 0.002, 5.0));
    const LoopEnd e = kinematic_loop(c, from_goal_frame(0.0, 0.05, 0.0), 0.0, 20.0);
    const GoalFrame g = goal_frame(e.q);

    EXPECT_LE(e.max_abs_psi, phi) << to_string(d);
    // inside band + rho0 = 4 mm after 20 s (measured 3.78 mm), the strokes over and the
    // heading settled (measured 4e-5 rad); the law without its own fade was at 4.7 mm after 60 s
    EXPECT_LT(std::abs(g.y), 0.004) << to_string(d);
    EXPECT_LT(std::hypot(g.x, g.y), 0.005) << to_string(d);
    EXPECT_LT(std::abs(g.psi), 1e-3) << to_string(d);
    // the side: forward arrives from behind the goal, reverse from in front of it
    if (d == ApproachDirection::kReverse) EXPECT_GE(g.x, -1e-3);
    else EXPECT_LE(g.x, 1e-3);
  }
  PolarControllerParams plain = shuffle(phi, ApproachDirection::kReverse);
  plain.max_heading_rad = 0.0;
  plain.k_rho_per_s = 0.4;
  plain.k_alpha_per_s = 0.6;
  plain.h = 2.0;
  plain.regularization_m = 0.01;
  const LoopEnd p = kinematic_loop(PolarVelocityController(plain), from_goal_frame(0.0, 0.05, 0.0), 0.0, 40.0);
  EXPECT_GT(p.max_abs_psi, 1.0);
}

// Inside the band the lateral error is left where it is: a robot 4 mm abeam with a 5 mm band
// only brings x_g and the heading to 0 (no stroke; y_g moves by at most |x_g psi| k_x/(k_x+k_psi),
// section 17); 15 mm abeam it is brought to the band's fade: the smooth |y| below band + rho0.
TEST(ShuffleLaw, LateralErrorInsideTheBandIsLeft) {
  PolarControllerParams p = shuffle(0.15, ApproachDirection::kReverse, 2.0, 4.0, 0.001, 5.0);
  p.lateral_tolerance_m = 0.005;
  const PolarVelocityController c(p);
  const LoopEnd in = kinematic_loop(c, from_goal_frame(0.01, 0.004, 0.02), 0.0, 10.0);
  const GoalFrame gi = goal_frame(in.q);
  EXPECT_NEAR(gi.y, 0.004, 0.01 * 0.02 * 2.0 / 6.0 + 1e-9);
  EXPECT_LT(std::abs(gi.x), 1e-6);
  EXPECT_LT(std::abs(gi.psi), 1e-6);
  const LoopEnd out = kinematic_loop(c, from_goal_frame(0.0, 0.015, 0.0), 0.0, 30.0);
  const GoalFrame go = goal_frame(out.q);
  EXPECT_LT(std::sqrt(go.y * go.y + 1e-6) - 0.001, 0.006);
  EXPECT_GT(go.y, 0.004);  // not pushed deep into the band: the strokes stop at its edge
  EXPECT_LT(std::abs(go.psi), 1e-3);
}

// A heading outside the bound is brought inside at the heading gain's rate and stays there.
TEST(ShuffleLaw, HeadingOutsideTheBoundIsBroughtInside) {
  const PolarVelocityController c(shuffle(0.15, ApproachDirection::kReverse, 0.8, 2.0));
  const LoopEnd e1 = kinematic_loop(c, from_goal_frame(0.1, 0.02, 0.6), 0.0, 3.0);
  EXPECT_LE(std::abs(goal_frame(e1.q).psi), 0.15 + 0.6 * std::exp(-2.0 * 3.0) + 1e-9);
  const LoopEnd e2 = kinematic_loop(c, e1.q, 3.0, 20.0);
  EXPECT_LE(e2.max_abs_psi, std::max(0.15, std::abs(goal_frame(e1.q).psi)) + 1e-9);
}

TEST(ShuffleLaw, KeysAndTheirErrors) {
  const std::string base =
      "name: t\nduration_s: 10\nreference: {type: fixed_pose, x_m: 0, y_m: 0, theta_rad: 0}\n"
      "initial_state: {x_m: 1, y_m: 0, theta_rad: 0, v_m_per_s: 0, w_rad_per_s: 0}\n"
      "velocity_controller: {type: polar, polar: {regularization_m: 0.002, max_heading_rad: 0.1, "
      "shuffle_period_s: 5}}\n";
  const Scenario sc = load_scenario_text(base, "s.yaml");
  EXPECT_DOUBLE_EQ(sc.velocity_controller.polar.max_heading_rad, 0.1);
  EXPECT_DOUBLE_EQ(sc.velocity_controller.polar.shuffle_period_s, 5.0);
  const Scenario back = load_scenario_text(scenario_to_yaml(sc), "shown.yaml");
  EXPECT_DOUBLE_EQ(back.velocity_controller.polar.max_heading_rad, 0.1);
  EXPECT_DOUBLE_EQ(back.velocity_controller.polar.shuffle_period_s, 5.0);
  auto err = [&](const char* ov) {
    try {
      load_scenario_text(base, "s.yaml", std::vector<Override>{parse_override(ov)});
    } catch (const InvalidInput& e) {
      return std::string(e.what());
    }
    return std::string("(accepted)");
  };
  EXPECT_NE(err("velocity_controller.polar.max_heading_rad=2").find("must be in [0, pi/2)"),
            std::string::npos);
  EXPECT_NE(err("velocity_controller.polar.shuffle_period_s=0").find("must be finite and > 0"),
            std::string::npos);
  EXPECT_NE(err("velocity_controller.polar.regularization_m=0").find("with max_heading_rad"),
            std::string::npos);
  EXPECT_EQ(err("velocity_controller.polar.lateral_tolerance_m=-0.001"),
            "--set velocity_controller.polar.lateral_tolerance_m=-0.001: "
            "velocity_controller.polar.lateral_tolerance_m: -0.001: must be finite and >= 0");
  // the band defaults to regularization_m, and show prints what it resolved to
  EXPECT_DOUBLE_EQ(sc.velocity_controller.polar.band_m(), 0.002);
  EXPECT_NE(scenario_to_yaml(sc).find("lateral_tolerance_m: 0.002"), std::string::npos);
  const Scenario banded = load_scenario_text(
      base, "s.yaml", std::vector<Override>{parse_override("velocity_controller.polar.lateral_tolerance_m=0.005")});
  EXPECT_DOUBLE_EQ(load_scenario_text(scenario_to_yaml(banded), "shown.yaml").velocity_controller.polar.band_m(), 0.005);
  // off by default: show prints no shuffle key
  const Scenario plain = test::builtin("parallel");
  EXPECT_EQ(scenario_to_yaml(plain).find("max_heading_rad"), std::string::npos);
}

// The five parking built-ins on the ideal plant meet every goal of their scenario (issue 18):
// converged (within 1 cm and 0.01 rad over the last 2 s), the swing bound, the corridor, and no
// collision. Before the band got its own fade (section 17), park_parallel, park_garage,
// park_slot and park_bay ended 0.029-0.040 rad off: the strokes never stopped.
TEST(ShuffleBuiltIns, ParkingBuiltInsMeetEveryGoalOnTheIdealPlant) {
  for (const char* name : {"park_parallel", "park_garage", "dock", "park_slot", "park_bay"}) {
    const Scenario sc = test::builtin(name);
    const SimResult r = simulate(sc, {false});
    const Summary& s = r.summary;
    EXPECT_EQ(s.outcome, Outcome::kConverged) << name;
    EXPECT_LE(s.swing_max_heading_excursion_rad, sc.goal.max_swing_rad) << name;
    EXPECT_LE(s.corridor_max_path_distance_m, sc.goal.corridor_m) << name;
    EXPECT_LE(std::hypot(s.final_error.x_e, s.final_error.y_e), sc.goal.position_tolerance_m) << name;
    EXPECT_LE(std::abs(s.final_error.theta_e), sc.goal.heading_tolerance_rad) << name;
  }
}

}  // namespace nhtrack
