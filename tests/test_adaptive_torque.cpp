#include <gtest/gtest.h>

#include <Eigen/LU>
#include <functional>

#include "nhtrack/control/adaptive_torque.hpp"
#include "nhtrack/core/error.hpp"
#include "nhtrack/disturbance/disturbance.hpp"
#include "nhtrack/model/robot.hpp"
#include "nhtrack/sim/simulator.hpp"
#include "test_util.hpp"

using namespace nhtrack;

namespace {

struct Case {
  RobotParams robot;
  AdaptiveTorqueParams params;
  Velocity x2;
  VelocityCommand cmd;
  Vec4 theta_hat;
  Vec4 tau_m_hat;
  Vec4 tau_m;   // true internal-model state (entries beyond q are 0)
  Vec2 tau_l;   // true L2 part
};

Mat2 random_spd2(test::Rng& r) {
  Mat2 a;
  a << r.uniform(-1, 1), r.uniform(-1, 1), r.uniform(-1, 1), r.uniform(-1, 1);
  return a * a.transpose() + 0.5 * Mat2::Identity();
}

// q = 3: the paper's internal-model structure (oscillator + a damped state) with random P, F;
// q = 4: one more damped state with its own column of F (e.g. a constant per channel)
Case random_case(test::Rng& r, bool friction, int q = 3) {
  Case c;
  c.robot.mass_kg = r.uniform(1, 30);
  c.robot.yaw_inertia_kg_m2 = r.uniform(0.5, 10);
  c.robot.friction_v_n_s_per_m = friction ? r.uniform(0, 3) : 0.0;
  c.robot.friction_w_n_m_s = friction ? r.uniform(0, 3) : 0.0;
  c.params.model_friction = friction;
  c.params.kp = random_spd2(r);
  Mat4 g;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) g(i, j) = r.uniform(-1, 1);
  c.params.gamma = g * g.transpose() + 0.3 * Mat4::Identity();
  const double pa = r.uniform(0.5, 3), pb = r.uniform(0.5, 3);
  c.params.p = Vec4(pa, pa, pb, 1.0).asDiagonal();
  const double om = r.uniform(0.5, 5);
  c.params.e.setZero();
  c.params.e.topLeftCorner<3, 3>() << 0, om, 0, -om, 0, 0, 0, 0, -r.uniform(0, 1);  // PE + E^T P <= 0
  c.params.f.setZero();
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 3; ++j) c.params.f(i, j) = r.uniform(-1.5, 1.5);
  if (q == 4) {
    c.params.internal_model_size = 4;
    c.params.p(3, 3) = r.uniform(0.5, 3);
    c.params.e(3, 3) = -r.uniform(0, 1);
    for (int i = 0; i < 2; ++i) c.params.f(i, 3) = r.uniform(-1.5, 1.5);
  }
  c.x2 = {r.uniform(-3, 3), r.uniform(-2, 2)};
  c.cmd = {r.uniform(-3, 3), r.uniform(-2, 2), r.uniform(-5, 5), r.uniform(-5, 5)};
  const int np = friction ? 4 : 2;
  c.theta_hat = Vec4::Zero();
  for (int i = 0; i < np; ++i) c.theta_hat(i) = r.uniform(-20, 20);
  c.tau_m_hat = Vec4(r.uniform(-10, 10), r.uniform(-10, 10), r.uniform(-10, 10), 0.0);
  c.tau_m = Vec4(r.uniform(-10, 10), r.uniform(-10, 10), r.uniform(-10, 10), 0.0);
  if (q == 4) {
    c.tau_m_hat(3) = r.uniform(-10, 10);
    c.tau_m(3) = r.uniform(-10, 10);
  }
  c.tau_l = Vec2(r.uniform(-5, 5), r.uniform(-5, 5));
  return c;
}

