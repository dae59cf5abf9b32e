#include "nhtrack/reference/maneuver.hpp"

#include <cmath>
#include <ompl/base/spaces/DubinsStateSpace.h>
#include <ompl/base/spaces/ReedsSheppStateSpace.h>

#include "nhtrack/core/error.hpp"
#include "nhtrack/reference/obstacle_planner.hpp"
#include "nhtrack/reference/reference.hpp"
#include "rs_pieces.hpp"

namespace nhtrack {

const char* to_string(ManeuverPlanner p) {
  return p == ManeuverPlanner::kReedsShepp ? "reeds_shepp" : "dubins";
}

namespace {
// OMPL's Reeds-Shepp and Dubins code reduces headings modulo 2 pi in floating point and asserts
// on what it gets back: beyond this the reduction has no precision left (1e308 aborted)
constexpr double kMaxHeading_rad = 1e6;

void check_heading(double theta, const std::string& f) {
  if (std::abs(theta) > kMaxHeading_rad)
    throw InvalidInput(f, format_number(theta),
                       "must be within +/- " + format_number(kMaxHeading_rad) +
                           " rad for a planned manoeuvre (headings are continuous; wrap it)");
}
}  // namespace

const char* to_string(ObstaclePlanner p) {
  return p == ObstaclePlanner::kRrtStar ? "rrt_star" : "informed_rrt_star";
}

void ManeuverSpec::validate(const std::string& field) const {
  auto finite3 = [&](const std::array<double, 3>& p, const std::string& f) {
    for (std::size_t i = 0; i < 3; ++i)
      if (!std::isfinite(p[i]))
        throw InvalidInput(f + "[" + std::to_string(i) + "]", format_number(p[i]), "must be finite");
    check_heading(p[2], f + "[2]");
  };
  if (start) finite3(*start, field + ".start");
  finite3(goal, field + ".goal");
  auto positive = [&](const char* k, double v) {
    if (!std::isfinite(v) || v <= 0.0)
      throw InvalidInput(field + "." + k, format_number(v), "must be finite and > 0");
  };
  positive("turning_radius_m", turning_radius_m);
  // a denormal or absurd limit: durations infinite, poses NaN (speed_profile.hpp)
  auto in_range = [&](const char* k, double v, double hi = SpeedProfile::kMaxLimit) {
    if (!(std::isfinite(v) && v >= SpeedProfile::kMinLimit && v <= hi))
      throw InvalidInput(field + "." + k, format_number(v),
                         std::isfinite(hi) ? "must be finite, from " + format_number(SpeedProfile::kMinLimit) +
                                                 " to " + format_number(hi)
                                           : "must be finite and >= " + format_number(SpeedProfile::kMinLimit));
  };
  in_range("max_speed_m_per_s", max_speed_m_per_s);
  in_range("max_accel_m_per_s2", max_accel_m_per_s2);
  in_range("max_lateral_accel_m_per_s2", max_lateral_accel_m_per_s2);
  // the jerk's upper bound is the window's rule below (j <= 200 a)
  in_range("max_jerk_m_per_s3", max_jerk_m_per_s3, std::numeric_limits<double>::infinity());
  positive("max_turn_rate_step_rad_per_s", max_turn_rate_step_rad_per_s);
  positive("plan_time_budget_s", plan_time_budget_s);
  if (!(std::isfinite(min_clearance_m) && min_clearance_m >= 0.0))
    throw InvalidInput(field + ".min_clearance_m", format_number(min_clearance_m),
                       "must be finite and >= 0");
  if (turning_radius_m < kMinTurningRadius_m)
    throw InvalidInput(field + ".turning_radius_m", format_number(turning_radius_m),
                       "must be >= " + format_number(kMinTurningRadius_m) + " m");
  if (turning_radius_m > kMaxTurningRadius_m)
    throw InvalidInput(field + ".turning_radius_m", format_number(turning_radius_m),
                       "must be <= " + format_number(kMaxTurningRadius_m) +
                           " m (the planner works in units of the radius; a larger one makes "
                           "every goal within " + format_number(kMaxDistance_m) +
                           " m a fraction of a radius away)");
  const double jmax = 2.0 * max_accel_m_per_s2 / SpeedProfile::kMinWindow_s;
  if (max_jerk_m_per_s3 > jmax)
    throw InvalidInput(field + ".max_jerk_m_per_s3", format_number(max_jerk_m_per_s3),
                       "must be <= 2 max_accel_m_per_s2 / 0.01 s = " + format_number(jmax) +
                           " (the speed profile's smoothing window 2a/j must be at least 10 ms)");
}

void ManeuverSpec::validate_against(const std::array<double, 3>& from,
                                    const std::string& field) const {
  validate(field);
  for (std::size_t i = 0; i < 3; ++i)
    if (!std::isfinite(from[i]))
      throw InvalidInput(field + ".start[" + std::to_string(i) + "]", format_number(from[i]),
                         "must be finite");
  check_heading(from[2], field + ".start[2]");
  // the planner works in units of the radius: keep the goal within kMaxDistanceInRadii of them
  const double d = std::hypot(goal[0] - from[0], goal[1] - from[1]);
  // the goal first: a goal too far for any radius is the goal's fault (and located there)
  if (d > kMaxDistance_m)
    throw InvalidInput(field + ".goal",
                       "[" + format_number(goal[0]) + ", " + format_number(goal[1]) + ", " +
                           format_number(goal[2]) + "]",
                       "is " + format_number(d) + " m from the start; at most " +
                           format_number(kMaxDistance_m) + " m are supported");
  if (d > kMaxDistanceInRadii * turning_radius_m)
    throw InvalidInput(field + ".turning_radius_m", format_number(turning_radius_m),
                       "must be >= 1/" + format_number(kMaxDistanceInRadii) +
                           " of the distance from start to goal (" + format_number(d) +
                           " m), i.e. >= " + format_number(d / kMaxDistanceInRadii) +
                           " m, or the goal must be closer");
}

std::vector<ManeuverPiece> rs_pieces(const ompl::base::StateSpace& space, ManeuverPlanner planner,
                                     double rho, const ompl::base::State* s1,
                                     const ompl::base::State* s2) {
  namespace ob = ompl::base;
  std::vector<ManeuverPiece> out;
  if (planner == ManeuverPlanner::kReedsShepp) {
    const auto path = static_cast<const ob::ReedsSheppStateSpace&>(space).reedsShepp(s1, s2);
    for (int i = 0; i < 5; ++i) {
      const auto t = path.type_[i];
      if (t == ob::ReedsSheppStateSpace::RS_NOP) continue;
      const int kind = t == ob::ReedsSheppStateSpace::RS_LEFT    ? 1
                       : t == ob::ReedsSheppStateSpace::RS_RIGHT ? -1
                                                                 : 0;
      out.push_back({kind, path.length_[i] * rho});
    }
  } else {
    const auto path = static_cast<const ob::DubinsStateSpace&>(space).dubins(s1, s2);
    for (int i = 0; i < 3; ++i) {
      const auto t = path.type_[i];
      const int kind = t == ob::DubinsStateSpace::DUBINS_LEFT    ? 1
                       : t == ob::DubinsStateSpace::DUBINS_RIGHT ? -1
                                                                 : 0;
      out.push_back({kind, path.length_[i] * rho});
    }
  }
  return out;
}

namespace {

constexpr double kMinSegment_m = 1e-9;  // shorter planner segments are dropped

using Raw = ManeuverPiece;

// the planner's segments, in metres, signed
std::vector<Raw> plan_segments(const ManeuverSpec& spec, const std::array<double, 3>& a) {
  namespace ob = ompl::base;
  const double rho = spec.turning_radius_m;
  auto set = [](ob::State* s, const std::array<double, 3>& p) {
    auto* se2 = s->as<ob::SE2StateSpace::StateType>();
    se2->setXY(p[0], p[1]);
    se2->setYaw(p[2]);
  };
  std::unique_ptr<ob::SE2StateSpace> space;
  if (spec.planner == ManeuverPlanner::kReedsShepp) space = std::make_unique<ob::ReedsSheppStateSpace>(rho);
  else space = std::make_unique<ob::DubinsStateSpace>(rho);
  ob::State* s1 = space->allocState();
  ob::State* s2 = space->allocState();
  set(s1, a);
  set(s2, spec.goal);
  std::vector<Raw> out = rs_pieces(*space, spec.planner, rho, s1, s2);
  space->freeState(s1);
  space->freeState(s2);
  return out;
}

}  // namespace

// pose after signed distance d along a segment of kind k from (x0, y0, th0)
void advance_pose(int kind, double rho, double x0, double y0, double th0, double d, double& x,
             double& y, double& th) {
  if (kind == 0) {
    x = x0 + d * std::cos(th0);
    y = y0 + d * std::sin(th0);
    th = th0;
    return;
  }
  const double kappa = kind / rho;
  th = th0 + kappa * d;
  x = x0 + (std::sin(th) - std::sin(th0)) / kappa;
  y = y0 - (std::cos(th) - std::cos(th0)) / kappa;
}

namespace {

void advance(int kind, double rho, double x0, double y0, double th0, double d, double& x,
             double& y, double& th) {
  advance_pose(kind, rho, x0, y0, th0, d, x, y, th);
}

// the profile time at which the distance travelled reaches s (bisection; s(t) is monotone)
double time_at(const SpeedProfile& p, double s) {
  double lo = 0.0, hi = p.duration_s();
  if (s <= 0.0) return 0.0;
  if (s >= p.length_m()) return hi;
  for (int i = 0; i < 200 && hi - lo > 1e-15 * std::max(1.0, hi); ++i) {
    const double mid = 0.5 * (lo + hi);
    (p.at(mid).s < s ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace

std::shared_ptr<const ManeuverPlan> ManeuverPlan::plan(const ManeuverSpec& spec,
                                                       const std::array<double, 3>& start,
                                                       const std::string& field,
                                                       const PlanningSpace* space) {
  spec.validate_against(start, field);
  const bool around = space && !space->obstacles.empty();
  auto plan = std::shared_ptr<ManeuverPlan>(new ManeuverPlan());
  plan->rho_ = spec.turning_radius_m;
  const double rho = spec.turning_radius_m;
  double x = start[0], y = start[1], th = start[2];
  const std::vector<Raw> raw =
      around ? plan_around_obstacles(spec, start, *space, field) : plan_segments(spec, start);
  for (const Raw& r : raw) {
    const double len = std::abs(r.signed_length_m);
    if (len < kMinSegment_m) continue;
    const double sigma = r.signed_length_m < 0.0 ? -1.0 : 1.0;
    if (plan->stretches_.empty() || plan->stretches_.back().sigma != sigma) {
      plan->stretches_.emplace_back();
      plan->stretches_.back().sigma = sigma;
    }
    Stretch& st = plan->stretches_.back();
    Segment seg;
    seg.kind = r.kind;
    seg.length_m = len;
    seg.x0_m = x;
    seg.y0_m = y;
    seg.theta0_rad = th;
    seg.s0_m = st.segments.empty() ? 0.0 : st.segments.back().s0_m + st.segments.back().length_m;
    st.segments.push_back(seg);
    advance(r.kind, rho, x, y, th, sigma * len, x, y, th);
  }
  plan->end_ = {x, y, th};
  // one rest-to-rest profile per stretch; the speed limit on arcs keeps a_lat bounded
  const double v_arc = std::min(spec.max_speed_m_per_s, std::sqrt(spec.max_lateral_accel_m_per_s2 * rho));
  // the grid of 5 cm nodes, counted before it is made
  {
    double nodes = 0.0;
    for (const Stretch& st : plan->stretches_)
      for (const Segment& seg : st.segments) nodes += std::max(2.0, std::ceil(seg.length_m / 0.05));
    if (!(nodes <= static_cast<double>(SpeedProfile::kMaxNodes - 1)))
      throw InvalidInput(field + ".goal",
                         "[" + format_number(spec.goal[0]) + ", " + format_number(spec.goal[1]) +
                             ", " + format_number(spec.goal[2]) + "]",
                         "needs a path of " + format_number(nodes * 0.05) +
                             " m; at most 1e5 m are supported");
  }
  for (Stretch& st : plan->stretches_) {
    std::vector<double> s_grid, limit;
    for (std::size_t k = 0; k < st.segments.size(); ++k) {
      const Segment& seg = st.segments[k];
      const double v = seg.kind == 0 ? spec.max_speed_m_per_s : v_arc;
      const int n = std::max(2, static_cast<int>(std::ceil(seg.length_m / 0.05)));
      // nodes every 5 cm or less; a junction node takes the arc limit (the tighter one), and
      // where the curvature jumps, the speed at which w_r steps by max_turn_rate_step
      double v_end = v_arc;
      if (k + 1 < st.segments.size() && st.segments[k + 1].kind != seg.kind) {
        const double dkappa = std::abs(st.segments[k + 1].kind - seg.kind) / rho;
        v_end = std::min(v_end, spec.max_turn_rate_step_rad_per_s / dkappa);
      }
      for (int i = s_grid.empty() ? 0 : 1; i <= n; ++i) {
        s_grid.push_back(seg.s0_m + seg.length_m * i / n);
        limit.push_back(i == n ? v_end : i == 0 ? v_arc : v);
      }
    }
    st.profile = SpeedProfile(s_grid, limit, spec.max_accel_m_per_s2, spec.max_jerk_m_per_s3);
    for (Segment& seg : st.segments) {
      seg.t0_s = time_at(st.profile, seg.s0_m);
      seg.t1_s = time_at(st.profile, seg.s0_m + seg.length_m);
    }
    st.segments.front().t0_s = 0.0;
    st.segments.back().t1_s = st.profile.duration_s();
  }
  return plan;
}

ReferenceSample ManeuverPlan::sample(std::size_t st_i, std::size_t seg_i, double tau) const {
  const Stretch& st = stretches_[st_i];
  const Segment& seg = st.segments[seg_i];
  const ProfileState p = st.profile.at(seg.t0_s + tau);
  const double d = st.sigma * (p.s - seg.s0_m);
  ReferenceSample r;
  advance(seg.kind, rho_, seg.x0_m, seg.y0_m, seg.theta0_rad, d, r.x, r.y, r.theta);
  const double kappa = seg.kind / rho_;
  r.v = st.sigma * p.s_dot;
  r.w = kappa * r.v;
  r.v_dot = st.sigma * p.s_ddot;
  r.w_dot = kappa * r.v_dot;
  return r;
}

double ManeuverPlan::total_length_m() const {
  double l = 0.0;
  for (const Stretch& st : stretches_) l += st.profile.length_m();
  return l;
}

std::string ManeuverPlan::word() const {
  std::string w;
  for (const Stretch& st : stretches_)
    for (const Segment& seg : st.segments) {
      if (!w.empty()) w += ' ';
      w += seg.kind > 0 ? 'L' : seg.kind < 0 ? 'R' : 'S';
      w += st.sigma > 0 ? '+' : '-';
    }
  return w;
}

}  // namespace nhtrack
