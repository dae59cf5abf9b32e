// Reference trajectories (paper eq. 8).
//
// A reference is a kinematically consistent motion (x_r, y_r, theta_r, v_r, w_r):
//   dx_r/dt = v_r cos(theta_r),  dy_r/dt = v_r sin(theta_r),  dtheta_r/dt = w_r,
// with units m, m, rad, m/s, rad/s. The torque layer also needs dv_r/dt [m/s^2] and
// dw_r/dt [rad/s^2]; they are computed exactly (closed form, or dual numbers).
//
// A Reference is a piecewise composition of primitives. Piece k covers [t_k, t_{k+1}) and is
// written in local time tau = t - t_k. The pose is continuous at every junction; v_r and w_r
// may jump there. Those junctions are the breakpoints, where the simulator restarts its
// integrator. The last piece extends to t = +inf.
//
// Primitives (local time tau, pose at tau = 0 given by the parameters):
//   Line        x = x0 + v tau cos(h), y = y0 + v tau sin(h), theta = h, v_r = v, w_r = 0.
//               Paper Case 1: x0 = y0 = 0, h = pi/4, v = 10 m/s.
//   Arc         circle of centre (cx, cy) and radius rho travelled at speed v (> 0 forward);
//               theta = theta0 + w_r tau with w_r = +v/rho (ccw) or -v/rho (cw), and
//               (x, y) = c + rho (sin theta, -cos theta) (ccw) or c + rho (-sin theta, cos theta)
//               (cw). Scenario `circle`: c = 0, rho = 5, v = 1, ccw, theta0 = 0, i.e.
//               (5 sin 0.2t, -5 cos 0.2t), theta_r = 0.2 t.
//   Turn        turn on the spot at (x0, y0): theta = theta0 + rate tau, v_r = 0, w_r = rate.
//   Hold        fixed pose (regulation): v_r = w_r = 0.
//   Parallel    paper Case 3 (NOTES item 14), with phi = c tau + pi/4, 0 <= tau <= pi/(2c):
//               x = 2a cos(phi), y = b sin(2 phi), theta = pi - atan(b cos(2phi) / (a sin(phi))),
//               so cos(theta) = -|a sin(phi)| / sqrt(q), sin(theta) = sgn(sin phi) b cos(2phi) /
//               sqrt(q) with q = a^2 sin^2(phi) + b^2 cos^2(2phi),
//               v_r = 2c sqrt(a^2 sin^2(phi) + b^2 cos^2(2phi)),
//               w_r = a b c (cos(phi) cos(2phi) + 2 sin(phi) sin(2phi))
//                     / (a^2 sin^2(phi) + b^2 cos^2(2phi)).
//               a, b [m] > 0, c [rad/s] > 0.
//
// Built-ins:
//   paper_line()          Case 1.
//   garage()              Case 2: Line (15,4,pi,3) on [0,5), Turn (0,4,pi,pi/10) on [5,10),
//                         Line (0,4,3pi/2,1) on [10,14), Hold (0,0,3pi/2) after 14 s.
//   parallel_parking(a,b,c) Case 3, then Hold (-a sqrt2, -b, pi) after pi/(2c).
//
// User trajectories (docs/references.md; heavy data shared, immutable, behind shared_ptr so
// that copies of a Reference are cheap and evaluation is thread-safe and allocation-free):
//   Expression  x(tau), y(tau) given as strings, differentiated symbolically (expression.hpp).
//   Samples     one stretch between cusps of a quintic spline through time-stamped samples
//               (samples.hpp); `part` selects the stretch, tau = 0 at its first instant.
//   Waypoints   a quintic spline through points, timed by a speed profile on its arc length
//               (waypoints.hpp); starts and ends at rest.
// For all three, with p = (x, y) and P_u = dp/du = phi(u) Q(u) along a curve parameter u(t):
//   theta = angle(s Q) unwrapped, s = sigma sgn(phi) (sigma = -1 reverse), v = s phi |Q| du/dt,
//   w = (Q x Q')/|Q|^2 du/dt, and v_dot, w_dot by the chain rule: exact, no finite differences.
#pragma once

