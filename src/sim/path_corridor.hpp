// Corridor and swing of a run whose reference stops (issue 18).
//
// Corridor: the largest distance of the robot's true position p(t) from the planned path
// while the reference moves, max over output-grid points t <= t_rest of
//   d(t) = min over s in [0, t_rest] of |p(t) - p_r(s)|,
// the distance to the nearest point of the whole path (not to the reference point at the same
// time, which is the tracking error). The path is the polyline through the reference positions
// p_r(s_k), s_k = k h, k = 0..N, s_N = t_rest, with h = t_rest / N and
//   N = ceil(t_rest / 1 ms), at most 200 000 (h = 1 ms for a rest time up to 200 s).
// Accuracy: a chord of the curve of length L <= v_max h deviates from the arc by at most its
// sagitta kappa L^2 / 8; with a manoeuvre's v_max = 0.4 m/s and kappa <= 1 /m (turning radius
// 1 m) at h = 1 ms this is 2e-8 m, and the polyline distance d_poly satisfies
// d - kappa (v_max h)^2 / 8 <= d_poly <= d. Each query is exact for the polyline: segments are
// grouped in blocks of 32 with a bounding box; a block is skipped when the distance to its box
// is not below the best distance so far (branch and bound), which starts from the segment that
// was nearest at the previous query.
//
// Swing: the largest heading excursion after the stop, max over output-grid points
// t >= t_rest of |wrap(theta(t) - theta_goal)| [rad], theta_goal = theta_r(t_rest).
// Both are NaN when the reference never stops (t_rest = +inf).
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "nhtrack/core/types.hpp"
#include "nhtrack/reference/reference.hpp"

namespace nhtrack::detail {

class PathCorridor {
 public:
  explicit PathCorridor(const Reference& ref) : rest_s_(ref.rest_time_s()) {
    if (!std::isfinite(rest_s_)) return;
    goal_theta_ = ref.sample(rest_s_).theta;
    const double n_real = std::ceil(rest_s_ / 1e-3 - 1e-9);
    const long n = std::clamp(static_cast<long>(n_real), 1L, 200'000L);
    xs_.reserve(static_cast<std::size_t>(n) + 1);
    ys_.reserve(static_cast<std::size_t>(n) + 1);
    for (long k = 0; k <= n; ++k) {
      const double s = k == n ? rest_s_ : rest_s_ * static_cast<double>(k) / static_cast<double>(n);
      const ReferenceSample r = ref.sample(s);
      xs_.push_back(r.x);
      ys_.push_back(r.y);
    }
    // bounding boxes of blocks of kBlock segments (segment i joins points i and i + 1)
    const std::size_t segs = xs_.size() - 1;
    for (std::size_t b = 0; b < segs; b += kBlock) {
      const std::size_t e = std::min(segs, b + kBlock);
      Box box{xs_[b], xs_[b], ys_[b], ys_[b]};
      for (std::size_t i = b; i <= e; ++i) {
        box.x0 = std::min(box.x0, xs_[i]);
        box.x1 = std::max(box.x1, xs_[i]);
        box.y0 = std::min(box.y0, ys_[i]);
        box.y1 = std::max(box.y1, ys_[i]);
      }
      boxes_.push_back(box);
    }
    max_path_m_ = 0.0;
    max_swing_rad_ = 0.0;
  }

  bool stops() const { return std::isfinite(rest_s_); }

  // an output-grid point of the true pose (x, y, theta) at time t
  void add(double t, double x, double y, double theta) {
    if (!stops()) return;
    if (t <= rest_s_ + 1e-12) max_path_m_ = std::max(max_path_m_, distance(x, y));
    if (t >= rest_s_ - 1e-12)
      max_swing_rad_ = std::max(max_swing_rad_, std::abs(wrap_angle(theta - goal_theta_)));
  }

  double max_path_distance_m() const { return max_path_m_; }
  double max_heading_excursion_rad() const { return max_swing_rad_; }

  // distance from (x, y) to the polyline
  double distance(double x, double y) {
    double best2 = segment_d2(last_seg_, x, y);
    std::size_t best_i = last_seg_;
    for (std::size_t b = 0; b < boxes_.size(); ++b) {
      const Box& bx = boxes_[b];
      const double dx = std::max({bx.x0 - x, 0.0, x - bx.x1});
      const double dy = std::max({bx.y0 - y, 0.0, y - bx.y1});
      if (dx * dx + dy * dy >= best2) continue;
      const std::size_t e = std::min(xs_.size() - 1, (b + 1) * kBlock);
      for (std::size_t i = b * kBlock; i < e; ++i) {
        const double d2 = segment_d2(i, x, y);
        if (d2 < best2) {
          best2 = d2;
          best_i = i;
        }
      }
    }
    last_seg_ = best_i;
    return std::sqrt(best2);
  }

 private:
  static constexpr std::size_t kBlock = 32;
  struct Box {
    double x0, x1, y0, y1;
  };

  // squared distance from (x, y) to segment i
  double segment_d2(std::size_t i, double x, double y) const {
    const double ax = xs_[i], ay = ys_[i];
    const double ux = xs_[i + 1] - ax, uy = ys_[i + 1] - ay;
    const double len2 = ux * ux + uy * uy;
    double u = len2 > 0.0 ? ((x - ax) * ux + (y - ay) * uy) / len2 : 0.0;
    u = std::clamp(u, 0.0, 1.0);
    const double ex = x - ax - u * ux, ey = y - ay - u * uy;
    return ex * ex + ey * ey;
  }

  double rest_s_;
  double goal_theta_ = 0.0;
  std::vector<double> xs_, ys_;
  std::vector<Box> boxes_;
  std::size_t last_seg_ = 0;
  double max_path_m_ = std::numeric_limits<double>::quiet_NaN();
  double max_swing_rad_ = std::numeric_limits<double>::quiet_NaN();
};

}  // namespace nhtrack::detail
