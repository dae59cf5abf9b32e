#include "nhtrack/reference/waypoints.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "curve_kinematics.hpp"
#include "nhtrack/core/error.hpp"

namespace nhtrack {
namespace {

// 8-point Gauss-Legendre on [-1, 1]
constexpr double kGlX[4] = {0.1834346424956498, 0.5255324099163290, 0.7966664774136267,
                            0.9602898564975363};
constexpr double kGlW[4] = {0.3626837833783620, 0.3137066458778873, 0.2223810344533745,
                            0.1012285362903763};
constexpr double kMinTangent = 1e-3;     // |dP/du| (u is chord length, so |dP/du| is about 1)
constexpr double kMaxSegmentTurn = 3.0;  // rad

std::string point_text(const Waypoint& p) {
  std::string s = "[" + format_number(p.x_m) + ", " + format_number(p.y_m);
  if (p.theta_rad) s += ", " + format_number(*p.theta_rad);
  return s + "]";
}

double tangent_norm(const QuinticSegment& g, double u) {
  double p[2], d1[2], d2[2], d3[2];
  eval_quintic(g, u, p, d1, d2, d3);
  return std::hypot(d1[0], d1[1]);
}

double arc(const QuinticSegment& g, double a, double b) {
  const double m = 0.5 * (a + b), r = 0.5 * (b - a);
  double s = 0.0;
  for (int i = 0; i < 4; ++i)
    s += kGlW[i] * (tangent_norm(g, m - r * kGlX[i]) + tangent_norm(g, m + r * kGlX[i]));
  return s * r;
}

// Hermite quintic on [0, h] from (value, 1st, 2nd) at both ends, as Taylor coefficients at 0
void hermite(double h, const double q[6], double c[6]) {
  const double D = q[3] - q[0] - q[1] * h - 0.5 * q[2] * h * h;
  const double E = q[4] - q[1] - q[2] * h;
  const double F = q[5] - q[2];
  c[0] = q[0];
  c[1] = q[1];
  c[2] = 0.5 * q[2];
  c[3] = (10 * D - 4 * E * h + 0.5 * F * h * h) / (h * h * h);
  c[4] = (-15 * D + 7 * E * h - F * h * h) / (h * h * h * h);
  c[5] = (6 * D - 3 * E * h + 0.5 * F * h * h) / (h * h * h * h * h);
}

void check_limits(const WaypointsSpec& sp, const std::string& f) {
  const std::pair<const char*, double> lims[] = {
      {"max_speed_m_per_s", sp.max_speed_m_per_s},
      {"max_accel_m_per_s2", sp.max_accel_m_per_s2},
      {"max_lateral_accel_m_per_s2", sp.max_lateral_accel_m_per_s2},
      {"max_jerk_m_per_s3", sp.max_jerk_m_per_s3}};
  // (the jerk's upper bound is the window's rule below: j <= 200 a)
  for (const auto& [name, v] : lims) {
    const bool jerk = name == std::string("max_jerk_m_per_s3");
    if (!(std::isfinite(v) && v >= SpeedProfile::kMinLimit && (jerk || v <= SpeedProfile::kMaxLimit)))
      throw InvalidInput(f + "." + name, format_number(v),
                         jerk ? "must be finite and >= " + format_number(SpeedProfile::kMinLimit)
                              : "must be finite, from " + format_number(SpeedProfile::kMinLimit) +
                                    " to " + format_number(SpeedProfile::kMaxLimit));
  }
  const double jmax = 2.0 * sp.max_accel_m_per_s2 / SpeedProfile::kMinWindow_s;
  if (sp.max_jerk_m_per_s3 > jmax)
    throw InvalidInput(f + ".max_jerk_m_per_s3", format_number(sp.max_jerk_m_per_s3),
                       "must be <= 2 max_accel_m_per_s2 / 0.01 s = " + format_number(jmax) +
                           " (the speed profile's smoothing window 2a/j must be at least 10 ms)");
}

}  // namespace

void WaypointPath::param(double s, double& u, double& us, double& uss, std::size_t& seg) const {
  s = std::clamp(s, 0.0, cs_.back());
  const auto it = std::upper_bound(cs_.begin() + 1, cs_.end() - 1, s);
  const std::size_t k = static_cast<std::size_t>(it - cs_.begin()) - 1;
  const double d = s - cs_[k];
  const double* c = &ccoef_[6 * k];
  u = c[0] + d * (c[1] + d * (c[2] + d * (c[3] + d * (c[4] + d * c[5]))));
  us = c[1] + d * (2 * c[2] + d * (3 * c[3] + d * (4 * c[4] + d * 5 * c[5])));
  uss = 2 * c[2] + d * (6 * c[3] + d * (12 * c[4] + d * 20 * c[5]));
  seg = cseg_[k];
}

ReferenceSample WaypointPath::sample(double tau) const {
  const ProfileState p = profile_.at(tau);
  double u, us, uss;
  std::size_t seg;
  param(p.s, u, us, uss, seg);
  double q[2], d1[2], d2[2], d3[2];
  eval_quintic(segs_[seg], u, q, d1, d2, d3);
  const detail::TangentJet j{d1[0], d1[1], d2[0], d2[1], d3[0], d3[1]};
  const double u_dot = us * p.s_dot;
  const double u_ddot = uss * p.s_dot * p.s_dot + us * p.s_ddot;
  return detail::tangent_kinematics(q[0], q[1], j, 1.0, 0.0, sigma_, u_dot, u_ddot,
                                    theta_ref_[seg]);
}

double WaypointPath::curvature(double s_m) const {
  double u, us, uss;
  std::size_t seg;
  param(s_m, u, us, uss, seg);
  double q[2], d1[2], d2[2], d3[2];
  eval_quintic(segs_[seg], u, q, d1, d2, d3);
  return (d1[0] * d2[1] - d1[1] * d2[0]) / std::pow(std::hypot(d1[0], d1[1]), 3);
}

std::shared_ptr<const WaypointPath> WaypointPath::build(const WaypointsSpec& sp,
                                                        const std::string& f) {
  const auto& pts = sp.points;
  if (pts.size() < 2)
    throw InvalidInput(f + ".points", std::to_string(pts.size()) + " points",
                       "must list at least 2 waypoints");
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const Waypoint& p = pts[i];
    if (!std::isfinite(p.x_m) || !std::isfinite(p.y_m) ||
        (p.theta_rad && !std::isfinite(*p.theta_rad)))
      throw InvalidInput(f + ".points[" + std::to_string(i) + "]", point_text(p), "must be finite");
    if (i > 0 && std::hypot(p.x_m - pts[i - 1].x_m, p.y_m - pts[i - 1].y_m) <= 1e-9)
      throw InvalidInput(f + ".points[" + std::to_string(i) + "]", point_text(p),
                         "repeats the previous waypoint; consecutive waypoints must be more than "
                         "1e-9 m apart");
  }
  check_limits(sp, f);
  std::shared_ptr<WaypointPath> w(new WaypointPath());
  w->spec_ = sp;
  w->sigma_ = sp.reverse ? -1.0 : 1.0;
  const double flip = sp.reverse ? kPi : 0.0;  // path tangent = heading + pi when reversing