// dV/dt computed from the closed-loop rates, minus the claimed closed form
double lyapunov_residual(const Case& c, const TorqueOutput& out) {
  const int np = c.params.num_params();
  const Vec4 theta(c.robot.mass_kg, c.robot.yaw_inertia_kg_m2, c.robot.friction_v_n_s_per_m,
                   c.robot.friction_w_n_m_s);
  const Mat2 mbar = Vec2(c.robot.mass_kg, c.robot.yaw_inertia_kg_m2).asDiagonal();
  const Vec2 e(c.x2.v - c.cmd.v, c.x2.w - c.cmd.w);
  const Vec2 tau_d = c.tau_l + c.params.f * c.tau_m;
  const Vec2 x2_dot = velocity_rate(c.robot, c.x2, out.tau_bar, tau_d);
  const Vec2 e_dot = x2_dot - Vec2(c.cmd.v_dot, c.cmd.w_dot);
  Vec4 th_err = c.theta_hat - theta;
  th_err.tail(4 - np).setZero();
  Mat4 g = Mat4::Zero();
  g.topLeftCorner(np, np) = c.params.gamma.topLeftCorner(np, np);
  const Vec4 tm_err = c.tau_m_hat - c.tau_m;
  const Vec4 tau_m_dot = c.params.e * c.tau_m;
  const double v_dot = e.dot(mbar * e_dot) + th_err.dot(g * out.theta_hat_dot) +
                       tm_err.dot(c.params.p * (out.tau_m_hat_dot - tau_m_dot));
  const Mat4 sym = c.params.p * c.params.e + c.params.e.transpose() * c.params.p;
  const double claimed = -e.dot(c.params.kp * e) + e.dot(c.tau_l) + 0.5 * tm_err.dot(sym * tm_err);
  return v_dot - claimed;
}

}  // namespace

TEST(AdaptiveTorque, LyapunovIdentityIsExactAtRandomStates) {
  test::Rng rng(20);
  for (int q : {3, 4}) {
    for (bool friction : {false, true}) {
      for (int i = 0; i < 500; ++i) {
        const Case c = random_case(rng, friction, q);
        const AdaptiveTorqueController ctl(c.params);
        TorqueOutput out;
        ctl.compute(c.x2, c.cmd, c.theta_hat, c.tau_m_hat, out);
        EXPECT_NEAR(lyapunov_residual(c, out), 0.0, 1e-9)
            << "q " << q << " friction " << friction << " i " << i;
        if (q == 3) {
          EXPECT_EQ(out.tau_m_hat_dot(3), 0.0);  // the padded slot stays put
        }
      }
    }
  }
}

// flipping a sign in (18), (19) or (20) must break the identity
TEST(AdaptiveTorque, LyapunovIdentityCatchesEverySignFlip) {
  using Mutant = std::function<void(const Case&, const AdaptiveTorqueController&, TorqueOutput&)>;
  const std::vector<std::pair<const char*, Mutant>> mutants = {
      {"(18) sign of Y Theta_hat",
       [](const Case& c, const AdaptiveTorqueController& k, TorqueOutput& o) {
         o.tau_bar -= 2 * k.regressor(c.x2, c.cmd) * c.theta_hat;
       }},
      {"(18) sign of F tau_m_hat",
       [](const Case& c, const AdaptiveTorqueController&, TorqueOutput& o) {
         o.tau_bar += 2 * c.params.f * c.tau_m_hat;
       }},
      {"(18) sign of K_p e",
       [](const Case& c, const AdaptiveTorqueController&, TorqueOutput& o) {
         o.tau_bar += 2 * c.params.kp * Vec2(c.x2.v - c.cmd.v, c.x2.w - c.cmd.w);
       }},
      {"(19) sign of the parameter rate",
       [](const Case&, const AdaptiveTorqueController&, TorqueOutput& o) {
         o.theta_hat_dot = -o.theta_hat_dot;
       }},
      {"(20) sign of P^-1 F^T e",
       [](const Case& c, const AdaptiveTorqueController&, TorqueOutput& o) {
         const Vec2 e(c.x2.v - c.cmd.v, c.x2.w - c.cmd.w);
         o.tau_m_hat_dot -= 2 * c.params.p.inverse() * c.params.f.transpose() * e;
       }},
      {"(20) sign of E tau_m_hat",
       [](const Case& c, const AdaptiveTorqueController&, TorqueOutput& o) {
         o.tau_m_hat_dot -= 2 * c.params.e * c.tau_m_hat;
       }},
  };
  test::Rng rng(21);
  for (const auto& [name, mutate] : mutants) {
    int caught = 0;
    for (int i = 0; i < 50; ++i) {
      const Case c = random_case(rng, i % 2 == 1, i % 4 < 2 ? 3 : 4);
      const AdaptiveTorqueController ctl(c.params);
      TorqueOutput out;
      ctl.compute(c.x2, c.cmd, c.theta_hat, c.tau_m_hat, out);
      mutate(c, ctl, out);
      if (std::abs(lyapunov_residual(c, out)) > 1e-6) ++caught;
    }
    EXPECT_GE(caught, 45) << name;
  }
}

