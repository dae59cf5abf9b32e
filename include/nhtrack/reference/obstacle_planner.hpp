// A manoeuvre around obstacles (issue 18). When the exact shortest Reeds-Shepp (Dubins) path
// from start to goal is valid (below), it is the plan: the optimum, with no sampling. Otherwise
// OMPL's asymptotically optimal RRT* (or Informed RRT*) in the Reeds-Shepp state space (Dubins
// when the manoeuvre is forward-only), then a deterministic shortcut, then the Reeds-Shepp
// (Dubins) segments between the kept states. In the Reeds-Shepp space the tree is rooted at the
// goal and the path found is driven backwards (segments reversed, lengths negated: a path from
// the goal to the start, run the other way, is a path from the start to the goal of the same
// length), because the goal is the narrow end of a parking problem.
//
// Validity. A pose q = (x, y, theta) is valid when, for every obstacle O_i,
//   dist(F(q), O_i) >= c     (c = reference.min_clearance_m [m]; with c = 0: F(q) and O_i
//                             neither overlap nor touch)
// with F(q) the footprint placed at q (collision.hpp's place, polygon_distance). So the
// footprint inflated by c (its Minkowski sum with a disc of radius c) stays clear.
//
// Motion resolution. A motion is checked at poses spaced by d of path length [m]; a point of F
// at distance r_F from the axle then moves by at most d (1 + r_F / rho) between two checks
// (rho the turning radius). d is chosen so that this is at most
//   delta = min(0.01 m, w_min / 2)
// with w_min the width of the thinnest obstacle (the smallest width of its convex hull), i.e.
//   d = delta / (1 + r_F / rho)   (with the default robot and rho = 0.3 m: 4.2 mm).
// The timed plan is checked again, over its segments, at the same spacing.
//
// State space bounds: the box around the start and goal positions and every obstacle vertex,
// grown on each side by the margin 2 rho + r_F + c [m]; headings are unbounded (SO(2)).
//
// Determinism. One fixed seed (kSeed): ompl::RNG::setSeed(kSeed) is called once per process
// before the first planner exists, and every random generator the plan uses (the planner's
// and the state sampler's) is reseeded with setLocalSeed(kSeed) for each plan, so the same
// inputs give the same plan in one process (a sweep, Python) and across processes. The
// planner stops after a number of iterations, not after a time: at the first iteration n1
// with an exact solution plus kRefineIterations, or at kMaxIterations. The time
// budget (reference.plan_time_budget_s, CPU time of the planning thread, 5 s by default) is
// only a safety cap: hitting it is an error.
// Nearest neighbours: exact, by the path length L(a, b) >= |p_a - p_b| (the Euclidean distance
// of the positions bounds any path's length from below): candidates in order of |p_a - p_b|,
// L computed while it can still win; ties broken by insertion order (GNAT, OMPL's default,
// draws random pivots, and its linear structures compute L for every state: 94 % of the time).
//
// Errors (InvalidInput, exit 2): the start or goal footprint within c of obstacles[i] (field
// obstacles[i]); no exact solution in kMaxIterations (field reference.goal, naming the first
// obstacle that the obstacle-free path meets, or else the one nearest to the segment from the
// start to the goal); the time budget reached (field reference.plan_time_budget_s).
#pragma once

#include <array>
#include <string>
#include <vector>

#include "nhtrack/model/footprint.hpp"

namespace nhtrack {

struct ManeuverSpec;

// What a plan must avoid: the footprint (convex, robot frame) and the obstacles (world frame).
struct PlanningSpace {
  Polygon2 footprint;
  std::vector<Polygon2> obstacles;
  bool operator==(const PlanningSpace&) const = default;
};

// A planner segment: kind +1 left, 0 straight, -1 right; signed length [m] (< 0: reverse).
struct ManeuverPiece {
  int kind = 0;
  double signed_length_m = 0.0;
};

struct ObstaclePlanStats {
  unsigned iterations = 0;          // planner iterations run
  unsigned first_solution_iteration = 0;
  double planner_length_m = 0.0;    // the planner's path length, before the shortcut
  double length_m = 0.0;            // after it
  double seconds = 0.0;             // CPU time of the plan [s] (not part of the result)
};

constexpr unsigned kObstaclePlanSeed = 42;
constexpr unsigned kRefineIterations = 500;
constexpr unsigned kMaxIterations = 4000;

// The segments from `start` to spec.goal around space.obstacles. Memoised per process (the
// same inputs return the same segments without planning again). Throws InvalidInput.
std::vector<ManeuverPiece> plan_around_obstacles(const ManeuverSpec& spec,
                                                 const std::array<double, 3>& start,
                                                 const PlanningSpace& space,
                                                 const std::string& field,
                                                 ObstaclePlanStats* stats = nullptr);

// Forgets the memoised plans (tests: plan again in the same process).
void clear_obstacle_plan_memo();

// The width of the convex hull of p: the smallest distance between two parallel lines that
// enclose it [m].
double polygon_width_m(const Polygon2& p);

}  // namespace nhtrack
