// Manoeuvres planned around obstacles (issue 18, obstacle_planner.hpp): the plan keeps the
// footprint clear (checked by the swept CollisionChecker, not by the planner's own check), the
// same inputs give the same plan again in one process, the exact path stays without obstacles,
// and the errors name the obstacle.
#include <gtest/gtest.h>

#include <cmath>

#include "nhtrack/core/error.hpp"
#include "nhtrack/reference/obstacle_planner.hpp"
#include "nhtrack/reference/reference.hpp"
#include "nhtrack/sim/collision.hpp"
#include "nhtrack/sim/simulator.hpp"
#include "test_util.hpp"

namespace nhtrack {
namespace {

PlanningSpace space_of(const Scenario& sc) {
  PlanningSpace s;
  s.footprint = sc.footprint_polygon();
  for (const ObstacleSpec& o : sc.obstacles) s.obstacles.push_back(o.polygon());
  return s;
}

std::array<double, 3> start_of(const Scenario& sc) {
  return {sc.initial_state.x_m, sc.initial_state.y_m, sc.initial_state.theta_rad};
}

std::string error_of(const std::function<void()>& f) { return test::invalid_input_of(f); }

TEST(ObstaclePlan, BuiltinsKeepTheClearanceAlongThePlannedPath) {
  for (const char* name : {"park_slot", "park_bay"}) {
    const Scenario sc = test::builtin(name);
    ASSERT_FALSE(sc.obstacles.empty()) << name;
    const Reference ref = sc.build_reference();
    const double rest = ref.rest_time_s();
    ASSERT_TRUE(std::isfinite(rest)) << name;
    // the reference pose every 1 ms, swept (collision.hpp) with the footprint grown by nothing:
    // its clearance must be at least min_clearance_m less the motion between two samples
    CollisionChecker check(sc.footprint_polygon(), space_of(sc).obstacles);
    for (double t = 0.0; t <= rest + 1e-9; t += 1e-3) {
      const ReferenceSample r = ref.sample(t);
      check.add_pose(t, Pose{r.x, r.y, r.theta});
    }
    EXPECT_TRUE(std::isnan(check.collided_at_s())) << name;
    // 1 ms at <= 0.3 m/s moves a footprint point by < 1 mm
    EXPECT_GE(check.min_clearance_m(), sc.reference.maneuver.min_clearance_m - 1e-3) << name;
    // it ends at the goal
    const ReferenceSample e = ref.sample(rest + 1.0);
    const auto& g = sc.reference.maneuver.goal;
    EXPECT_NEAR(e.x, g[0], 1e-6) << name;
    EXPECT_NEAR(e.y, g[1], 1e-6) << name;
    EXPECT_NEAR(std::remainder(e.theta - g[2], 2 * kPi), 0.0, 1e-6) << name;
  }
}

TEST(ObstaclePlan, SamePlanTwiceInOneProcess) {
  const Scenario sc = test::builtin("park_slot");
  ObstaclePlanStats a_stats, b_stats;
  const auto a = plan_around_obstacles(sc.reference.maneuver, start_of(sc), space_of(sc), "reference", &a_stats);
  clear_obstacle_plan_memo();  // plan again, not from the memo
  const auto b = plan_around_obstacles(sc.reference.maneuver, start_of(sc), space_of(sc), "reference", &b_stats);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].kind, b[i].kind) << i;
    EXPECT_EQ(a[i].signed_length_m, b[i].signed_length_m) << i;  // bit for bit
  }
  EXPECT_EQ(a_stats.iterations, b_stats.iterations);
  EXPECT_GT(a_stats.first_solution_iteration, 0u);
  EXPECT_LE(a_stats.length_m, a_stats.planner_length_m + 1e-9);  // the shortcut never lengthens
}

TEST(ObstaclePlan, WithoutObstaclesThePathIsTheExactOne) {
  Scenario sc = test::builtin("park_parallel");
  const auto exact = ManeuverPlan::plan(sc.reference.maneuver, start_of(sc), "reference");
  PlanningSpace none;
  const auto same = ManeuverPlan::plan(sc.reference.maneuver, start_of(sc), "reference", &none);
  EXPECT_EQ(exact->word(), same->word());
  EXPECT_EQ(exact->total_length_m(), same->total_length_m());
  // an obstacle off the exact path: that path is the plan (the optimum), with no sampling
  PlanningSpace far;
  far.footprint = sc.footprint_polygon();
  far.obstacles = {{{10.0, 10.0}, {11.0, 10.0}, {11.0, 11.0}, {10.0, 11.0}}};
  ObstaclePlanStats st;
  const auto pieces = plan_around_obstacles(sc.reference.maneuver, start_of(sc), far, "reference", &st);
  EXPECT_EQ(st.iterations, 0u);
  double len = 0.0;
  for (const ManeuverPiece& p : pieces) len += std::abs(p.signed_length_m);
  EXPECT_NEAR(len, exact->total_length_m(), 1e-12);
  const auto planned = ManeuverPlan::plan(sc.reference.maneuver, start_of(sc), "reference", &far);
  EXPECT_EQ(exact->word(), planned->word());
  // and one on it makes the planner sample, and the plan go around it (longer)
  PlanningSpace on = far;
  const Reference exact_ref = Reference::maneuver(exact);
  const ReferenceSample mid = exact_ref.sample(0.5 * exact_ref.rest_time_s());
  on.obstacles = {{{mid.x - 0.05, mid.y - 0.05}, {mid.x + 0.05, mid.y - 0.05},
                   {mid.x + 0.05, mid.y + 0.05}, {mid.x - 0.05, mid.y + 0.05}}};
  const auto around = plan_around_obstacles(sc.reference.maneuver, start_of(sc), on, "reference", &st);
  EXPECT_GT(st.iterations, 0u);
  EXPECT_GT(st.length_m, exact->total_length_m());
}