// V is non-increasing on every smooth piece. Across a breakpoint x2* jumps with v_r, w_r, so
// e and V jump; those grid intervals are skipped (and counted).
TEST(AdaptiveTorque, LyapunovFunctionNeverIncreasesAlongARunWithoutTauL) {
  for (const char* name : {"parallel", "circle", "garage"}) {
    Scenario sc = test::builtin(name);
    sc.disturbance.transient_gain = 0.0;  // tau_l = 0
    sc.integrator.rtol = sc.integrator.atol = 1e-11;
    const SimResult res = simulate(sc);
    ASSERT_EQ(res.summary.status, Status::kOk);
    const Disturbance dist{sc.disturbance};
    const auto& tc = sc.torque_controller;
    const Vec2 theta(sc.robot.mass_kg, sc.robot.yaw_inertia_kg_m2);
    const Reference ref = sc.reference.build();
    double prev = std::numeric_limits<double>::infinity();
    double first = 0, t_prev = -1;
    std::size_t skipped = 0;
    for (const TraceRow& row : res.trace) {
      const Vec2 e(row.x2.v - row.cmd.v, row.x2.w - row.cmd.w);
      const Vec2 th = row.theta_hat.head<2>() - theta;
      const Vec4 tm = row.tau_m_hat - Vec4(dist.tau_m(row.t)(0), dist.tau_m(row.t)(1),
                                           dist.tau_m(row.t)(2), 0.0);
      const double v = 0.5 * (sc.robot.mass_kg * e(0) * e(0) +
                              sc.robot.yaw_inertia_kg_m2 * e(1) * e(1)) +
                       0.5 * th.dot(tc.gamma.topLeftCorner<2, 2>() * th) +
                       0.5 * tm.dot(tc.p * tm);
      if (row.t == 0) first = v;
      bool jump = false;
      for (double b : ref.breakpoints()) jump = jump || (b > t_prev && b <= row.t + 1e-12);
      if (jump) ++skipped;
      else EXPECT_LE(v, prev + 1e-7 * first) << name << " t=" << row.t;
      prev = v;
      t_prev = row.t;
    }
    EXPECT_LT(prev, first) << name;
    EXPECT_EQ(skipped, ref.breakpoints().size()) << name;
  }
}

TEST(AdaptiveTorque, NonAdaptiveBaselineKeepsEstimatesAndIgnoresDisturbanceModel) {
  AdaptiveTorqueParams p;
  p.adaptive = false;
  p.theta_hat0 = Vec4(8, 4, 0, 0);
  const AdaptiveTorqueController ctl(p);
  TorqueOutput out;
  const VelocityCommand cmd{1.0, 0.5, 2.0, -1.0};
  ctl.compute({0.5, 0.2}, cmd, p.theta_hat0, Vec4(1, 2, 3, 0), out);
  EXPECT_DOUBLE_EQ(out.tau_bar(0), 8 * 2.0 - 10 * (0.5 - 1.0));
  EXPECT_DOUBLE_EQ(out.tau_bar(1), 4 * -1.0 - 8 * (0.2 - 0.5));
  EXPECT_EQ(out.theta_hat_dot, Vec4::Zero());
  EXPECT_EQ(out.tau_m_hat_dot, Vec4::Zero());
}

