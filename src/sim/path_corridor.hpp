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
// 1 m) at h = 1 ms this is 2e-8 m. The polyline and the curve are within that of each other
// (Hausdorff distance), so the polyline distance d_poly satisfies
// |d_poly - d| <= kappa (v_max h)^2 / 8. (Not d_poly <= d, as this said before issue 32: from
// the convex side of an arc the chords are farther than the arc, d_poly > d.) Each query is
// exact for the polyline.
//
// Search (issue 32), O(1) amortised per output sample. The segments are grouped in blocks of
// 32. Block j lies within r_j of its chord C_j (the segment from its first vertex to its last;
// r_j is the largest distance of its vertices from C_j, and the r_j-neighbourhood of a segment
// is convex, so it holds the block's segments too): its segments are at least
// b_j(p) = max(0, dist(p, C_j) - r_j) from p. On a smooth path r_j is the sagitta of 32 ms of
// it (2.5e-5 m for kappa = 0.2 /m at 1 m/s); at a cusp it is larger, and still a bound.
// Each block keeps a lower bound l_j = b_j(q_j) - (D - D_j), where q_j is the query point at
// which b_j was last computed and D is the distance travelled by the query point over all
// queries so far (D_j its value then): b_j(p) >= b_j(q_j) - |p - q_j| >= l_j by the triangle
// inequality. The blocks sit in a min-heap on key_j = b_j(q_j) + D_j, so that l_j = key_j - D.
// A query starts from the segment nearest at the previous query (the upper bound d*), then
// takes blocks off the heap while key_j < d* + D + eps (eps = 1e-9 m, far above the rounding
// of D and of b_j): it recomputes b_j, scans the block's segments when b_j < d* + eps (d*
// falls as it goes), and puts the block back with its new key. A block left on the heap has
// l_j >= d* + eps, so none of its segments is nearer: the result is the polyline's minimum
// however far the robot jumps. A block at distance R comes off the heap again only once the
// robot has travelled R - d*: with the robot moving a few mm per output sample, a query
// touches the blocks near the nearest point and those whose bound is within a step of d*.
// Only the maximum of d(t) is kept, so add() first takes an upper bound u >= d(t): the
// distance to the nearer of the two segments at the vertex found by descending from the last
// one along the path while the next vertex is nearer (at most 256 vertices each way; squared
// distances to vertices, no division, so that following the robot over the ~10 vertices it
// passes per output sample costs a few instructions each). When u <= the maximum so far, d(t)
// cannot raise it and the search is skipped; the maximum is the same number as with every
// d(t) computed (any segment's distance is an upper bound, and the search is exact).
// Building the polyline takes one primitive_position (one sincos for `parallel`) per vertex;
// it is built once per reference and shared by the runs that follow it (corridor_path.hpp).
//
// Swing: the largest heading excursion after the stop, max over output-grid points
// t >= t_rest of |wrap(theta(t) - theta_goal)| [rad], theta_goal = theta_r(t_rest).
// Both are NaN when the reference never stops (t_rest = +inf).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "nhtrack/core/types.hpp"
#include "corridor_path.hpp"
#include "nhtrack/reference/reference.hpp"

namespace nhtrack::detail {

class PathCorridor {
 public:
  explicit PathCorridor(const Reference& ref) : rest_s_(ref.rest_time_s()) {
    if (!std::isfinite(rest_s_)) return;
    goal_theta_ = ref.sample(rest_s_).theta;
    path_ = corridor_path(ref, rest_s_);
    heap_.reserve(path_->blocks.size());
    popped_.reserve(path_->blocks.size());  // no allocation while the run steps
    for (std::size_t b = 0; b < path_->blocks.size(); ++b)  // key -inf: looked at by the first query
      heap_.push_back({-std::numeric_limits<double>::infinity(), static_cast<std::uint32_t>(b)});
    max_path_m_ = 0.0;
    max_swing_rad_ = 0.0;
  }

  bool stops() const { return std::isfinite(rest_s_); }

  // an output-grid point of the true pose (x, y, theta) at time t
  void add(double t, double x, double y, double theta) {
    if (!stops()) return;
    // d(t) <= near_bound(x, y): the exact search only when that can raise the maximum
    if (t <= rest_s_ + 1e-12 && !(near_bound(x, y) <= max_path_m_))
      max_path_m_ = std::max(max_path_m_, distance(x, y));
    if (t >= rest_s_ - 1e-12)
      max_swing_rad_ = std::max(max_swing_rad_, std::abs(wrap_angle(theta - goal_theta_)));
  }

  double max_path_distance_m() const { return max_path_m_; }
  double max_heading_excursion_rad() const { return max_swing_rad_; }

