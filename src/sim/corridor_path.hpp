// The corridor's polyline and its blocks (path_corridor.hpp has the definitions), built once
// per reference and shared by the runs that follow the same one: a sweep's runs usually differ
// in the robot, the controller or the start, not in the path, and building the polyline (one
// primitive_position per millisecond of path, 15 709 vertices for `parallel`) cost as much as
// a fifth of such a run.
//
// corridor_path(ref) returns the polyline of the last kMemo references it built for whose
// pieces are the same as ref's: the same kinds, durations and parameters bit for bit, and for
// the kinds that share their data (expression, samples, waypoints, maneuver) the same object.
// A memo entry holds a copy of the pieces, so an object it names stays alive and its address
// cannot be reused by another. Equal pieces give the same vertices: they are functions of the
// pieces alone (rest time, piece starts, primitive_position). Thread-safe (a mutex around the
// memo; the build runs outside it). At most kMemo polylines are kept, each at most 200 001
// vertices (3.2 MB), until the process ends.
#pragma once

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <memory>
#include <mutex>
#include <span>
#include <type_traits>
#include <variant>
#include <vector>

#include "nhtrack/reference/reference.hpp"

namespace nhtrack::detail {

struct CorridorPath {
  static constexpr std::size_t kBlock = 32;  // segments per block
  // segments first..last-1: within radius_m of the chord from vertex first to vertex last
  struct Block {
    std::size_t first, last;
    double radius_m;
  };
  std::vector<double> xs, ys;  // vertices [m]
  std::vector<Block> blocks;

  // squared distance from (x, y) to the segment from (ax, ay) to (bx, by) [m^2]
  static double point_segment_d2(double ax, double ay, double bx, double by, double x, double y) {
    const double ux = bx - ax, uy = by - ay;
    const double len2 = ux * ux + uy * uy;
    double u = len2 > 0.0 ? ((x - ax) * ux + (y - ay) * uy) / len2 : 0.0;
    u = std::clamp(u, 0.0, 1.0);
    const double ex = x - ax - u * ux, ey = y - ay - u * uy;
    return ex * ex + ey * ey;
  }

