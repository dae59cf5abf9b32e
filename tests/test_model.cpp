#include <gtest/gtest.h>

#include "nhtrack/core/error.hpp"
#include "nhtrack/model/robot.hpp"
#include "test_util.hpp"

using namespace nhtrack;

TEST(WheelMap, RoundTripsBothWays) {
  test::Rng rng(1);
  for (int i = 0; i < 200; ++i) {
    RobotParams p;
    p.wheel_radius_m = rng.uniform(0.02, 0.5);
    p.half_track_m = rng.uniform(0.05, 1.0);
    const Vec2 tau(rng.uniform(-50, 50), rng.uniform(-50, 50));
    const Vec2 back = generalized_from_wheel_torques(p, wheel_torques_from_generalized(p, tau));
    EXPECT_NEAR(back(0), tau(0), 1e-12 * (1 + std::abs(tau(0))));
    EXPECT_NEAR(back(1), tau(1), 1e-12 * (1 + std::abs(tau(1))));
    const WheelTorques w{rng.uniform(-5, 5), rng.uniform(-5, 5)};
    const WheelTorques wb = wheel_torques_from_generalized(p, generalized_from_wheel_torques(p, w));
    EXPECT_NEAR(wb.right_n_m, w.right_n_m, 1e-12);
    EXPECT_NEAR(wb.left_n_m, w.left_n_m, 1e-12);
  }
}

TEST(WheelMap, SignConventionAndValues) {
  RobotParams p;  // r = 0.1, R = 0.25
  // equal torques push forward with no yaw: tau_bar_1 = (1 + 1) / 0.1 = 20 N
  Vec2 g = generalized_from_wheel_torques(p, {1.0, 1.0});
  EXPECT_DOUBLE_EQ(g(0), 20.0);
  EXPECT_DOUBLE_EQ(g(1), 0.0);
  // more torque on the right turns counter-clockwise (w > 0): 0.25 * 2 / 0.1 = 5 N m
  g = generalized_from_wheel_torques(p, {1.0, -1.0});
  EXPECT_DOUBLE_EQ(g(0), 0.0);
  EXPECT_DOUBLE_EQ(g(1), 5.0);
  const WheelTorques w = wheel_torques_from_generalized(p, Vec2(0.0, 5.0));
  EXPECT_DOUBLE_EQ(w.right_n_m, 1.0);
  EXPECT_DOUBLE_EQ(w.left_n_m, -1.0);
}

TEST(Dynamics, VelocityRateIsNewtonWithFriction) {
  RobotParams p;
  p.friction_v_n_s_per_m = 2.0;
  p.friction_w_n_m_s = 0.5;
  const Vec2 a = velocity_rate(p, {3.0, -2.0}, Vec2(40.0, 10.0), Vec2(1.0, -1.0));
  EXPECT_DOUBLE_EQ(a(0), (40.0 + 1.0 - 2.0 * 3.0) / 10.0);
  EXPECT_DOUBLE_EQ(a(1), (10.0 - 1.0 + 0.5 * 2.0) / 5.0);
  const Pose d = pose_rate({0, 0, kPi / 2}, {2.0, 0.3});
  EXPECT_NEAR(d.x, 0.0, 1e-15);
  EXPECT_DOUBLE_EQ(d.y, 2.0);
  EXPECT_DOUBLE_EQ(d.theta, 0.3);
}

TEST(RobotParams, RejectsNonPositiveMass) {
  RobotParams p;
  p.mass_kg = 0.0;
  try {
    p.validate();
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_STREQ(e.what(), "robot.mass_kg: 0: must be finite and > 0");
  }
  p.mass_kg = 1.0;
  p.friction_w_n_m_s = -1.0;
  EXPECT_THROW(p.validate(), InvalidInput);
}

TEST(WrapAngle, MapsIntoHalfOpenInterval) {
  EXPECT_DOUBLE_EQ(wrap_angle(3 * kPi), kPi);
  EXPECT_DOUBLE_EQ(wrap_angle(-kPi), kPi);
  EXPECT_NEAR(wrap_angle(2 * kPi + 0.1), 0.1, 1e-15);
  EXPECT_NEAR(wrap_angle(-0.1 - 4 * kPi), -0.1, 1e-14);
}