  // knots: chord length, a tangent where a heading is given, one free knot after each interior
  // heading (it replaces the condition the tangent uses up)
  std::vector<SplineKnot> knots;
  std::vector<std::size_t> point_of;  // waypoint index before each knot
  double u = 0.0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (i > 0) u += std::hypot(pts[i].x_m - pts[i - 1].x_m, pts[i].y_m - pts[i - 1].y_m);
    SplineKnot k;
    k.u = u;
    k.x = pts[i].x_m;
    k.y = pts[i].y_m;
    if (pts[i].theta_rad) {
      k.has_slope = true;
      k.dx = std::cos(*pts[i].theta_rad + flip);
      k.dy = std::sin(*pts[i].theta_rad + flip);
    }
    knots.push_back(k);
    point_of.push_back(i);
    const bool interior_heading = pts[i].theta_rad && i > 0 && i + 1 < pts.size();
    const bool two_free = pts.size() == 2 && !pts[0].theta_rad && !pts[1].theta_rad && i == 0;
    if (interior_heading || two_free) {
      const double next = u + std::hypot(pts[i + 1].x_m - pts[i].x_m, pts[i + 1].y_m - pts[i].y_m);
      SplineKnot extra;
      extra.u = 0.5 * (u + next);
      extra.has_value = two_free;  // two points only: the midpoint, so the path is a line
      extra.x = 0.5 * (pts[0].x_m + pts[1].x_m);
      extra.y = 0.5 * (pts[0].y_m + pts[1].y_m);
      knots.push_back(extra);
      point_of.push_back(i);
    }
  }
  try {
    w->segs_ = fit_quintic_spline(knots, SplineEnds::kNatural);
  } catch (const std::exception& e) {
    throw InvalidInput(f + ".points", std::to_string(pts.size()) + " points",
                       std::string("do not determine a spline: ") + e.what());
  }

  // tangent never near zero; heading unwrapped per segment
  const std::size_t ns = w->segs_.size();
  w->theta_ref_.resize(ns);
  double theta = 0.0;
  for (std::size_t k = 0; k < ns; ++k) {
    const QuinticSegment& g = w->segs_[k];
    const std::string between = "between waypoints " + std::to_string(point_of[k]) + " and " +
                                std::to_string(point_of[k] + 1);
    double ref = 0.0;
    for (int i = 0; i <= 32; ++i) {
      const double uu = g.u0 + (g.u1 - g.u0) * i / 32.0;
      double q[2], d1[2], d2[2], d3[2];
      eval_quintic(g, uu, q, d1, d2, d3);
      if (std::hypot(d1[0], d1[1]) < kMinTangent)
        throw InvalidInput(f + ".points", std::to_string(pts.size()) + " points",
                           "the spline " + between + " almost stops (|dP/du| = " +
                               format_number(std::hypot(d1[0], d1[1])) +
                               "); move the points or change the headings");
      const double a = std::atan2(w->sigma_ * d1[1], w->sigma_ * d1[0]);
      if (k == 0 && i == 0)
        theta = pts[0].theta_rad ? detail::unwrap_near(a, *pts[0].theta_rad) : a;
      else
        theta = detail::unwrap_near(a, theta);
      if (i == 0) ref = w->theta_ref_[k] = theta;
      if (std::abs(theta - ref) > kMaxSegmentTurn)
        throw InvalidInput(
            f + ".points", std::to_string(pts.size()) + " points",
            "the path turns by more than 3 rad " + between + "; add a waypoint in between");
    }
  }

  // the number of arc-length cells, before any is made (an overflow of int would be silent)
  {
    double cells = 0.0, length = 0.0;
    for (const QuinticSegment& g : w->segs_) {
      const double len = arc(g, g.u0, g.u1);
      length += len;
      cells += std::max(2.0, std::ceil(len / kCell_m));
    }
    if (!(cells <= static_cast<double>(kMaxCells)))
      throw InvalidInput(f + ".points", std::to_string(pts.size()) + " points",
                         "make a path " + format_number(length) + " m long, " +
                             format_number(cells) + " arc-length cells of 0.05 m; at most " +
                             format_number(static_cast<double>(kMaxCells)) +
                             " cells (a path of about 5e4 m) are supported");
  }
  // arc-length cells and the Hermite inverse u(s)
  w->cs_.assign(1, 0.0);
  std::vector<double> nu(1, w->segs_[0].u0);
  for (std::size_t k = 0; k < ns; ++k) {
    const QuinticSegment& g = w->segs_[k];
    const double len = arc(g, g.u0, g.u1);
    const int m = std::max(2, static_cast<int>(std::ceil(len / kCell_m)));
    for (int i = 0; i < m; ++i) {
      const double a = g.u0 + (g.u1 - g.u0) * i / m;
      const double b = i + 1 == m ? g.u1 : g.u0 + (g.u1 - g.u0) * (i + 1) / m;
      w->cs_.push_back(w->cs_.back() + arc(g, a, b));
      nu.push_back(b);
      w->cseg_.push_back(k);
    }
  }
  const std::size_t nc = w->cseg_.size();
  w->ccoef_.resize(6 * nc);
  auto inv = [&](std::size_t seg, double uu, double& us, double& uss) {
    double q[2], d1[2], d2[2], d3[2];
    eval_quintic(w->segs_[seg], uu, q, d1, d2, d3);
    const double n2 = d1[0] * d1[0] + d1[1] * d1[1];
    us = 1.0 / std::sqrt(n2);
    uss = -(d1[0] * d2[0] + d1[1] * d2[1]) / (n2 * n2);
  };
  for (std::size_t c = 0; c < nc; ++c) {
    double q[6];
    q[0] = nu[c];
    q[3] = nu[c + 1];
    inv(w->cseg_[c], nu[c], q[1], q[2]);
    inv(w->cseg_[c], nu[c + 1], q[4], q[5]);
    hermite(w->cs_[c + 1] - w->cs_[c], q, &w->ccoef_[6 * c]);
  }

  // limits at the nodes and midpoints from the largest |kappa| in the neighbouring cells: 9
  // samples per cell, the largest refined by golden section (so that a curvature peak between
  // samples is not missed); the arc-length check at the midpoints
  std::vector<double> cell_limit(nc);
  for (std::size_t c = 0; c < nc; ++c) {
    const double a = w->cs_[c], h = (w->cs_[c + 1] - a) / 8.0;
    auto kap = [&](double s) { return std::abs(w->curvature(std::clamp(s, 0.0, w->cs_.back()))); };
    int best = 0;
    double kmax = kap(a);
    for (int i = 1; i <= 8; ++i)
      if (kap(a + h * i) > kmax) kmax = kap(a + h * i), best = i;
    double lo = a + h * (best - 1), hi = a + h * (best + 1);
    const double g = 0.5 * (std::sqrt(5.0) - 1.0);
    for (int it = 0; it < 60 && hi - lo > 1e-12; ++it) {
      const double m1 = hi - g * (hi - lo), m2 = lo + g * (hi - lo);
      if (kap(m1) > kap(m2))
        hi = m2;
      else
        lo = m1;
    }
    kmax = std::max(kmax, kap(0.5 * (lo + hi)));
    cell_limit[c] =
        kmax > 0.0 ? std::min(sp.max_speed_m_per_s, std::sqrt(sp.max_lateral_accel_m_per_s2 / kmax))
                   : sp.max_speed_m_per_s;
    const double mid = 0.5 * (w->cs_[c] + w->cs_[c + 1]);
    double uu, us, uss;
    std::size_t seg;
    w->param(mid, uu, us, uss, seg);
    w->arc_error_ = std::max(w->arc_error_, std::abs(tangent_norm(w->segs_[seg], uu) * us - 1.0));
  }
  std::vector<double> grid, limit;
  for (std::size_t c = 0; c <= nc; ++c) {
    grid.push_back(w->cs_[c]);
    limit.push_back(std::min(cell_limit[c == nc ? c - 1 : c], cell_limit[c == 0 ? 0 : c - 1]));
    if (c == nc) break;
    grid.push_back(0.5 * (w->cs_[c] + w->cs_[c + 1]));
    limit.push_back(cell_limit[c]);
  }
  w->profile_ = SpeedProfile(grid, limit, sp.max_accel_m_per_s2, sp.max_jerk_m_per_s3);
  return w;
}

}  // namespace nhtrack
