// Footprint against obstacles (issue 18): swept contact times and clearances against closed
// forms, thin obstacles between grid points, polygon rules.
#include <gtest/gtest.h>

#include <cmath>

#include "nhtrack/io/output.hpp"
#include "nhtrack/io/scenario_io.hpp"
#include "nhtrack/model/footprint.hpp"
#include "nhtrack/sim/collision.hpp"
#include "nhtrack/sim/simulator.hpp"
#include "test_util.hpp"

namespace nhtrack {
namespace {

// the paper's robot: r = 0.1 m, R = 0.25 m
Polygon2 paper_footprint() { return default_footprint(0.1, 0.25); }

Polygon2 box(double x0, double x1, double y0, double y1) {
  return {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
}

TEST(Footprint, DefaultIsTheHullOfTheDrawnChassisAndWheels) {
  // chassis x in [-0.2, 0.2], |y| <= 0.23; wheels x in [-0.1, 0.1], |y| in [0.23, 0.27]
  const Polygon2 f = paper_footprint();
  ASSERT_EQ(f.size(), 8u);
  EXPECT_TRUE(is_convex(f));
  double x_max = -1, y_max = -1;
  for (const Point2& p : f) {
    x_max = std::max(x_max, p[0]);
    y_max = std::max(y_max, p[1]);
  }
  EXPECT_NEAR(x_max, 0.2, 1e-15);
  EXPECT_NEAR(y_max, 0.27, 1e-15);
  // counter-clockwise: positive area
  double a2 = 0;
  for (std::size_t i = 0; i < f.size(); ++i)
    a2 += f[i][0] * f[(i + 1) % f.size()][1] - f[(i + 1) % f.size()][0] * f[i][1];
  // 0.4 x 0.46 chassis + 2 wheels 0.2 x 0.04 less nothing (the hull's corners add two triangles
  // on each side: 0.1 x 0.04 / 2 each)
  EXPECT_NEAR(0.5 * a2, 0.4 * 0.46 + 2 * 0.2 * 0.04 + 4 * 0.5 * 0.1 * 0.04, 1e-12);
}

TEST(Collision, DrivingIntoABoxHitsWhenTheFrontReachesIt) {
  // 1 m/s along x, grid 10 ms; the box's near face at x = 1: the front (x = 0.2) reaches it at
  // t = 0.8 s
  CollisionChecker c(paper_footprint(), {box(1.0, 1.5, -0.5, 0.5)});
  for (int k = 0; k <= 200; ++k) c.add_pose(0.01 * k, Pose{0.01 * k, 0.0, 0.0});
  EXPECT_NEAR(c.collided_at_s(), 0.8, 1e-9);
  EXPECT_EQ(c.collided_with(), 0);
  EXPECT_EQ(c.min_clearance_m(), 0.0);
}

TEST(Collision, ThinObstacleBetweenTwoGridPointsIsCaught) {
  // grid points 0.5 m apart: the footprint covers x in [-0.2, 0.2] at t = 0 and [0.3, 0.7] at
  // t = 0.5 s; a 1 mm wall at x in [0.25, 0.251] lies in neither. Contact: t = 0.05 s.
  const Polygon2 wall = box(0.25, 0.251, -1.0, 1.0);
  const Polygon2 f = paper_footprint();
  EXPECT_FALSE(polygons_intersect(place(f, Pose{0, 0, 0}), wall));
  EXPECT_FALSE(polygons_intersect(place(f, Pose{0.5, 0, 0}), wall));
  CollisionChecker c(f, {wall});
  c.add_pose(0.0, Pose{0, 0, 0});
  c.add_pose(0.5, Pose{0.5, 0, 0});
  EXPECT_NEAR(c.collided_at_s(), 0.05, 1e-9);
  EXPECT_NEAR(c.min_clearance_m(), 0.049, 1e-12);  // at the grid poses: 0.3 - 0.251
}

TEST(Collision, RotationInPlaceSweepsWhatNeitherEndPoseCovers) {
  // a 2 um square centred at radius 0.29 m, polar angle 100 deg; the robot turns from 0 to
  // pi/2 in 1 s about the axle. Neither end pose covers it, nor their convex hull (its top is
  // y = 0.27). In the robot frame the point turns back from 100 deg; it meets the hull edge
  // 0.4 x + y = 0.31 (from (0.1, 0.27) to (0.2, 0.23)) at alpha = atan2(1, 0.4) -
  // acos(d / rho), d = 0.31 / sqrt(1.16): at theta = 100 deg - alpha. The point approaches
  // the edge slowly (at rho omega sin(acos(d / rho)) = 0.12 rho omega), where the hull's
  // bridges between the two end poses of a sub-step can touch it early.
  const double rho = 0.29, phi = 100.0 * kPi / 180.0, h = 1e-6;
  const double px = rho * std::cos(phi), py = rho * std::sin(phi);
  const Polygon2 dot = box(px - h, px + h, py - h, py + h);
  const Polygon2 f = paper_footprint();
  EXPECT_FALSE(polygons_intersect(place(f, Pose{0, 0, 0}), dot));
  EXPECT_FALSE(polygons_intersect(place(f, Pose{0, 0, kPi / 2}), dot));
  CollisionChecker c(f, {dot});
  c.add_pose(0.0, Pose{0, 0, 0});
  c.add_pose(1.0, Pose{0, 0, kPi / 2});
  const double alpha = std::atan2(1.0, 0.4) - std::acos(0.31 / std::sqrt(1.16) / rho);
  const double t = (phi - alpha) / (kPi / 2);
  ASSERT_FALSE(std::isnan(c.collided_at_s()));
  EXPECT_NEAR(t, 0.4313, 1e-4);  // 38.8 deg of the 90
  // within one sub-step (0.01 rad of turn) before the true contact, never after it
  EXPECT_LE(c.collided_at_s(), t + 1e-6);
  EXPECT_GE(c.collided_at_s(), t - 0.01 / (kPi / 2));
}

TEST(Collision, ClearRunReportsTheClosedFormClearance) {
  // driving along x past a box 0.5 m to the left: the footprint's side (y = 0.27, the wheels)
  // is 0.23 m from it; a box ahead-left of the end pose is farther
  CollisionChecker c(paper_footprint(), {box(1.0, 2.0, 0.5, 0.7), box(5.0, 6.0, 2.0, 3.0)});
  for (int k = 0; k <= 300; ++k) c.add_pose(0.01 * k, Pose{0.01 * k, 0.0, 0.0});
  EXPECT_TRUE(std::isnan(c.collided_at_s()));
  EXPECT_NEAR(c.min_clearance_m(), 0.5 - 0.27, 1e-12);
}

TEST(Collision, PolygonRules) {
  EXPECT_EQ(simple_polygon_error(box(0, 1, 0, 1)), "");
  // a non-convex L is accepted
  const Polygon2 ell = {{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}};
  EXPECT_EQ(simple_polygon_error(ell), "");
  EXPECT_FALSE(is_convex(ell));
  // a bow tie is not
  EXPECT_NE(simple_polygon_error({{0, 0}, {2, 2}, {2, 0}, {0, 1}}).find("cross"), std::string::npos);
  EXPECT_EQ(simple_polygon_error({{0, 0}, {1, 1}}), "needs at least 3 points");
  EXPECT_EQ(simple_polygon_error({{0, 0}, {1, 1}, {2, 2}}), "has zero area");
  // the L's notch: a footprint there is clear of it, at the closed-form distance
  const Polygon2 in_notch = box(1.2, 1.5, 1.2, 1.5);
  EXPECT_FALSE(polygons_intersect(in_notch, ell));
  EXPECT_NEAR(polygon_distance(in_notch, ell), 0.2, 1e-12);
}

// the robot on a straight reference at 0.5 m/s along x, started on it at its speed, no
// disturbance: it stays on it (checked from the trace), so its front (x = 0.2 m ahead of the
// axle) is at 0.2 + 0.5 t
Scenario straight_run(double rate_hz, double output_dt_s, double duration_s) {
  Scenario sc;
  sc.name = "obstacle";
  sc.reference.kind = ReferenceKind::kLine;
  sc.reference.line = LinePrimitive{0, 0, 0, 0.5};
  sc.initial_state = {0, 0, 0, 0.5, 0};
  sc.disturbance.enabled = false;
  sc.duration_s = duration_s;
  sc.output_dt_s = output_dt_s;
  sc.control.rate_hz = rate_hz;
  return sc;
}

ObstacleSpec rect(double cx, double cy, double l, double w) {
  ObstacleSpec o;
  o.center_x_m = cx;
  o.center_y_m = cy;
  o.length_m = l;
  o.width_m = w;
  return o;
}

void expect_on_the_line(const SimResult& r) {
  for (const TraceRow& row : r.trace) {
    ASSERT_NEAR(row.pose.x, 0.5 * row.t, 1e-9) << row.t;
    ASSERT_NEAR(row.pose.y, 0.0, 1e-9) << row.t;
  }
}

TEST(Collision, LineIntoABoxIsCollidedWhenTheFrontReachesIt) {
  for (double rate : {0.0, 100.0}) {
    // the box's near face at x = 2: contact at (2 - 0.2) / 0.5 = 3.6 s
    Scenario sc = straight_run(rate, 0.01, 6.0);
    sc.obstacles = {rect(2.5, 0.0, 1.0, 1.0)};
    const SimResult r = simulate(sc);
    expect_on_the_line(r);
    EXPECT_EQ(r.summary.outcome, Outcome::kCollided) << rate;
    EXPECT_NEAR(r.summary.collided_at_s, 3.6, 1e-8) << rate;
    EXPECT_EQ(r.summary.collided_with, 0);
    EXPECT_EQ(r.summary.min_clearance_m, 0.0);
    const std::string j = summary_json(r.summary);
    EXPECT_NE(j.find("\"outcome\": \"collided\""), std::string::npos);
    EXPECT_NE(j.find("\"collided_at_s\": 3."), std::string::npos);  // 3.6 to 1e-8 (above)
    EXPECT_EQ(outcome_line(r.summary), "obstacle: collided: the footprint met obstacles[0] at t = 3.6 s");
  }
}

TEST(Collision, ThinWallBetweenTwoGridPointsOfARunIsCaught) {
  // grid points 1 s (0.5 m) apart, the footprint 0.4 m long: a 1 mm wall at x in
  // [0.25, 0.251] is in no grid pose's footprint; contact at (0.25 - 0.2) / 0.5 = 0.1 s
  Scenario sc = straight_run(0.0, 1.0, 3.0);
  ObstacleSpec wall;
  wall.rectangle = false;
  wall.points = {{0.25, -1}, {0.251, -1}, {0.251, 1}, {0.25, 1}};
  sc.obstacles = {wall};
  const SimResult r = simulate(sc);
  expect_on_the_line(r);
  EXPECT_EQ(r.summary.outcome, Outcome::kCollided);
  EXPECT_NEAR(r.summary.collided_at_s, 0.1, 1e-8);
}

TEST(Collision, ClearRunHasTheClosedFormClearanceAndNoCollision) {
  // a box beside the path, 0.5 m to the left: the wheels' outer side is at y = 0.27
  Scenario sc = straight_run(0.0, 0.01, 6.0);
  sc.obstacles = {rect(2.0, 0.6, 2.0, 0.2)};
  const SimResult r = simulate(sc);
  expect_on_the_line(r);
  EXPECT_NE(r.summary.outcome, Outcome::kCollided);
  EXPECT_TRUE(std::isnan(r.summary.collided_at_s));
  EXPECT_NEAR(r.summary.min_clearance_m, 0.23, 1e-9);
  EXPECT_NE(summary_json(r.summary).find("\"collided_at_s\": null"), std::string::npos);
  // a rectangular footprint 1.2 m wide reaches 0.6 m to the left: it touches the box
  sc.footprint = {{-0.3, -0.6}, {0.3, -0.6}, {0.3, 0.6}, {-0.3, 0.6}};
  EXPECT_EQ(simulate(sc, {false}).summary.outcome, Outcome::kCollided);
  // without obstacles the keys are absent
  EXPECT_EQ(summary_json(simulate(straight_run(0.0, 0.01, 1.0), {false}).summary).find("min_clearance_m"),
            std::string::npos);
}

const char* kBase =
    "duration_s: 2\n"
    "reference: {type: circle}\n"
    "initial_state: {x_m: 0, y_m: 0, theta_rad: 0, v_m_per_s: 0, w_rad_per_s: 0}\n";

std::string error_of(const std::string& extra) {
  return test::invalid_input_of([&] { load_scenario_text(std::string(kBase) + extra, "s.yaml"); });
}

TEST(Collision, ObstaclesAndFootprintFromYaml) {
  const Scenario sc = load_scenario_text(
      std::string(kBase) +
          "obstacles:\n"
          "  - {center: [1, 2], size: [2, 1], yaw_rad: pi/2}\n"
          "  - {points: [[0, 0], [2, 0], [2, 1], [1, 1], [1, 2], [0, 2]]}\n"
          "robot: {footprint: {size: [0.6, 0.4], center: [0.1, 0]}}\n",
      "s.yaml");
  ASSERT_EQ(sc.obstacles.size(), 2u);
  const Polygon2 p = sc.obstacles[0].polygon();  // 2 long along +y, 1 wide
  EXPECT_NEAR(p[0][0], 1.5, 1e-12);
  EXPECT_NEAR(p[0][1], 1.0, 1e-12);
  EXPECT_NEAR(p[2][0], 0.5, 1e-12);
  EXPECT_NEAR(p[2][1], 3.0, 1e-12);
  EXPECT_EQ(sc.obstacles[1].points.size(), 6u);
  ASSERT_EQ(sc.footprint.size(), 4u);
  EXPECT_DOUBLE_EQ(sc.footprint[0][0], -0.2);
  EXPECT_DOUBLE_EQ(sc.footprint[2][0], 0.4);
  // nhtrack show round-trips them
  const Scenario back = load_scenario_text(scenario_to_yaml(sc), "shown.yaml");
  ASSERT_EQ(back.obstacles.size(), 2u);
  EXPECT_TRUE(back.obstacles[0].rectangle);
  EXPECT_DOUBLE_EQ(back.obstacles[0].yaw_rad, kPi / 2);
  EXPECT_EQ(back.obstacles[1].points, sc.obstacles[1].points);
  EXPECT_EQ(back.footprint, sc.footprint);
  // bad input, located
  EXPECT_EQ(error_of("obstacles:\n  - {points: [[0, 0], [2, 2], [2, 0], [0, 1]]}\n"),
            "s.yaml:5:14: obstacles[0].points: [[0, 0], [2, 2], [2, 0], [0, 1]]: edges 0 and 2 cross "
            "(the polygon must not intersect itself)");
  EXPECT_EQ(error_of("obstacles:\n  - {center: [0, 0], size: [1, -1]}\n"),
            "s.yaml:5:28: obstacles[0].size: [1, -1]: length and width must be finite and > 0");
  EXPECT_EQ(error_of("obstacles:\n  - {size: [1, 1]}\n"),
            "s.yaml:5:5: obstacles[0].center: (missing): is required for a rectangle (or give points)");
  EXPECT_EQ(error_of("robot: {footprint: {points: [[0, 0], [2, 0], [2, 1], [1, 1], [1, 2], [0, 2]]}}\n"),
            "s.yaml:4:29: robot.footprint.points: [[0, 0], [2, 0], [2, 1], [1, 1], [1, 2], [0, 2]]: must "
            "be convex (the swept check covers each step by a convex hull)");
}

}  // namespace
}  // namespace nhtrack