TEST(AdaptiveTorque, PaperExampleRegressorIsDiagonal) {
  const AdaptiveTorqueController ctl(AdaptiveTorqueParams{});
  const Mat24 y = ctl.regressor({1.0, 2.0}, {0, 0, 3.0, 4.0});
  Mat24 want = Mat24::Zero();
  want(0, 0) = 3.0;
  want(1, 1) = 4.0;
  EXPECT_EQ(y, want);
}

TEST(AdaptiveTorque, RejectsBadGainsWithExactMessages) {
  AdaptiveTorqueParams p;
  p.kp(1, 1) = -8;
  try {
    AdaptiveTorqueController c(p);
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_STREQ(e.what(),
                 "torque_controller.kp: [[10, 0], [0, -8]]: must be positive definite (smallest "
                 "eigenvalue -8)");
  }
  p = {};
  p.e(2, 2) = 0.5;  // P E + E^T P has eigenvalue +1
  try {
    AdaptiveTorqueController c(p);
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_STREQ(e.what(),
                 "torque_controller.e: [[0, 3, 0], [-3, 0, 0], [0, 0, 0.5]]: P E + E^T P must be "
                 "negative semidefinite (largest eigenvalue 1)");
  }
  p = {};
  p.e(0, 1) = 1001;  // a wrong sign of the bound would reject the paper's 3
  p.e(1, 0) = -1001;
  try {
    AdaptiveTorqueController c(p);
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_STREQ(e.what(),
                 "torque_controller.e: [[0, 1001, 0], [-1001, 0, 0], [0, 0, 0]]: entries must be "
                 "within +/- 1000 1/s (the integrator resolves the internal model's fastest mode)");
  }
  p.e(0, 1) = 1000;
  p.e(1, 0) = -1000;
  EXPECT_NO_THROW(AdaptiveTorqueController{p});
  p = {};
  p.gamma(0, 1) = 0.5;
  EXPECT_THROW(AdaptiveTorqueController{p}, InvalidInput);  // not symmetric
}

// The disturbance frequency is bounded (the property test's seed 8 case 320: 1e6 rad/s took
// 17 s of CPU on a 60 s circle); the bound itself and its negative are accepted.
TEST(Disturbance, FrequencyBeyondTheLimitIsRejected) {
  DisturbanceParams d;
  for (double w : {1000.0, -1000.0, 3.0}) {
    d.frequency_rad_per_s = w;
    EXPECT_NO_THROW(d.validate()) << w;
  }
  for (double w : {1e6, -1000.5}) {
    d.frequency_rad_per_s = w;
    try {
      d.validate();
      FAIL() << w;
    } catch (const InvalidInput& e) {
      EXPECT_EQ(std::string(e.what()), "disturbance.frequency_rad_per_s: " + format_number(w) +
                                           ": must be within +/- 1000 rad/s (the integrator "
                                           "resolves every period)");
    }
  }
}

TEST(Disturbance, PaperExampleAndInternalModel) {
  const Disturbance d{DisturbanceParams{}};
  for (double t : {0.0, 0.4, 1.7, 9.0}) {
    const Vec2 td = d.tau_bar_d(t);
    EXPECT_NEAR(td(0), 10 + std::sin(3 * t) + 10 * std::exp(-t) * std::sin(t), 1e-12);
    EXPECT_NEAR(td(1), 10 + std::cos(3 * t) + 10 * std::exp(-t * t), 1e-12);
    // d tau_m / dt = E tau_m
    const double h = 1e-6;
    const Vec3 rate = (d.tau_m(t + h) - d.tau_m(t - h)) / (2 * h);
    EXPECT_LT((rate - d.p.internal_model_e() * d.tau_m(t)).norm(), 1e-7);
    EXPECT_LT((td - d.tau_l(t) - DisturbanceParams::internal_model_f() * d.tau_m(t)).norm(), 1e-12);
  }
  EXPECT_EQ(d.tau_m(0.0), Vec3(0, 1, 10));
  DisturbanceParams off;
  off.enabled = false;
  EXPECT_EQ(Disturbance{off}.tau_bar_d(1.0), Vec2::Zero());
}

