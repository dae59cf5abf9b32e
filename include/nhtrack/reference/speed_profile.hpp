// A rest-to-rest time law s(t) along a path of length L [m], bounded in speed, acceleration
// and jerk, with a continuous acceleration and jerk (so v_dot_r is continuous, and so is its
// rate). Reusable for any stretch that starts and ends at rest (waypoints, and the stretches
// between cusps of a manoeuvre: there v_r = sigma ds/dt with sigma = -1 on reverse stretches).
//
// Inputs: a grid 0 = s_0 < ... < s_N = L with a speed limit c_k > 0 [m/s] at each node (for a
// path: min(max_speed, sqrt(a_lat/|kappa|)) around s_k), the acceleration bound a [m/s^2] and
// the jerk bound j [m/s^3]. Construction:
//   1. Window T = 2a/j [s]. The limits are eroded: c'_k = min{c_i : |s_i - s_k| <= 2VT + 2ds},
//      V = max c, ds = largest grid step.
//   2. Base profile g = v0^2 on the grid by the forward-backward pass
//      g_0 = g_N = 0,  g_{k+1} <= g_k + 2 a ds_k,  g_k <= g_{k+1} + 2 a ds_k,  g_k <= c'_k^2,
//      linear in s on each cell: constant acceleration a_k = (g_{k+1} - g_k)/(2 ds_k) for
//      dt_k = 2 ds_k/(v0_k + v0_{k+1}). This gives s0(t) on [0, T0] with |s0''| <= a and an
//      acceleration that jumps from cell to cell.
//   3. The time law is s0 smoothed twice by a moving average of width T (one triangular window
//      of width 2T; s0 = 0 before 0 and L after T0), for t in [0, T0 + 2T]. With F = int s0,
//      G = int F and the second difference D2 q(t) = q(t) - 2 q(t - T) + q(t - 2T):
//        s = D2 G / T^2,   ds/dt = D2 F / T^2,   d2s/dt2 = D2 s0 / T^2,   d3s/dt3 = D2 s0' / T^2.
//      The acceleration and the jerk are continuous (s0 and s0' are), and all four vanish at
//      0 and at T0 + 2T: the stretch starts and ends at rest.
// Bounds (exact): d2s/dt2 is a weighted mean of s0'' over [t - 2T, t], so |d2s/dt2| <= a; the
// jerk is the difference of the means of s0'' over two adjacent windows of length T, divided
// by T, so |d3s/dt3| <= 2a/T = j. The speed is a weighted mean of s0' over [t - 2T, t], and
// every s0 there lies within 2VT of s(t), so ds/dt <= the eroded limit <= the limit at every
// node within ds of s(t): the limit holds at the grid nodes (the caller samples it finely
// enough). F and G are kept in double-double, so s(t) keeps full precision.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

namespace nhtrack {

struct ProfileState {
  double s = 0.0;        // m
  double s_dot = 0.0;    // m/s
  double s_ddot = 0.0;   // m/s^2
  double s_dddot = 0.0;  // m/s^3
};

class SpeedProfile {
 public:
  // Limits (docs/scenarios.md): the window T = 2a/j must be at least kMinWindow_s (so
  // j <= 200 a for T >= 10 ms; shorter windows lose the pose continuity between the pieces
  // cut at the kinks), and the grid at most kMaxNodes nodes.
  static constexpr double kMinWindow_s = 0.01;
  // The range of a speed, acceleration or jerk limit in a scenario (m/s, m/s^2, m/s^3): below
  // 1e-6 a path of a metre takes longer than 11 days (a denormal limit made durations infinite
  // and piece poses NaN), above 1e6 nothing a robot does is limited.
  static constexpr double kMinLimit = 1e-6;
  static constexpr double kMaxLimit = 1e6;
  static constexpr std::size_t kMaxNodes = 2'000'001;
  SpeedProfile() = default;
  // Throws std::invalid_argument on a bad grid or non-positive bounds (callers validate first).
  SpeedProfile(std::span<const double> s_m, std::span<const double> limit_m_per_s,
               double max_accel_m_per_s2, double max_jerk_m_per_s3);

  double duration_s() const { return t0_ + 2.0 * window_; }  // T0 + 2T
  double length_m() const { return length_; }
  double window_s() const { return window_; }
  double peak_speed_m_per_s() const { return peak_; }
  // s and its first three time derivatives at t [s] (clamped to [0, duration]).
  ProfileState at(double t) const;
  // The times in (0, duration) where d4s/dt4 = D2 s0''/T^2 jumps: where s0'' jumps (t = 0, the
  // knots between cells of different acceleration, T0), shifted by 0, T and 2T; sorted, each
  // once. s, ..., d3s/dt3 are continuous there, but a reference that feeds v_dot_r to the torque
  // layer gives a right-hand side whose third time derivative jumps there, so a caller can cut
  // its pieces there (Reference::maneuver does) for the integrators to restart on them.
  std::vector<double> kinks_s() const;

 private:
  struct Base {
    double s = 0.0, v = 0.0, a = 0.0;  // s0, s0', s0''
    double f_hi = 0.0, f_lo = 0.0;     // F = int_0^t s0
    double g_hi = 0.0, g_lo = 0.0;     // G = int_0^t F
  };
  Base base(double t) const;

  std::vector<double> tk_, sk_, vk_, ak_, fhi_, flo_, ghi_, glo_;  // base knots
  double t0_ = 0.0, length_ = 0.0, window_ = 1.0, peak_ = 0.0;
};

}  // namespace nhtrack
