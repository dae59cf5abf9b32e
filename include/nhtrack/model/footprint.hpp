// The robot's footprint: what the replays draw (replay.html, compare.html, nhtrack animate) and
// the default outline that obstacle checks use (collision.hpp), in the robot's own frame:
// x forward, y to the left, origin at the pose (x, y), the midpoint of the wheel axle (the
// point whose motion the kinematics xdot = v cos(theta), ydot = v sin(theta) describe).
// With r the wheel radius and R the half track (centre to wheel) [m]:
//   wheels   rectangles 2r long (the wheel's diameter) and w = 0.4 r wide, centred on the axle
//            at y = +R (left) and y = -R (right): to scale;
//   chassis  x in [-0.8 R, 0.8 R], |y| <= R - w/2: schematic, since the reduced model (6) has
//            no chassis dimensions;
//   nose     the triangle (0.6 R, 0), (-0.2 R, 0.35 R), (-0.2 R, -0.35 R) marking the heading.
// The outline (default_footprint) is the convex hull of the chassis and the two wheels (the
// nose lies inside the chassis), counter-clockwise. The world pose is
// p_world = (x, y) + Rot(theta) p_robot.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

namespace nhtrack {

using Point2 = std::array<double, 2>;
using Polygon2 = std::vector<Point2>;

struct DrawnFootprint {
  Polygon2 chassis, wheel_left, wheel_right, nose;
};

inline DrawnFootprint drawn_footprint(double r, double R) {
  const double w = 0.4 * r;
  auto rect = [](double x0, double x1, double y0, double y1) {
    return Polygon2{{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
  };
  DrawnFootprint f;
  f.chassis = rect(-0.8 * R, 0.8 * R, -(R - w / 2), R - w / 2);
  f.wheel_left = rect(-r, r, R - w / 2, R + w / 2);
  f.wheel_right = rect(-r, r, -R - w / 2, -R + w / 2);
  f.nose = {{0.6 * R, 0.0}, {-0.2 * R, 0.35 * R}, {-0.2 * R, -0.35 * R}};
  return f;
}

// The radius [m] of the circle about the origin that holds the whole drawn footprint.
inline double drawn_footprint_radius(double r, double R) {
  const double a = std::max(r, 0.8 * R), b = R + 0.2 * r;
  return std::sqrt(a * a + b * b);
}

// Convex hull of a point set, counter-clockwise, without collinear points (Andrew's monotone
// chain).
inline Polygon2 convex_hull(Polygon2 p) {
  std::sort(p.begin(), p.end());
  p.erase(std::unique(p.begin(), p.end()), p.end());
  if (p.size() < 3) return p;
  auto cross = [](const Point2& o, const Point2& a, const Point2& b) {
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
  };
  Polygon2 h(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(h[k - 2], h[k - 1], p[i - 1]) <= 0) --k;
    h[k++] = p[i - 1];
  }
  h.resize(k - 1);
  return h;
}

// The default outline for obstacle checks: the convex hull of the drawn chassis and wheels.
inline Polygon2 default_footprint(double r, double R) {
  const DrawnFootprint f = drawn_footprint(r, R);
  Polygon2 all = f.chassis;
  all.insert(all.end(), f.wheel_left.begin(), f.wheel_left.end());
  all.insert(all.end(), f.wheel_right.begin(), f.wheel_right.end());
  return convex_hull(all);
}

}  // namespace nhtrack