// --- parameter projection (docs/derivation.md section 11) --------------------------------------

namespace {

// a random case with projection: Gamma decoupled in M and I, a box around the true (M, I), and
// estimates inside, on a face or beyond it, coordinate by coordinate
Case random_projected_case(test::Rng& r, bool friction) {
  Case c = random_case(r, friction);
  Mat4 g = c.params.gamma;
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 4; ++j)
      if (i != j) g(i, j) = g(j, i) = 0.0;
  c.params.gamma = g;
  c.params.projection = true;
  const double m = c.robot.mass_kg, in = c.robot.yaw_inertia_kg_m2;
  c.params.projection_mass_kg = Vec2(m - r.uniform(0.1, 5), m + r.uniform(0.1, 5));
  c.params.projection_yaw_inertia_kg_m2 = Vec2(in - r.uniform(0.1, 2), in + r.uniform(0.1, 2));
  c.params.theta_hat0 = Vec4::Zero();
  c.params.theta_hat0(0) = m;  // inside the box, as validate() requires
  c.params.theta_hat0(1) = in;
  const Vec2 lo(c.params.projection_mass_kg(0), c.params.projection_yaw_inertia_kg_m2(0));
  const Vec2 hi(c.params.projection_mass_kg(1), c.params.projection_yaw_inertia_kg_m2(1));
  for (int k = 0; k < 2; ++k) {
    switch (static_cast<int>(r.uniform(0, 5))) {
      case 0: c.theta_hat(k) = r.uniform(lo(k), hi(k)); break;
      case 1: c.theta_hat(k) = lo(k); break;
      case 2: c.theta_hat(k) = hi(k); break;
      case 3: c.theta_hat(k) = lo(k) - r.uniform(0, 1e-3); break;  // integrator overshoot
      default: c.theta_hat(k) = hi(k) + r.uniform(0, 1e-3); break;
    }
  }
  return c;
}

// raw (unprojected) rate (19), computed here
Vec4 raw_rate(const Case& c, const AdaptiveTorqueController& k) {
  const int np = c.params.num_params();
  const Vec2 e(c.x2.v - c.cmd.v, c.x2.w - c.cmd.w);
  Vec4 raw = Vec4::Zero();
  raw.head(np) = -c.params.gamma.topLeftCorner(np, np).inverse() *
                 (k.regressor(c.x2, c.cmd).transpose() * e).head(np);
  return raw;
}

}  // namespace

// With projection, dV/dt <= -e^T K_p e + e^T tau_l + 1/2 tau~^T (PE + E^T P) tau~, with
// equality when no face is active; the surplus is Theta~^T Gamma (proj - raw) <= 0.
TEST(AdaptiveTorque, ProjectedLyapunovInequalityAtRandomStatesIncludingTheBoundary) {
  test::Rng rng(22);
  int active = 0;
  for (bool friction : {false, true}) {
    for (int i = 0; i < 1000; ++i) {
      const Case c = random_projected_case(rng, friction);
      const AdaptiveTorqueController ctl(c.params);
      TorqueOutput out;
      ctl.compute(c.x2, c.cmd, c.theta_hat, c.tau_m_hat, out);
      const double res = lyapunov_residual(c, out);
      const Vec4 raw = raw_rate(c, ctl);
      Vec4 th_err = c.theta_hat - Vec4(c.robot.mass_kg, c.robot.yaw_inertia_kg_m2,
                                       c.robot.friction_v_n_s_per_m, c.robot.friction_w_n_m_s);
      th_err.tail(4 - c.params.num_params()).setZero();
      const double surplus = th_err.dot(c.params.gamma * (out.theta_hat_dot - raw));
      EXPECT_LE(surplus, 1e-12) << i;
      EXPECT_NEAR(res, surplus, 1e-8) << i;
      EXPECT_LE(res, 1e-8) << "friction " << friction << " i " << i;
      if ((out.theta_hat_dot - raw).norm() > 0.0) {
        ++active;
        EXPECT_LT(res, 0.0) << i;
      } else {
        EXPECT_NEAR(res, 0.0, 1e-8) << i;
      }
      // only outward rates on active faces are removed
      for (int k = 0; k < 2; ++k) {
        if (out.theta_hat_dot(k) != raw(k)) {
          EXPECT_EQ(out.theta_hat_dot(k), 0.0);
          const double lo =
              k == 0 ? c.params.projection_mass_kg(0) : c.params.projection_yaw_inertia_kg_m2(0);
          const double hi =
              k == 0 ? c.params.projection_mass_kg(1) : c.params.projection_yaw_inertia_kg_m2(1);
          EXPECT_TRUE((c.theta_hat(k) >= hi && raw(k) > 0) || (c.theta_hat(k) <= lo && raw(k) < 0));
        }
      }
    }
  }
  EXPECT_GT(active, 500);  // the boundary cases do exercise the projection
}

