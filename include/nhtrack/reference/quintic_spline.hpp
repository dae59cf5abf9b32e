// Planar quintic splines P(u) = (x(u), y(u)), C^4 at every knot unless told otherwise.
//
// Each interval [u_k, u_{k+1}] (length h) carries one quintic, fixed by the Hermite data
// (P, P', P'') at both ends (' = d/du), so P, P' and P'' are continuous by construction. The
// unknowns are those data at every knot; the equations are, per knot k:
//   has_value     P(u_k) = (x, y)                       (interpolation)
//   has_slope     P'(u_k) = (dx, dy)                    (a given tangent, or 0 at a cusp)
//   interior      P''' continuous, and P'''' continuous unless smooth_c4 = false
// and two end conditions at each end (one when that end knot has a slope):
//   natural       P''' = P'''' = 0 at the end (minimises the integral of |P'''|^2)
//   not-a-knot    P''''' continuous at the first (last) two interior knots, so the first (last)
//                 three intervals are one quintic; reproduces quintic polynomials exactly and
//                 errs by O(h^6) for smooth data.
// With D = p1 - p0 - d0 h - a0 h^2/2, E = d1 - d0 - a0 h, F = a1 - a0 the interval's
// quintic has, at its start (0) and end (h):
//   P'''(0)  = (60 D - 24 E h + 3 F h^2)/h^3,     P'''(h)  = (60 D - 36 E h + 9 F h^2)/h^3,
//   P''''(0) = (-360 D + 168 E h - 24 F h^2)/h^4, P''''(h) = (360 D - 192 E h + 36 F h^2)/h^4,
//   P'''''   = (720 D - 360 E h + 60 F h^2)/h^5.
// The sparse system (3 unknowns per knot and coordinate) is solved by sparse LU with the
// unknowns scaled by the mean interval, and its residual is checked.
#pragma once

#include <span>
#include <vector>

namespace nhtrack {

struct SplineKnot {
  double u = 0.0;
  bool has_value = true;
  double x = 0.0, y = 0.0;
  bool has_slope = false;
  double dx = 0.0, dy = 0.0;
  bool smooth_c4 = true;
};

enum class SplineEnds { kNatural, kNotAKnot };

// One interval: P(u) = sum_k c[k] (u - origin)^k, origin = u0 or u1.
struct QuinticSegment {
  double u0 = 0.0, u1 = 0.0, origin = 0.0;
  double cx[6] = {0, 0, 0, 0, 0, 0};
  double cy[6] = {0, 0, 0, 0, 0, 0};
};

// Fits the spline. origin_at_right[k] (optional) expands interval k about its right end.
// Throws std::runtime_error if the equations are not square or the system is singular.
std::vector<QuinticSegment> fit_quintic_spline(std::span<const SplineKnot> knots, SplineEnds ends,
                                               const std::vector<bool>& origin_at_right = {});

// Position and the first three derivatives of segment s at u.
void eval_quintic(const QuinticSegment& s, double u, double p[2], double d1[2], double d2[2],
                  double d3[2]);

}  // namespace nhtrack
