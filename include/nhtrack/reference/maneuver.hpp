// A planned manoeuvre between two poses (issue 10): the shortest Reeds-Shepp path (forward
// and reverse, OMPL's ReedsSheppStateSpace::reedsShepp) or Dubins path (forward only, OMPL's
// DubinsStateSpace::dubins) of turning radius rho [m], timed by rest-to-rest speed profiles.
//
// Geometry. The planner returns segments of kind k in {left, straight, right} and signed
// length l_i [m] (l < 0: driven in reverse). A segment starting at (x0, y0, th0), after a
// signed distance d along it (d = sigma s, s >= 0 the distance travelled, sigma = sign l):
//   kappa = +1/rho (left), 0 (straight), -1/rho (right)        [1/m, w per unit of v]
//   theta = th0 + kappa d
//   straight: x = x0 + d cos th0,               y = y0 + d sin th0
//   arc:      x = x0 + (sin theta - sin th0)/kappa, y = y0 - (cos theta - cos th0)/kappa
// so dx/dd = cos theta, dy/dd = sin theta, dtheta/dd = kappa exactly. theta is continuous
// from the start heading (never wrapped); the goal is reached modulo 2 pi.
//
// Timing. Consecutive segments of the same sign form a stretch; the stretches are separated
// by cusps. Each stretch is timed by one SpeedProfile (speed_profile.hpp) over its length,
// bounded by max_speed, max_accel and max_jerk (and sqrt(max_lateral_accel rho) on arcs),
// starting and ending at rest with a continuous acceleration. Where the curvature jumps by
// dkappa inside a stretch (arc to straight: 1/rho, left to right: 2/rho) the speed is at most
// max_turn_rate_step / |dkappa|, so that w_r steps by at most max_turn_rate_step [rad/s] there
// (a step the torque layer follows within its limits; a left-right switch at full speed asks
// for 2 v/rho at once, 1.2 rad/s for park_bay, and saturated the shipped motors).
// With s(t), s', s'' from it:
//   v_r = sigma s',  w_r = kappa v_r,  v_r dot = sigma s'',  w_r dot = kappa v_r dot.
// So v_r < 0 on reverse stretches and v_r = v_r dot = 0 at every cusp: no torque spike there.
// w_r jumps (by at most max_turn_rate_step) where the curvature jumps: each segment is its own
// piece, so the simulator restarts its integrator exactly there. After the last stretch the
// reference holds the reached pose (the goal, with the continuous heading).
#pragma once

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "nhtrack/reference/speed_profile.hpp"

namespace nhtrack {

struct ReferenceSample;

enum class ManeuverPlanner { kReedsShepp, kDubins };
const char* to_string(ManeuverPlanner p);  // reeds_shepp, dubins
// The planner used when the scenario has obstacles (obstacle_planner.hpp).
enum class ObstaclePlanner { kRrtStar, kInformedRrtStar };
const char* to_string(ObstaclePlanner p);  // rrt_star, informed_rrt_star
struct PlanningSpace;

struct ManeuverSpec {
  ManeuverPlanner planner = ManeuverPlanner::kReedsShepp;
  std::optional<std::array<double, 3>> start;  // [x_m, y_m, theta_rad]; unset: initial_state
  std::array<double, 3> goal{0.0, 0.0, 0.0};   // [x_m, y_m, theta_rad]
  double turning_radius_m = 1.0;
  double max_speed_m_per_s = 0.5;
  double max_accel_m_per_s2 = 0.5;
  double max_lateral_accel_m_per_s2 = 0.5;
  double max_jerk_m_per_s3 = 1.0;
  // The largest step of w_r = kappa v_r where the curvature jumps inside a stretch (arc to
  // straight, left to right) [rad/s], > 0: the speed there is held below it / |dkappa|.
  double max_turn_rate_step_rad_per_s = 0.3;
  // Used only with obstacles (obstacle_planner.hpp): the clearance the planned footprint keeps
  // from every obstacle [m], >= 0; the algorithm; the wall-clock cap on planning [s], > 0.
  double min_clearance_m = 0.05;
  ObstaclePlanner obstacle_planner = ObstaclePlanner::kRrtStar;
  double plan_time_budget_s = 5.0;

  // Limits (docs/scenarios.md), checked before OMPL is called: turning_radius_m from 0.01 m
  // to 1000 m and
  // >= 1/1000 of the start-goal distance (OMPL's Reeds-Shepp code asserts on far goals in
  // units of the radius, and its path then misses the goal by more than 1e-9), the goal at
  // most 1e4 m away, max_jerk_m_per_s3 <= 200 max_accel_m_per_s2 (SpeedProfile::kMinWindow_s).
  static constexpr double kMinTurningRadius_m = 0.01;
  static constexpr double kMaxTurningRadius_m = 1000.0;  // the paths join up (tests) up to it
  static constexpr double kMaxDistanceInRadii = 1000.0;
  static constexpr double kMaxDistance_m = 1e4;

  bool operator==(const ManeuverSpec&) const = default;
  // Throws InvalidInput (fields under `field`) for non-finite values and non-positive limits.
  void validate(const std::string& field) const;
  // validate(), and the limits that need the start pose `from`.
  void validate_against(const std::array<double, 3>& from, const std::string& field) const;
};

class ManeuverPlan {
 public:
  struct Segment {
    int kind = 0;            // +1 left, 0 straight, -1 right
    double length_m = 0.0;   // > 0, distance travelled
    double x0_m = 0.0, y0_m = 0.0, theta0_rad = 0.0;  // pose at its start
    double s0_m = 0.0;       // distance from the start of its stretch
    double t0_s = 0.0;       // profile time at its start
    double t1_s = 0.0;       // profile time at its end
  };
  struct Stretch {
    double sigma = 1.0;      // +1 forward, -1 reverse
    std::vector<Segment> segments;
    SpeedProfile profile;
  };

  // Plans from `start` to spec.goal: the exact Reeds-Shepp (Dubins) path, or, when `space` has
  // obstacles, the path around them (obstacle_planner.hpp). Throws InvalidInput under `field`
  // for a bad spec or when no path is found.
  static std::shared_ptr<const ManeuverPlan> plan(const ManeuverSpec& spec,
                                                  const std::array<double, 3>& start,
                                                  const std::string& field,
                                                  const PlanningSpace* space = nullptr);

  const std::vector<Stretch>& stretches() const { return stretches_; }
  // Segment `seg` of stretch `st` at local time tau [s] from the segment's start.
  ReferenceSample sample(std::size_t st, std::size_t seg, double tau) const;
  // The reached pose: the goal's position, the start heading continued along the path.
  std::array<double, 3> end_pose() const { return end_; }
  double total_length_m() const;
  std::size_t num_cusps() const { return stretches_.empty() ? 0 : stretches_.size() - 1; }
  std::string word() const;  // e.g. "L+ S+ R- L-" (kind, sign)

 private:
  std::vector<Stretch> stretches_;
  std::array<double, 3> end_{0.0, 0.0, 0.0};
  double rho_ = 1.0;
};

}  // namespace nhtrack