// projecting the wrong way (removing the inward rate on a face) breaks the inequality
TEST(AdaptiveTorque, ProjectionOnTheWrongSideBreaksTheInequality) {
  test::Rng rng(23);
  int caught = 0, tried = 0;
  for (int i = 0; i < 5000 && tried < 200; ++i) {
    Case c = random_projected_case(rng, false);
    const AdaptiveTorqueController ctl(c.params);
    TorqueOutput out;
    ctl.compute(c.x2, c.cmd, c.theta_hat, c.tau_m_hat, out);
    const Vec4 raw = raw_rate(c, ctl);
    if (out.theta_hat_dot != raw) continue;  // a correct projection would mask the mutant
    bool mutated = false;
    for (int k = 0; k < 2; ++k) {
      const double lo =
          k == 0 ? c.params.projection_mass_kg(0) : c.params.projection_yaw_inertia_kg_m2(0);
      const double hi =
          k == 0 ? c.params.projection_mass_kg(1) : c.params.projection_yaw_inertia_kg_m2(1);
      if ((c.theta_hat(k) >= hi && raw(k) < 0) || (c.theta_hat(k) <= lo && raw(k) > 0)) {
        out.theta_hat_dot(k) = 0.0;  // the mutant: clip the inward rate
        mutated = true;
      }
    }
    if (!mutated) continue;
    ++tried;
    if (lyapunov_residual(c, out) > 1e-9) ++caught;
  }
  EXPECT_GT(tried, 100);
  EXPECT_EQ(caught, tried);
}

TEST(AdaptiveTorque, ClampToBoxAndBandwidthGains) {
  AdaptiveTorqueParams p;
  p.projection = true;
  p.projection_mass_kg = Vec2(0, 20);
  p.projection_yaw_inertia_kg_m2 = Vec2(0, 8);
  const AdaptiveTorqueController ctl(p);
  Vec4 th(25, -1, 0, 0);
  ctl.clamp_to_box(th);
  EXPECT_EQ(th, Vec4(20, 0, 0, 0));
  th = Vec4(5, 3, 0, 0);
  ctl.clamp_to_box(th);
  EXPECT_EQ(th, Vec4(5, 3, 0, 0));
  // K_p = omega diag(M_nominal, I_nominal) in (18), by hand
  AdaptiveTorqueParams b;
  b.bandwidth_rad_per_s = 4.0;
  b.nominal_mass_kg = 12.0;
  b.nominal_yaw_inertia_kg_m2 = 3.0;
  const AdaptiveTorqueController k(b);
  TorqueOutput out;
  const VelocityCommand cmd{1.0, 0.5, 2.0, -1.0};
  const Vec4 theta_hat(8, 4, 0, 0);
  const Vec4 tm(1, 2, 3, 0);
  k.compute({0.5, 0.2}, cmd, theta_hat, tm, out);
  EXPECT_DOUBLE_EQ(out.tau_bar(0), 8 * 2.0 - (1 + 3) - 4.0 * 12.0 * (0.5 - 1.0));
  EXPECT_DOUBLE_EQ(out.tau_bar(1), 4 * -1.0 - (2 + 3) - 4.0 * 3.0 * (0.2 - 0.5));
}