TEST(ObstaclePlan, GoalOrStartFootprintOnAnObstacleNamesIt) {
  Scenario sc = test::builtin("park_slot");
  // a gap shorter than the footprint: the box ahead moved 0.3 m back into the slot
  sc.obstacles[1].center_x_m -= 0.3;
  EXPECT_EQ(error_of([&] { sc.build_reference(); }),
            "obstacles[1]: 4 points: overlaps the goal footprint at [0, -0.6, 0] or comes closer "
            "to it than reference.min_clearance_m = 0.05 m");
  sc = test::builtin("park_slot");
  sc.initial_state.y_m = -0.3;  // the start on the box behind the slot
  sc.initial_state.x_m = -0.7;
  EXPECT_EQ(error_of([&] { sc.build_reference(); }).substr(0, 50),
            "obstacles[0]: 4 points: overlaps the start footpri");
}

TEST(ObstaclePlan, BadKeysAreRejected) {
  Scenario sc = test::builtin("park_slot");
  sc.reference.maneuver.min_clearance_m = -0.01;
  EXPECT_EQ(error_of([&] { sc.build_reference(); }),
            "reference.min_clearance_m: -0.01: must be finite and >= 0");
  // an obstacle thinner than 1 mm (a 1e-300 m kerb never finished planning)
  sc = test::builtin("park_slot");
  sc.obstacles[2].width_m = 1e-300;
  EXPECT_EQ(error_of([&] { sc.build_reference(); }),
            "obstacles[2].size: [3, 1e-300]: length and width must be >= 0.001 m (planned motions "
            "are checked at half the thinnest obstacle's width)");
  sc.obstacles[2].width_m = 1e-3;  // the bound itself
  EXPECT_EQ(error_of([&] { sc.build_reference(); }), "(accepted)");
  sc = test::builtin("park_slot");
  sc.obstacles[0].rectangle = false;
  sc.obstacles[0].points = {{0.0, 0.0}, {4.0, 0.0}, {4.0, 1e-4}, {0.0, 1e-4}};
  EXPECT_EQ(error_of([&] { sc.build_reference(); }),
            "obstacles[0].points: 4 points: its width (between the closest two parallel lines "
            "enclosing it) is 1e-04 m; it must be >= 0.001 m (planned motions are checked at half "
            "the thinnest obstacle's width)");
  sc = test::builtin("park_slot");
  sc.reference.maneuver.plan_time_budget_s = 0;
  EXPECT_EQ(error_of([&] { sc.build_reference(); }),
            "reference.plan_time_budget_s: 0: must be finite and > 0");
}

TEST(ObstaclePlan, TheTimeBudgetIsACapThatErrs) {
  Scenario sc = test::builtin("park_bay");
  sc.reference.maneuver.plan_time_budget_s = 1e-6;
  const std::string e = error_of([&] { sc.build_reference(); });
  EXPECT_EQ(e.substr(0, 100).find("reference.plan_time_budget_s: 1e-06: planning around the obstacles took longer"), 0u) << e;
}

TEST(ObstaclePlan, AnEnclosedGoalIsNoPathNamingTheWall) {
  // the goal inside a closed ring (a polygon with a hole cut to a slit 1 mm wide): no path
  Scenario sc = test::builtin("park_bay");
  ObstacleSpec ring;
  ring.rectangle = false;
  ring.points = {{-1.0, -2.0}, {1.0, -2.0}, {1.0, 0.0}, {0.0005, 0.0}, {0.0005, -0.2},
                 {0.6, -0.2}, {0.6, -1.8}, {-0.6, -1.8}, {-0.6, -0.2}, {-0.0005, -0.2},
                 {-0.0005, 0.0}, {-1.0, 0.0}};
  sc.obstacles = {ring};
  const std::string e = error_of([&] { sc.build_reference(); });
  EXPECT_EQ(e, "reference.goal: [0, -1, 1.5707963267948966]: no collision-free path found in " +
                   std::to_string(kMaxIterations) +
                   " planner iterations; obstacles[0] blocks the way (the direct path meets it, "
                   "or it is the nearest)");
}

}  // namespace
}  // namespace nhtrack