  // the vertices p_r(s_k) and the blocks of a reference that rests at rest_s (finite)
  static std::shared_ptr<const CorridorPath> build(const Reference& ref, double rest_s) {
    auto p = std::make_shared<CorridorPath>();
    const double n_real = std::ceil(rest_s / 1e-3 - 1e-9);
    const long n = std::clamp(static_cast<long>(n_real), 1L, 200'000L);
    p->xs.resize(static_cast<std::size_t>(n) + 1);
    p->ys.resize(static_cast<std::size_t>(n) + 1);
    // ref.sample(s) at s_k, with the pieces walked in order (the piece that starts at s_k is
    // the one used, as in Reference::piece_at)
    std::size_t piece = 0;
    for (long k = 0; k <= n; ++k) {
      const double s = k == n ? rest_s : rest_s * static_cast<double>(k) / static_cast<double>(n);
      while (piece + 1 < ref.num_pieces() && ref.piece_start(piece + 1) <= s) ++piece;
      const auto i = static_cast<std::size_t>(k);
      primitive_position(ref.pieces()[piece].shape, s - ref.piece_start(piece), p->xs[i], p->ys[i]);
    }
    // the capsules of blocks of kBlock segments (segment i joins points i and i + 1)
    const std::size_t segs = p->xs.size() - 1;
    const std::vector<double>&xs = p->xs, &ys = p->ys;
    for (std::size_t b = 0; b < segs; b += kBlock) {
      const std::size_t e = std::min(segs, b + kBlock);
      double r2 = 0.0;
      for (std::size_t i = b + 1; i < e; ++i)
        r2 = std::max(r2, point_segment_d2(xs[b], ys[b], xs[e], ys[e], xs[i], ys[i]));
      p->blocks.push_back({b, e, std::sqrt(r2)});
    }
    return p;
  }
};

inline bool same_bits(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}

// the same primitive: kind, parameters bit for bit, shared data by identity
inline bool same_shape(const Primitive& a, const Primitive& b) {
  if (a.index() != b.index()) return false;
  return std::visit(
      [&b](const auto& x) {
        using T = std::decay_t<decltype(x)>;
        const T& y = std::get<T>(b);
        if constexpr (std::is_same_v<T, LinePrimitive>) {
          return same_bits(x.x0_m, y.x0_m) && same_bits(x.y0_m, y.y0_m) &&
                 same_bits(x.heading_rad, y.heading_rad) && same_bits(x.speed_m_per_s, y.speed_m_per_s);
        } else if constexpr (std::is_same_v<T, ArcPrimitive>) {
          return same_bits(x.center_x_m, y.center_x_m) && same_bits(x.center_y_m, y.center_y_m) &&
                 same_bits(x.radius_m, y.radius_m) && same_bits(x.speed_m_per_s, y.speed_m_per_s) &&
                 x.ccw == y.ccw && same_bits(x.theta0_rad, y.theta0_rad);
        } else if constexpr (std::is_same_v<T, TurnPrimitive>) {
          return same_bits(x.x0_m, y.x0_m) && same_bits(x.y0_m, y.y0_m) &&
                 same_bits(x.theta0_rad, y.theta0_rad) && same_bits(x.rate_rad_per_s, y.rate_rad_per_s);
        } else if constexpr (std::is_same_v<T, HoldPrimitive>) {
          return same_bits(x.x_m, y.x_m) && same_bits(x.y_m, y.y_m) && same_bits(x.theta_rad, y.theta_rad);
        } else if constexpr (std::is_same_v<T, ParallelPrimitive>) {
          return same_bits(x.a_m, y.a_m) && same_bits(x.b_m, y.b_m) &&
                 same_bits(x.c_rad_per_s, y.c_rad_per_s);
        } else if constexpr (std::is_same_v<T, ExpressionPrimitive>) {
          return x.curve == y.curve && same_bits(x.theta_offset_rad, y.theta_offset_rad);
        } else if constexpr (std::is_same_v<T, SamplesPrimitive>) {
          return x.curve == y.curve && x.part == y.part && same_bits(x.theta_offset_rad, y.theta_offset_rad);
        } else if constexpr (std::is_same_v<T, WaypointsPrimitive>) {
          return x.path == y.path && same_bits(x.theta_offset_rad, y.theta_offset_rad);
        } else {
          static_assert(std::is_same_v<T, ManeuverPrimitive>, "a primitive kind without a comparison");
          return x.plan == y.plan && x.stretch == y.stretch && x.segment == y.segment &&
                 same_bits(x.tau0_s, y.tau0_s);
        }
      },
      a);
}

inline bool same_pieces(std::span<const Piece> a, std::span<const Piece> b) {
  if (a.size() != b.size()) return false;
  for (std::size_t k = 0; k < a.size(); ++k)
    if (!(k + 1 == a.size() || same_bits(a[k].duration_s, b[k].duration_s)) ||
        !same_shape(a[k].shape, b[k].shape))
      return false;
  return true;
}

// the polyline of ref (rest time rest_s, finite), from the memo or built
inline std::shared_ptr<const CorridorPath> corridor_path(const Reference& ref, double rest_s) {
  constexpr std::size_t kMemo = 4;
  struct Entry {
    std::vector<Piece> pieces;
    std::shared_ptr<const CorridorPath> path;
  };
  static std::mutex mu;
  static std::vector<Entry> memo;  // most recent first
  const auto find = [&]() -> std::shared_ptr<const CorridorPath> {
    for (std::size_t i = 0; i < memo.size(); ++i)
      if (same_pieces(memo[i].pieces, ref.pieces())) {
        std::rotate(memo.begin(), memo.begin() + static_cast<std::ptrdiff_t>(i),
                    memo.begin() + static_cast<std::ptrdiff_t>(i) + 1);
        return memo.front().path;
      }
    return nullptr;
  };
  {
    const std::lock_guard<std::mutex> lock(mu);
    if (auto p = find()) return p;
  }
  auto built = CorridorPath::build(ref, rest_s);
  const std::lock_guard<std::mutex> lock(mu);
  if (auto p = find()) return p;  // another thread built it meanwhile
  memo.insert(memo.begin(), Entry{std::vector<Piece>(ref.pieces().begin(), ref.pieces().end()), built});
  if (memo.size() > kMemo) memo.pop_back();
  return built;
}

}  // namespace nhtrack::detail
