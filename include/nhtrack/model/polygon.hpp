// Polygons in the plane [m] (issue 18): distances, intersection, simplicity, convexity and
// placing a robot-frame outline at a pose. Used by the swept collision check along a run
// (sim/collision.hpp) and by the planner around obstacles (reference/obstacle_planner.hpp), so
// it lives in the model layer below both.
//
// A polygon is its vertices in order (either orientation), closed implicitly. F(q), the
// footprint F placed at the pose q = (x, y, theta): p_world = (x, y) + Rot(theta) p.
#pragma once

#include <string>

#include "nhtrack/core/types.hpp"
#include "nhtrack/model/footprint.hpp"

namespace nhtrack {

// Distance between two closed polygons (0 when they overlap or touch) [m].
double polygon_distance(const Polygon2& a, const Polygon2& b);
// Whether two closed polygons overlap or touch.
bool polygons_intersect(const Polygon2& a, const Polygon2& b);
// Empty when p is a simple polygon with at least 3 vertices and non-zero area; otherwise why not.
std::string simple_polygon_error(const Polygon2& p);
// Whether a polygon is convex (either orientation).
bool is_convex(const Polygon2& p);
// F placed at pose q.
Polygon2 place(const Polygon2& footprint, const Pose& q);

}  // namespace nhtrack