  // distance from (x, y) to the polyline [m]
  double distance(double x, double y) {
    if (has_last_) travel_m_ += std::hypot(x - last_x_, y - last_y_);
    has_last_ = true;
    last_x_ = x;
    last_y_ = y;
    double best2 = segment_d2(last_seg_, x, y);
    double best = std::sqrt(best2);
    std::size_t best_i = last_seg_;
    popped_.clear();
    while (!heap_.empty() && heap_.front().key < best + travel_m_ + kSlack_m) {
      std::pop_heap(heap_.begin(), heap_.end(), Later{});
      const Entry e = heap_.back();
      heap_.pop_back();
      const CorridorPath::Block& bl = path_->blocks[e.block];
      const std::vector<double>&xs = path_->xs, &ys = path_->ys;
      const double bound_m = std::max(
          0.0, std::sqrt(CorridorPath::point_segment_d2(xs[bl.first], ys[bl.first], xs[bl.last],
                                                        ys[bl.last], x, y)) -
                   bl.radius_m);
      if (bound_m < best + kSlack_m) {
        for (std::size_t i = bl.first; i < bl.last; ++i) {
          const double d2 = segment_d2(i, x, y);
          if (d2 < best2) {
            best2 = d2;
            best_i = i;
          }
        }
        best = std::sqrt(best2);
      }
      popped_.push_back({bound_m + travel_m_, e.block});
    }
    for (const Entry& e : popped_) {
      heap_.push_back(e);
      std::push_heap(heap_.begin(), heap_.end(), Later{});
    }
    last_seg_ = best_i;
    last_vertex_ = best_i;
    return best;
  }

 private:
  static constexpr std::size_t kWindow = 256;  // segments: 0.256 s of path
  static constexpr double kSlack_m = 1e-9;  // eps above
  struct Entry {
    double key;  // l_j + D [m] when l_j was computed
    std::uint32_t block;
  };
  struct Later {  // min-heap on key
    bool operator()(const Entry& a, const Entry& b) const { return a.key > b.key; }
  };

  // an upper bound on distance(x, y) [m]: the distance to the nearer segment at the vertex
  // reached by descending from the last one to a neighbour while that is nearer, at most
  // kWindow steps each way (it follows a robot that moves along the path); that segment
  // becomes the start of the exact search
  double near_bound(double x, double y) {
    const std::vector<double>&xs = path_->xs, &ys = path_->ys;
    const std::size_t nv = xs.size();  // >= 2
    const auto vertex_d2 = [&](std::size_t i) {
      const double dx = xs[i] - x, dy = ys[i] - y;
      return dx * dx + dy * dy;
    };
    std::size_t v = last_vertex_;
    double best2 = vertex_d2(v);
    for (std::size_t k = 0; k < kWindow && v + 1 < nv; ++k) {
      const double d2 = vertex_d2(v + 1);
      if (!(d2 < best2)) break;
      best2 = d2;
      ++v;
    }
    for (std::size_t k = 0; k < kWindow && v > 0; ++k) {
      const double d2 = vertex_d2(v - 1);
      if (!(d2 < best2)) break;
      best2 = d2;
      --v;
    }
    last_vertex_ = v;
    // the segments v - 1 and v that exist (segment i joins vertices i and i + 1)
    last_seg_ = v + 1 < nv ? v : v - 1;
    double seg2 = segment_d2(last_seg_, x, y);
    if (v > 0 && v + 1 < nv) {
      const double d2 = segment_d2(v - 1, x, y);
      if (d2 < seg2) {
        seg2 = d2;
        last_seg_ = v - 1;
      }
    }
    return std::sqrt(seg2);
  }

  // squared distance from (x, y) to segment i
  double segment_d2(std::size_t i, double x, double y) const {
    const std::vector<double>&xs = path_->xs, &ys = path_->ys;
    return CorridorPath::point_segment_d2(xs[i], ys[i], xs[i + 1], ys[i + 1], x, y);
  }

  double rest_s_;
  double goal_theta_ = 0.0;
  std::shared_ptr<const CorridorPath> path_;  // the polyline (corridor_path.hpp)
  std::vector<Entry> heap_, popped_;
  std::size_t last_seg_ = 0;     // the segment nearest at the last query (or near it)
  std::size_t last_vertex_ = 0;  // where near_bound's descent starts
  double travel_m_ = 0.0;  // D
  bool has_last_ = false;
  double last_x_ = 0.0, last_y_ = 0.0;
  double max_path_m_ = std::numeric_limits<double>::quiet_NaN();
  double max_swing_rad_ = std::numeric_limits<double>::quiet_NaN();
};

}  // namespace nhtrack::detail
