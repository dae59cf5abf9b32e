#include "nhtrack/model/polygon.hpp"

#include <algorithm>
#include <cmath>

namespace nhtrack {
namespace {

double cross(const Point2& o, const Point2& a, const Point2& b) {
  return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
}

// closed segments [a, b] and [c, d] share a point
bool segments_intersect(const Point2& a, const Point2& b, const Point2& c, const Point2& d) {
  const double d1 = cross(c, d, a), d2 = cross(c, d, b), d3 = cross(a, b, c), d4 = cross(a, b, d);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0)))
    return true;
  auto on = [](const Point2& p, const Point2& q, const Point2& r) {  // r on [p, q], collinear
    return std::min(p[0], q[0]) <= r[0] && r[0] <= std::max(p[0], q[0]) &&
           std::min(p[1], q[1]) <= r[1] && r[1] <= std::max(p[1], q[1]);
  };
  return (d1 == 0 && on(c, d, a)) || (d2 == 0 && on(c, d, b)) || (d3 == 0 && on(a, b, c)) ||
         (d4 == 0 && on(a, b, d));
}

double point_segment_distance(const Point2& p, const Point2& a, const Point2& b) {
  const double ux = b[0] - a[0], uy = b[1] - a[1];
  const double len2 = ux * ux + uy * uy;
  const double u = len2 > 0 ? std::clamp(((p[0] - a[0]) * ux + (p[1] - a[1]) * uy) / len2, 0.0, 1.0) : 0.0;
  return std::hypot(p[0] - a[0] - u * ux, p[1] - a[1] - u * uy);
}

// p strictly or on the boundary inside polygon (even-odd ray crossing; the boundary is caught
// by the edge tests of the callers)
bool inside(const Point2& p, const Polygon2& poly) {
  bool in = false;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const Point2 &a = poly[i], &b = poly[j];
    if ((a[1] > p[1]) != (b[1] > p[1]) &&
        p[0] < (b[0] - a[0]) * (p[1] - a[1]) / (b[1] - a[1]) + a[0])
      in = !in;
  }
  return in;
}

bool edges_cross(const Polygon2& a, const Polygon2& b) {
  for (std::size_t i = 0; i < a.size(); ++i)
    for (std::size_t j = 0; j < b.size(); ++j)
      if (segments_intersect(a[i], a[(i + 1) % a.size()], b[j], b[(j + 1) % b.size()])) return true;
  return false;
}

}  // namespace

bool polygons_intersect(const Polygon2& a, const Polygon2& b) {
  if (a.empty() || b.empty()) return false;
  return edges_cross(a, b) || inside(a[0], b) || inside(b[0], a);
}

double polygon_distance(const Polygon2& a, const Polygon2& b) {
  if (polygons_intersect(a, b)) return 0.0;
  double d = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < a.size(); ++i)
    for (std::size_t j = 0; j < b.size(); ++j) {
      d = std::min(d, point_segment_distance(a[i], b[j], b[(j + 1) % b.size()]));
      d = std::min(d, point_segment_distance(b[j], a[i], a[(i + 1) % a.size()]));
    }
  return d;
}

std::string simple_polygon_error(const Polygon2& p) {
  if (p.size() < 3) return "needs at least 3 points";
  for (const Point2& q : p)
    if (!std::isfinite(q[0]) || !std::isfinite(q[1])) return "points must be finite";
  double area2 = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) area2 += cross({0, 0}, p[i], p[(i + 1) % p.size()]);
  if (!(std::abs(area2) > 0.0)) return "has zero area";
  const std::size_t n = p.size();
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) {
      // adjacent edges share a vertex; the pair (0, n - 1) is adjacent too
      if (j == i + 1 || (i == 0 && j == n - 1)) continue;
      if (segments_intersect(p[i], p[(i + 1) % n], p[j], p[(j + 1) % n]))
        return "edges " + std::to_string(i) + " and " + std::to_string(j) +
               " cross (the polygon must not intersect itself)";
    }
  return {};
}

bool is_convex(const Polygon2& p) {
  bool pos = false, neg = false;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double c = cross(p[i], p[(i + 1) % p.size()], p[(i + 2) % p.size()]);
    pos |= c > 0;
    neg |= c < 0;
  }
  return !(pos && neg);
}

Polygon2 place(const Polygon2& f, const Pose& q) {
  const double c = std::cos(q.theta), s = std::sin(q.theta);
  Polygon2 out;
  out.reserve(f.size());
  for (const Point2& p : f) out.push_back({q.x + c * p[0] - s * p[1], q.y + s * p[0] + c * p[1]});
  return out;
}

}  // namespace nhtrack