#include <cstddef>
#include <memory>
#include <span>
#include <string>
#include <variant>
#include <vector>

#include "nhtrack/core/types.hpp"

namespace nhtrack {

struct ReferenceSample {
  real x = 0.0, y = 0.0, theta = 0.0;  // m, m, rad
  real v = 0.0, w = 0.0;               // m/s, rad/s
  real v_dot = 0.0, w_dot = 0.0;       // m/s^2, rad/s^2
  // sin(theta) and cos(theta), when the primitive had them at no extra cost (line, arc,
  // parallel); has_trig = false otherwise, and a user computes them
  bool has_trig = false;
  real sin_theta = 0.0, cos_theta = 1.0;
};

struct LinePrimitive {
  double x0_m = 0.0, y0_m = 0.0, heading_rad = 0.0, speed_m_per_s = 0.0;
};
struct ArcPrimitive {
  double center_x_m = 0.0, center_y_m = 0.0, radius_m = 1.0, speed_m_per_s = 1.0;
  bool ccw = true;
  double theta0_rad = 0.0;
};
struct TurnPrimitive {
  double x0_m = 0.0, y0_m = 0.0, theta0_rad = 0.0, rate_rad_per_s = 0.0;
};
struct HoldPrimitive {
  double x_m = 0.0, y_m = 0.0, theta_rad = 0.0;
};
struct ParallelPrimitive {
  double a_m = 5.0, b_m = 4.0, c_rad_per_s = 0.1;
  double duration_s() const;  // pi / (2c)
};

class ExpressionCurve;
class SampledCurve;
class WaypointPath;
class ManeuverPlan;

// theta_offset_rad (a multiple of 2 pi) puts the curve's heading on the branch that continues
// the previous piece (chain_headings); 0 for a first piece.
struct ExpressionPrimitive {
  std::shared_ptr<const ExpressionCurve> curve;
  double theta_offset_rad = 0.0;
};
struct SamplesPrimitive {
  std::shared_ptr<const SampledCurve> curve;
  std::size_t part = 0;  // stretch between cusps
  double theta_offset_rad = 0.0;
};
struct WaypointsPrimitive {
  std::shared_ptr<const WaypointPath> path;
  double theta_offset_rad = 0.0;
};

// One segment of a planned manoeuvre (maneuver.hpp), or a part of one from tau0_s [s] after
// its start, in its local time (the segment's time is tau + tau0_s).
struct ManeuverPrimitive {
  std::shared_ptr<const ManeuverPlan> plan;
  std::size_t stretch = 0, segment = 0;
  double tau0_s = 0.0;
};

using Primitive =
    std::variant<LinePrimitive, ArcPrimitive, TurnPrimitive, HoldPrimitive, ParallelPrimitive,
                 ExpressionPrimitive, SamplesPrimitive, WaypointsPrimitive, ManeuverPrimitive>;

// Name of the primitive kind ("line", "arc", "turn", "hold", "parallel", "expression",
// "samples", "waypoints").
const char* primitive_name(const Primitive& p);
// How long the primitive's formula is valid [s]: pi/(2c) for parallel, the stretch for
// samples, the timed path for waypoints, +inf for the others. A piece may not last longer,
// and such a primitive cannot be the last piece.
double primitive_span_s(const Primitive& p);
// Evaluates a primitive at local time tau [s].
ReferenceSample sample_primitive(const Primitive& p, double tau);
// The position (x, y) [m] of sample_primitive(p, tau), bit for bit, without the heading, rates
// and derivatives where they cost more (line, arc, turn, hold, parallel: parallel takes one
// sincos instead of its dual-number evaluation with atan, sqrt and divisions).
void primitive_position(const Primitive& p, double tau, double& x_m, double& y_m);
// Throws InvalidInput (fields under `prefix`) if a parameter is non-finite or out of range.
void validate_primitive(const Primitive& p, const std::string& prefix);

struct Piece {
  Primitive shape;
  double duration_s = 0.0;  // > 0; +inf only for the last piece
};

// The pieces a samples curve contributes (one per stretch between cusps, natural durations).
std::vector<Piece> samples_pieces(const std::shared_ptr<const SampledCurve>& curve);
// The hold at the end of a bounded piece (its pose at tau = duration).
Piece hold_after(const Piece& last);
// Sets theta_offset_rad of every expression, samples and waypoints piece after the first to
// the multiple of 2 pi that brings its starting heading nearest to the previous piece's end.
void chain_headings(std::vector<Piece>& pieces);

class Reference {
 public:
  // Builds from consecutive pieces starting at t = 0 (applying chain_headings). Throws
  // InvalidInput if a piece is invalid, a non-final duration is not finite and > 0, or the
  // pose jumps by more than kContinuityTol (m or rad) at a junction. The last piece's duration
  // is ignored (+inf).
  explicit Reference(std::vector<Piece> pieces, const std::string& field = "reference");

