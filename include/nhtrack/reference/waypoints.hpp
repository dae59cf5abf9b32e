// A reference through waypoints, timed by a speed profile on its arc length (issue 9).
//
// Path: a planar quintic spline P(u) through the points (quintic_spline.hpp, natural ends),
// parameterised by chord length u [m], C^4 everywhere, so the curvature
// kappa = (P' x P'')/|P'|^3 is C^2. A point [x, y, theta] also fixes the tangent there,
// P'(u_i) = (cos, sin)(theta) (theta + pi when reversing); each such constraint adds one free
// knot in a neighbouring interval so that the spline stays C^4.
// Arc length: s(u) = int |P'| du by 8-point Gauss-Legendre on cells of at most kCell_m; its
// inverse u(s) is a quintic Hermite interpolant on the same cells from the exact
// u_s = 1/|P'| and u_ss = -(P'.P'')/|P'|^4, so u(s) is C^2 and |P'(u(s))| u_s(s) = 1 up to
// the interpolation error (reported as arc_length_error()).
// Timing: SpeedProfile (speed_profile.hpp) on s with the limit
//   min(max_speed, sqrt(max_lateral_accel/|kappa|)) at the cell nodes and their midpoints,
// bounds max_accel and max_jerk; it starts and ends at rest with a continuous acceleration.
// Sample at t: s, s', s'' from the profile, u = u(s), u' = u_s s', u'' = u_ss s'^2 + u_s s'';
// then curve_kinematics with Q = P'(u) (v_r = sigma |P'| u', w_r = theta_u u', ...).
#pragma once

#include <memory>
#include <optional>
#include <vector>

#include "nhtrack/reference/quintic_spline.hpp"
#include "nhtrack/reference/reference.hpp"
#include "nhtrack/reference/speed_profile.hpp"

namespace nhtrack {

struct Waypoint {
  double x_m = 0.0, y_m = 0.0;
  std::optional<double> theta_rad;  // robot heading there, if given
  bool operator==(const Waypoint&) const = default;
};

struct WaypointsSpec {
  std::vector<Waypoint> points;
  double max_speed_m_per_s = 1.0;
  double max_accel_m_per_s2 = 0.5;
  double max_lateral_accel_m_per_s2 = 0.5;
  double max_jerk_m_per_s3 = 1.0;
  bool reverse = false;  // direction: reverse (v_r < 0, theta_r = tangent + pi)

  bool operator==(const WaypointsSpec&) const = default;
};

class WaypointPath {
 public:
  static constexpr double kCell_m = 0.05;  // longest arc-length cell
  // at most this many arc-length cells (a path of at most 5e4 m), checked before any is made
  static constexpr std::size_t kMaxCells = 1'000'000;

  // Builds and checks the path; errors are InvalidInput under field (field.points[i], ...).
  static std::shared_ptr<const WaypointPath> build(const WaypointsSpec& spec,
                                                   const std::string& field);

  ReferenceSample sample(double tau) const;
  double duration_s() const { return profile_.duration_s(); }
  double length_m() const { return profile_.length_m(); }
  const WaypointsSpec& spec() const { return spec_; }
  const SpeedProfile& profile() const { return profile_; }
  // max over the cell nodes and midpoints of | |P'(u(s))| u_s(s) - 1 |
  double arc_length_error() const { return arc_error_; }
  // signed curvature of the path at arc length s [1/m]
  double curvature(double s_m) const;

 private:
  WaypointPath() = default;
  // u, u_s, u_ss and the spline segment at arc length s
  void param(double s, double& u, double& us, double& uss, std::size_t& seg) const;

  WaypointsSpec spec_;
  std::vector<QuinticSegment> segs_;
  std::vector<double> theta_ref_;  // unwrapped heading at each segment's start
  std::vector<double> cs_;         // arc length at the cell nodes
  std::vector<double> ccoef_;      // u(s) on each cell: 6 Taylor coefficients
  std::vector<std::size_t> cseg_;  // spline segment of each cell
  SpeedProfile profile_;
  double sigma_ = 1.0;
  double arc_error_ = 0.0;
};

}  // namespace nhtrack
