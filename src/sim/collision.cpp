#include "nhtrack/sim/collision.hpp"

#include <algorithm>
#include <cmath>

namespace nhtrack {

CollisionChecker::CollisionChecker(Polygon2 footprint, std::vector<Polygon2> obstacles)
    : footprint_(std::move(footprint)), obstacles_(std::move(obstacles)) {}

int CollisionChecker::hull_hits(const Pose& a, const Pose& b) const {
  Polygon2 pts = place(footprint_, a);
  const Polygon2 pb = place(footprint_, b);
  pts.insert(pts.end(), pb.begin(), pb.end());
  const Polygon2 hull = convex_hull(pts);
  for (std::size_t k = 0; k < obstacles_.size(); ++k)
    if (polygons_intersect(hull, obstacles_[k])) return static_cast<int>(k);
  return -1;
}

void CollisionChecker::add_pose(double t, const Pose& q) {
  if (obstacles_.empty()) return;
  const Polygon2 here = place(footprint_, q);
  for (const Polygon2& o : obstacles_) min_clearance_ = std::min(min_clearance_, polygon_distance(here, o));
  if (!has_prev_) {
    // the start: contact at the first pose
    for (std::size_t k = 0; k < obstacles_.size() && std::isnan(collided_at_); ++k)
      if (polygons_intersect(here, obstacles_[k])) {
        collided_at_ = t;
        collided_with_ = static_cast<int>(k);
      }
  } else if (std::isnan(collided_at_)) {
    // sub-steps of at most 0.01 rad of turn
    const Pose& p = prev_;
    const double dth = q.theta - p.theta;
    const int m = std::max(1, static_cast<int>(std::ceil(std::abs(dth) / 0.01)));
    auto at = [&](double s) {
      return Pose{p.x + s * (q.x - p.x), p.y + s * (q.y - p.y), p.theta + s * dth};
    };
    for (int i = 0; i < m; ++i) {
      const double sa = static_cast<double>(i) / m, sb = static_cast<double>(i + 1) / m;
      const Pose qa = at(sa);
      const int k = hull_hits(qa, at(sb));
      if (k < 0) continue;
      // bisection: the hull of F(qa), F(q(s)) grows with s
      double lo = sa, hi = sb;
      while (hi - lo > 1e-12) {
        const double mid = 0.5 * (lo + hi);
        (hull_hits(qa, at(mid)) >= 0 ? hi : lo) = mid;
      }
      collided_at_ = t_prev_ + hi * (t - t_prev_);
      collided_with_ = hull_hits(qa, at(hi));
      if (collided_with_ < 0) collided_with_ = k;
      break;
    }
  }
  has_prev_ = true;
  t_prev_ = t;
  prev_ = q;
}

}  // namespace nhtrack