  // Single-primitive references; parameters are validated under the field name "reference".
  static Reference paper_line();
  static Reference line(const LinePrimitive& p);
  static Reference circle(const ArcPrimitive& p);
  static Reference garage();
  static Reference parallel_parking(double a_m, double b_m, double c_rad_per_s);
  static Reference fixed_pose(const HoldPrimitive& p);
  // An expression curve for all t >= 0.
  static Reference expression(std::shared_ptr<const ExpressionCurve> curve);
  // The stretches of a samples curve, then a hold at the last sample's pose.
  static Reference samples(std::shared_ptr<const SampledCurve> curve);
  // The timed path, then a hold at its end pose.
  static Reference waypoints(std::shared_ptr<const WaypointPath> path);
  // One piece per segment of the plan, then a hold at its end pose.
  static Reference maneuver(std::shared_ptr<const ManeuverPlan> plan);

  static constexpr double kContinuityTol = 1e-9;

  // Right-continuous sample: at a breakpoint, the later piece is used.
  ReferenceSample sample(double t) const { return sample(t, piece_at(t)); }
  // Sample of piece k's formula at absolute time t (valid on the piece's closed interval).
  // Throws InvalidInput (field "piece") unless piece < num_pieces().
  ReferenceSample sample(double t, std::size_t piece) const {
    if (piece >= pieces_.size()) bad_piece(piece);
    return sample_primitive(pieces_[piece].shape, t - starts_[piece]);
  }
  std::size_t piece_at(double t) const;
  std::size_t num_pieces() const { return pieces_.size(); }
  double piece_start(std::size_t k) const { return starts_[k]; }
  // Interior junction times t_1 < t_2 < ... (start of pieces 1..n-1).
  std::span<const double> breakpoints() const {
    return std::span<const double>(starts_).subspan(1);
  }
  std::span<const Piece> pieces() const { return pieces_; }
  // When the reference comes to rest for good [s]: the start of a final Hold piece (v_r = w_r
  // = 0 from then on), or +inf if it never stops. A reference that is a single Hold rests at 0.
  double rest_time_s() const;
  // True when a waypoints or maneuver piece is timed by a SpeedProfile: its acceleration is
  // C^1 in t with kinks at three times per profile cell (speed_profile.hpp), hundreds per
  // stretch, where an 8th-order method's error estimate misses the error.
  bool has_speed_profile() const;
  // The same reference with the heading table of every expression piece reaching t_end_s [s]
  // (ExpressionCurve::covering, at most kMaxTableEntries entries: InvalidInput on
  // duration_field beyond).
  Reference covering(double t_end_s, const std::string& duration_field = "duration_s") const;

 private:
  [[noreturn]] void bad_piece(std::size_t piece) const;
  std::vector<Piece> pieces_;
  std::vector<double> starts_;  // starts_[k] = t_k, starts_[0] = 0
};

}  // namespace nhtrack
