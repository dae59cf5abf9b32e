// The corridor's search (issue 32): PathCorridor::distance against a brute-force minimum over
// every segment of the polyline of src/sim/path_corridor.hpp (built here from Reference::sample
// with the header's formula for the vertices), on seeded random walks of the query point with
// jumps, on arcs, a turn on the spot, cusps of planned manoeuvres and a sampled path; and
// primitive_position against sample_primitive, bit for bit.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "../src/sim/path_corridor.hpp"
#include "nhtrack/reference/samples.hpp"
#include "test_util.hpp"

namespace nhtrack {
namespace {

using nhtrack::test::kInf;

struct Polyline {
  std::vector<double> x, y;
};

// the vertices p_r(s_k), s_k = k t_rest / N, N = ceil(t_rest / 1 ms) (the header's formula)
Polyline polyline(const Reference& ref) {
  const double rest = ref.rest_time_s();
  const long n = std::clamp(static_cast<long>(std::ceil(rest / 1e-3 - 1e-9)), 1L, 200'000L);
  Polyline p;
  for (long k = 0; k <= n; ++k) {
    const double s = k == n ? rest : rest * static_cast<double>(k) / static_cast<double>(n);
    const ReferenceSample r = ref.sample(s);
    p.x.push_back(r.x);
    p.y.push_back(r.y);
  }
  return p;
}

// min over all segments of the distance from (x, y), each by its closed form
double brute_force(const Polyline& p, double x, double y) {
  double best = kInf;
  for (std::size_t i = 0; i + 1 < p.x.size(); ++i) {
    const double ux = p.x[i + 1] - p.x[i], uy = p.y[i + 1] - p.y[i];
    const double len2 = ux * ux + uy * uy;
    const double u =
        len2 > 0.0 ? std::clamp(((x - p.x[i]) * ux + (y - p.y[i]) * uy) / len2, 0.0, 1.0) : 0.0;
    best = std::min(best, std::hypot(x - p.x[i] - u * ux, y - p.y[i] - u * uy));
  }
  return best;
}

// `queries` points of a random walk: steps of sd 5 mm (a robot near the path, a few mm per
// output sample), and with probability 1/10 a jump to a uniform point of the path's box grown
// by 3 m; starts at a random vertex. Returns the largest |corridor - brute force| [m] over the
// distances, and over the running maximum that add() keeps (it skips the search when a bound
// shows that the maximum cannot rise).
double walk_error(const Reference& ref, unsigned seed, int queries) {
  const Polyline p = polyline(ref);
  const auto [x0, x1] = std::minmax_element(p.x.begin(), p.x.end());
  const auto [y0, y1] = std::minmax_element(p.y.begin(), p.y.end());
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> step(0.0, 5e-3);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const std::size_t start = static_cast<std::size_t>(unit(rng) * static_cast<double>(p.x.size() - 1));
  double x = p.x[start], y = p.y[start];
  detail::PathCorridor c(ref), running(ref);
  double worst = 0.0, max_m = 0.0;
  for (int k = 0; k < queries; ++k) {
    if (unit(rng) < 0.1) {
      x = *x0 - 3.0 + unit(rng) * (*x1 - *x0 + 6.0);
      y = *y0 - 3.0 + unit(rng) * (*y1 - *y0 + 6.0);
    } else {
      x += step(rng);
      y += step(rng);
    }
    const double d = brute_force(p, x, y);
    worst = std::max(worst, std::abs(c.distance(x, y) - d));
    max_m = std::max(max_m, d);
    running.add(0.0, x, y, 0.0);
    worst = std::max(worst, std::abs(running.max_path_distance_m() - max_m));
  }
  return worst;
}

Reference half_circle() {
  const ArcPrimitive arc{0, 0, 1.0, 0.5, true, 0.0};
  const double t_arc = kPi / 0.5;
  const ReferenceSample end = sample_primitive(arc, t_arc);
  return Reference({Piece{arc, t_arc}, Piece{HoldPrimitive{end.x, end.y, end.theta}, kInf}});
}

// a figure eight through samples every 0.1 s for 12 s, then a hold at the last sample
Reference sampled_eight() {
  SampleTable tab;
  for (int i = 0; i <= 120; ++i) {
    const double t = 0.1 * i;
    tab.t_s.push_back(t);
    tab.x_m.push_back(2 * std::sin(t / 2));
    tab.y_m.push_back(std::sin(t));
  }
  return Reference::samples(SampledCurve::fit(tab, SamplesSpec{}));
}

TEST(CorridorSearch, MatchesTheBruteForceMinimumOnRandomWalksWithJumps) {
  struct Case {
    std::string name;
    Reference ref;
  };
  // park_parallel and park_garage reverse: cusps; garage turns on the spot
  std::vector<Case> cases = {{"half_circle", half_circle()}, {"sampled_eight", sampled_eight()}};
  for (const char* n : {"parallel", "garage", "park_parallel", "park_garage", "park_slot"})
    cases.push_back({n, test::builtin(n).build_reference()});
  for (const Case& c : cases) {
    ASSERT_TRUE(std::isfinite(c.ref.rest_time_s())) << c.name;
    for (unsigned seed : {1u, 2u, 3u}) EXPECT_LE(walk_error(c.ref, seed, 400), 1e-12) << c.name;
  }
}

TEST(CorridorSearch, FollowsARobotThatTracksThePathAndThenLeavesIt) {
  // the query point runs along the parallel path 0.3 m to one side, 5 ms of path per query,
  // then jumps 20 m away and comes back onto the path's start: every value the brute force's
  const Reference ref = test::builtin("parallel").build_reference();
  const Polyline p = polyline(ref);
  detail::PathCorridor c(ref);
  for (std::size_t i = 0; i + 5 < p.x.size(); i += 5) {
    const double dx = p.x[i + 5] - p.x[i], dy = p.y[i + 5] - p.y[i];
    const double len = std::hypot(dx, dy);
    const double x = p.x[i] - 0.3 * dy / len, y = p.y[i] + 0.3 * dx / len;
    ASSERT_NEAR(c.distance(x, y), brute_force(p, x, y), 1e-12) << i;
  }
  EXPECT_NEAR(c.distance(20.0, 20.0), brute_force(p, 20.0, 20.0), 1e-12);
  EXPECT_NEAR(c.distance(p.x[0], p.y[0]), 0.0, 1e-12);
}

TEST(CorridorSearch, ArcDistanceFromInsideAndOutsideWithinTheStatedBound) {
  // exact distance to the unit half circle (upper bound of the header's error: the sagitta
  // kappa (v h)^2 / 8 with kappa = 1 /m, v = 0.5 m/s, h = 1 ms)
  const Reference ref = half_circle();
  detail::PathCorridor c(ref);
  const double bound = std::pow(0.5 * 1e-3, 2) / 8.0 + 1e-15;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> ang(0.05, kPi - 0.05), rad(0.2, 3.0);
  for (int k = 0; k < 300; ++k) {
    const double a = ang(rng) - kPi / 2.0, r = rad(rng);  // the arc spans [-pi/2, pi/2]
    EXPECT_NEAR(c.distance(r * std::cos(a), r * std::sin(a)), std::abs(r - 1.0), bound) << k;
  }
}

TEST(CorridorPath, SharedOnlyBetweenReferencesWithTheSamePieces) {
  const Reference a = Reference::parallel_parking(5, 4, 0.1);
  const Reference b = Reference::parallel_parking(5, 4.5, 0.1);
  const auto pa = detail::corridor_path(a, a.rest_time_s());
  const Reference a2 = Reference::parallel_parking(5, 4, 0.1);  // equal, built anew
  EXPECT_EQ(detail::corridor_path(a2, a2.rest_time_s()), pa);
  const auto pb = detail::corridor_path(b, b.rest_time_s());
  EXPECT_NE(pb, pa);
  EXPECT_EQ(pb->xs, polyline(b).x);  // its own vertices, bit for bit
  EXPECT_EQ(pb->ys, polyline(b).y);
  EXPECT_EQ(pa->ys, polyline(a).y);
  // every parameter of the value kinds takes part; the shared kinds compare their object
  const std::vector<std::pair<Primitive, Primitive>> differ = {
      {LinePrimitive{0, 0, 0, 1}, LinePrimitive{0, 0, 0, 1.5}},
      {LinePrimitive{0, 0, 0, 1}, LinePrimitive{0, 0, 0.1, 1}},
      {LinePrimitive{0, 0, 0, 1}, LinePrimitive{0, 1e-300, 0, 1}},
      {ArcPrimitive{0, 0, 1, 1, true, 0}, ArcPrimitive{0, 0, 1, 1, false, 0}},
      {ArcPrimitive{0, 0, 1, 1, true, 0}, ArcPrimitive{0, 0, 2, 1, true, 0}},
      {ArcPrimitive{0, 0, 1, 1, true, 0}, ArcPrimitive{0, 0, 1, 1, true, -0.0}},
      {TurnPrimitive{0, 0, 0, 1}, TurnPrimitive{1, 0, 0, 1}},
      {HoldPrimitive{0, 0, 0}, HoldPrimitive{0, 0, 1}},
      {HoldPrimitive{0, 0, 0}, LinePrimitive{0, 0, 0, 0}},
      {ParallelPrimitive{5, 4, 0.1}, ParallelPrimitive{5, 4, 0.2}},
      {sampled_eight().pieces()[0].shape, sampled_eight().pieces()[0].shape}};
  for (const auto& [x, y] : differ) {
    EXPECT_FALSE(detail::same_shape(x, y)) << primitive_name(x) << " / " << primitive_name(y);
    EXPECT_TRUE(detail::same_shape(x, x)) << primitive_name(x);
  }
}

TEST(PrimitivePosition, IsSamplePrimitivesPositionBitForBit) {
  std::vector<Primitive> prims = {LinePrimitive{1.0, -2.0, 0.7, -0.4},
                                  ArcPrimitive{0.5, 0.25, 2.0, 0.3, false, 1.1},
                                  ArcPrimitive{0.0, 0.0, 5.0, 1.0, true, 0.0},
                                  TurnPrimitive{3.0, 4.0, 0.2, 0.5},
                                  HoldPrimitive{-1.0, 2.0, 3.0},
                                  ParallelPrimitive{5.0, 4.0, 0.1}};
  for (const Reference& ref : {test::builtin("park_parallel").build_reference(),
                               test::builtin("figure_eight").build_reference(), sampled_eight()})
    for (const Piece& pc : ref.pieces()) prims.push_back(pc.shape);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (const Primitive& p : prims) {
    const double span = std::min(primitive_span_s(p), 15.0);
    for (int k = 0; k < 200; ++k) {
      const double tau = unit(rng) * span;
      const ReferenceSample r = sample_primitive(p, tau);
      double x = 0.0, y = 0.0;
      primitive_position(p, tau, x, y);
      EXPECT_EQ(x, r.x) << primitive_name(p) << " at " << tau;
      EXPECT_EQ(y, r.y) << primitive_name(p) << " at " << tau;
    }
  }
}

}  // namespace
}  // namespace nhtrack
