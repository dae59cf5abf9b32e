// The footprint along a run against obstacles (issue 18): swept collision and clearance.
//
// Shapes are polygons in the plane [m]. The footprint F is convex, in the robot frame
// (footprint.hpp); obstacles are simple polygons, convex or not (not self-intersecting; see
// simple_polygon_error). F(q) is F placed at the pose q = (x, y, theta):
// p_world = (x, y) + Rot(theta) p.
//
// Sweep between two consecutive grid poses q0, q1 (add_pose): the motion is taken as the
// linear interpolation of (x, y, theta), cut into m = max(1, ceil(|theta1 - theta0| / 0.01))
// sub-steps; each sub-step's swept area is covered by the convex hull of F at its two end poses.
// The hull misses only what a vertex at distance rho from the axle sweeps outside its chord
// while turning by at most 0.01 rad, rho (0.01)^2 / 8 (6e-6 m at rho = 0.5 m), and the true path
// differs from the interpolated one by the arc's sagitta kappa (v dt)^2 / 8 (2e-6 m at
// kappa = 1 /m, v = 0.4 m/s, dt = 10 ms): an obstacle thicker than these cannot slip between
// two grid points, however far apart they are.
// Contact time: in the first sub-step [s_a, s_b] whose hull meets an obstacle, the smallest s
// with hull(F(q(s_a)), F(q(s))) meeting it, by bisection to 1e-12 of the grid step (the hull
// grows with s for a translation, nearly so within 0.01 rad of turn); the time is
// t0 + s (t1 - t0), s in [0, 1] along the step. Exact (to the interpolation) for a translation;
// with a turn it can be early by up to one sub-step (the hull bridges the sub-step's two end
// poses), never late by more than the sweep error above.
// Clearance: min over grid poses and obstacles of the distance between F(q) and the obstacle
// (0 when they overlap); between grid points it can be lower by at most the distance a point of
// F moves in one grid step.
#pragma once

#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "nhtrack/core/types.hpp"
#include "nhtrack/model/footprint.hpp"
#include "nhtrack/model/polygon.hpp"

namespace nhtrack {

class CollisionChecker {
 public:
  // footprint convex, obstacles simple (callers validate)
  CollisionChecker(Polygon2 footprint, std::vector<Polygon2> obstacles);

  bool empty() const { return obstacles_.empty(); }
  const std::vector<Polygon2>& obstacles() const { return obstacles_; }
  // the next grid pose (t increasing)
  void add_pose(double t, const Pose& q);

  double min_clearance_m() const { return min_clearance_; }
  // first contact [s], NaN if none; which obstacle (index) it was
  double collided_at_s() const { return collided_at_; }
  int collided_with() const { return collided_with_; }

 private:
  // index of the first obstacle the hull of F(a), F(b) meets, or -1
  int hull_hits(const Pose& a, const Pose& b) const;

  Polygon2 footprint_;
  std::vector<Polygon2> obstacles_;
  bool has_prev_ = false;
  double t_prev_ = 0.0;
  Pose prev_;
  double min_clearance_ = std::numeric_limits<double>::infinity();
  double collided_at_ = std::numeric_limits<double>::quiet_NaN();
  int collided_with_ = -1;
};

}  // namespace nhtrack
