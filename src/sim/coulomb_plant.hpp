// Internal: the ideal plant with Coulomb wheel friction, over one segment [t0, t1] with the
// command u = (u_R, u_L) [N m] held (sampled_plants.hpp's IdealPlant, mode coulomb).
//
// The model. Wheel speeds omega = (omega_R, omega_L) = ((v + R w)/r, (v - R w)/r) [rad/s]. Each
// wheel receives tau_a,i - b omega_i - f_i, with tau_a the lagged command (actuator.hpp), b the
// viscous and f_i the Coulomb friction torque [N m]:
//   slip (omega_i != 0):  f_i = c sign(omega_i);
//   stick (omega_i = 0):  |f_i| <= c, whatever keeps omega_i' = 0.
// Through (22) and (6), omega' = omega'_0 - A f, where omega'_0 is the wheel acceleration
// without Coulomb friction (disturbance, the robot's own viscous and centre-of-mass terms
// included) and A = T diag(1/M, 1/I) T^T [1/(kg m^2)], T = [[1, R], [1, -R]]/r:
//   A = [[1/M + R^2/I, 1/M - R^2/I], [1/M - R^2/I, 1/M + R^2/I]] / r^2   (symmetric, > 0).
//
// actuator.friction_solver: events (the default). Within a mode (each wheel stuck, or slipping
// with a fixed sign) the right-hand side is smooth, and the scenario's plant integrator
// (dop853 at its tolerance by default) integrates (x, y, theta, v, w, s, tau_aR, tau_aL) with
// f from the mode: c sigma_i for a slipping wheel, and for the stuck set S the solution of
// (A f)_S = (omega'_0 - A f_slip)_S. A mode ends at the first event, located by bisection on
// the integrator's dense output to 1e-15 relative (right end of the bracket):
//   a slipping wheel's sigma_i omega_i reaches 0;   a stuck wheel's |f_i| exceeds c.
// At the event (and at each segment's start) a wheel at zero speed is set exactly at rest and
// the new mode is Coulomb's law at zero speed, the linear complementarity problem over the
// wheels at rest Z: find f_Z with omega'_i = 0 and |f_i| <= c (stick), or f_i = c sigma_i with
// sigma_i omega'_i > 0 (slip). A is a P-matrix, so its solution is unique; the modes are tried
// in the order stick-stick, one stuck, slip-slip, and the first consistent one is taken.
// Between events the solution is the integrator's, so the error is its tolerance's, not the
// O(h) of a time step. Should a segment take more than kMaxEvents events (a chattering that a
// P-matrix LCP does not produce, kept as a guard), the rest of it is time-stepped as below and
// counted in fallback_segments().
//
// actuator.friction_solver: time_stepping (before the events solver, the only one): the scheme
// of actuator.hpp, with step actuator.friction_step_s (or less, so that it divides the
// segment): first order in the step.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include <Eigen/LU>

#include "nhtrack/sensing/actuator.hpp"
#include "nhtrack/control/pose_filter.hpp"
#include "nhtrack/sim/integrator.hpp"
#include "nhtrack/sim/simulator.hpp"

namespace nhtrack::detail {

class CoulombPlant {
 public:
  using State = std::array<double, 8>;  // x, y, theta, v, w, s, tau_aR, tau_aL
  static constexpr int kMaxEvents = 64;

  CoulombPlant(const RobotParams& robot, const ActuatorSpec& act, double v0, double w0)
      : p_(robot), act_(act) {
    const double r = p_.wheel_radius_m, R = p_.half_track_m;
    rest_[0] = v0 + R * w0 == 0.0;
    rest_[1] = v0 - R * w0 == 0.0;
    const double im = 1.0 / p_.mass_kg, ii = R * R / p_.yaw_inertia_kg_m2;
    a_ << im + ii, im - ii, im - ii, im + ii;
    a_ /= r * r;
  }

  // Events solver: kOk, or kStepLimit with err set when the integrator failed.
  Status advance_events(State& xs, double t0, double t1, const WheelTorques& cmd,
                        const Disturbance& dist, const IntegratorOptions& integ,
                        StepBudget& budget, std::string& err) {
    const double c = act_.coulomb_friction_n_m, tc = act_.time_constant_s;
    double t = t0;
    int events = 0;
    while (t < t1) {
      const Mode m = mode_at(xs, t, cmd, dist);
      auto sys = [&](const State& s, State& ds, double tt) {
        ++rhs_evals_;
        Vec2 f;
        rates(s, ds, tt, cmd, dist, m, f);
      };
      // whether wheel i's mode has ended at (s, tt): sigma omega <= 0, or |f| > c
      auto ended_wheel = [&](const State& s, double tt, int i) {
        if (!m.stuck[i]) return m.sigma[i] * wheel_speeds(s)(i) <= 0.0;
        const Vec2 f = stuck_friction(free_wheel_accel(s, tt, cmd, dist), m);
        return std::abs(f(i)) > c;
      };
      auto ended = [&](const State& s, double tt) {
        return ended_wheel(s, tt, 0) || ended_wheel(s, tt, 1);
      };
      State xe{};
      double te = t1;
      bool hit = false;
      auto observer = [&](double ta, double tb, const State& s, auto&& at) {
        if (!ended(s, tb)) return true;
        // bisection: ended() is false at lo (or lo is the step's start), true at hi
        double lo = ta, hi = tb;
        State xm = s;
        xe = s;
        while (hi - lo > 1e-15 * std::max(1.0, std::abs(hi))) {
          const double mid = 0.5 * (lo + hi);
          if (!(mid > lo && mid < hi)) break;
          at(mid, xm);
          if (ended(xm, mid)) {
            hi = mid;
            xe = xm;
          } else {
            lo = mid;
          }
        }
        te = hi;
        hit = true;
        return false;
      };
      const IntervalOutcome r = integrate_interval(integ, sys, xs, t, t1, budget, observer);
      steps_ += r.steps;
      if (r.kind == IntervalOutcome::kFailed) {
        err = r.message;
        return Status::kStepLimit;
      }
      if (!hit) {
        t = t1;
        rest_[0] = m.stuck[0];
        rest_[1] = m.stuck[1];
        set_at_rest(xs, rest_);
        break;
      }
      // the wheels at rest from here: the stuck ones, and a slipping one that reached 0
      for (int i = 0; i < 2; ++i) rest_[i] = m.stuck[i] || ended_wheel(xe, te, i);
      set_at_rest(xe, rest_);
      xs = xe;
      t = te;
      ++events_;
      if (++events > kMaxEvents) {
        ++fallback_segments_;
        advance_time_stepping(xs, t, t1, cmd, dist);
        const Vec2 om = wheel_speeds(xs);
        rest_[0] = om(0) == 0.0;
        rest_[1] = om(1) == 0.0;
        return Status::kOk;
      }
    }
    if (!(tc > 0.0)) {  // no lag: the applied torques are the command
      xs[6] = cmd.right_n_m;
      xs[7] = cmd.left_n_m;
    }
    return Status::kOk;
  }

  // The time-stepping scheme (actuator.hpp) with step actuator.friction_step_s.
  void advance_time_stepping(State& xs, double t0, double t1, const WheelTorques& cmd,
                             const Disturbance& dist) {
    const RobotParams& p = p_;
    const double r = p.wheel_radius_m, R = p.half_track_m;
    const long n =
        std::max(1L, static_cast<long>(std::ceil((t1 - t0) / act_.friction_step_s - 1e-9)));
    const double h = (t1 - t0) / static_cast<double>(n);
    const Mat2 nmat = (Mat2::Identity() + h * act_.viscous_friction_n_m_s * a_).inverse();
    const Mat2 bmat = nmat * a_;
    for (long k = 0; k < n; ++k) {
      const double t = t0 + static_cast<double>(k) * h;
      const LagStep lr = lag_step(xs[6], cmd.right_n_m, act_.time_constant_s, h);
      const LagStep ll = lag_step(xs[7], cmd.left_n_m, act_.time_constant_s, h);
      xs[6] = lr.end;
      xs[7] = ll.end;
      const double v = xs[3], w = xs[4];
      // the disturbance and the robot's own viscous terms as wheel-space accelerations
      const Vec2 d = dist.tau_bar_d(t);
      double av = (d(0) - p.friction_v_n_s_per_m * v) / p.mass_kg;
      double aw = (d(1) - p.friction_w_n_m_s * w) / p.yaw_inertia_kg_m2;
      if (p.com_offset_m != 0.0) {  // -C(x2) x2, explicit at the step's start
        av += p.com_offset_m * w * w;
        aw -= p.mass_kg * p.com_offset_m * v * w / p.yaw_inertia_kg_m2;
      }
      const Vec2 ad((av + R * aw) / r, (av - R * aw) / r);
      const Vec2 om((v + R * w) / r, (v - R * w) / r);
      const Vec2 free = nmat * (om + h * (a_ * Vec2(lr.mean, ll.mean)) + h * ad);
      const Vec2 imp = coulomb_impulse(bmat, free, act_.coulomb_friction_n_m * h);
      Vec2 op = free + bmat * imp;
      // a sticking wheel is at rest exactly (not to rounding)
      const double lim = act_.coulomb_friction_n_m * h;
      for (int i = 0; i < 2; ++i)
        if (std::abs(imp(i)) < lim * (1.0 - 1e-12)) op(i) = 0.0;
      const double v1 = 0.5 * r * (op(0) + op(1)), w1 = 0.5 * r * (op(0) - op(1)) / R;
      const Vec2 dq = PoseFilter::arc(xs[2], v1 * h, w1 * h);
      xs[0] += dq(0);
      xs[1] += dq(1);
      xs[2] += w1 * h;
      xs[3] = v1;
      xs[4] = w1;
      xs[5] += v1 * h;
      ++steps_;
    }
  }

  long rhs_evals() const { return rhs_evals_; }
  long steps() const { return steps_; }
  long events() const { return events_; }  // mode changes located (events solver)
  long fallback_segments() const { return fallback_segments_; }

 private:
  struct Mode {
    bool stuck[2] = {false, false};
    double sigma[2] = {1.0, 1.0};  // a slipping wheel's direction
  };

  Vec2 wheel_speeds(const State& s) const {
    const double r = p_.wheel_radius_m, R = p_.half_track_m;
    return {(s[3] + R * s[4]) / r, (s[3] - R * s[4]) / r};
  }
  // omega'_0: the wheel accelerations without Coulomb friction [rad/s^2]
  Vec2 free_wheel_accel(const State& s, double t, const WheelTorques& cmd,
                        const Disturbance& dist) const {
    const double r = p_.wheel_radius_m, R = p_.half_track_m;
    const double b = act_.viscous_friction_n_m_s;
    const bool lag = act_.time_constant_s > 0.0;
    const double tr = lag ? s[6] : cmd.right_n_m, tl = lag ? s[7] : cmd.left_n_m;
    const Vec2 om = wheel_speeds(s);
    const Vec2 tau_bar = generalized_from_wheel_torques(p_, {tr - b * om(0), tl - b * om(1)});
    const Vec2 acc = velocity_rate(p_, {s[3], s[4]}, tau_bar, dist.tau_bar_d(t));
    return {(acc(0) + R * acc(1)) / r, (acc(0) - R * acc(1)) / r};
  }
  // the friction of mode m (f) and the state's rates
  void rates(const State& s, State& ds, double t, const WheelTorques& cmd,
             const Disturbance& dist, const Mode& m, Vec2& f) const {
    const double r = p_.wheel_radius_m, R = p_.half_track_m;
    const double tc = act_.time_constant_s;
    const Vec2 a0 = free_wheel_accel(s, t, cmd, dist);
    f = stuck_friction(a0, m);
    Vec2 om_dot = a0 - a_ * f;
    for (int i = 0; i < 2; ++i)
      if (m.stuck[i]) om_dot(i) = 0.0;
    const double theta = s[2], v = s[3], w = s[4];
    ds[0] = v * std::cos(theta);
    ds[1] = v * std::sin(theta);
    ds[2] = w;
    ds[3] = 0.5 * r * (om_dot(0) + om_dot(1));
    ds[4] = 0.5 * r * (om_dot(0) - om_dot(1)) / R;
    ds[5] = v;
    ds[6] = tc > 0.0 ? (cmd.right_n_m - s[6]) / tc : 0.0;
    ds[7] = tc > 0.0 ? (cmd.left_n_m - s[7]) / tc : 0.0;
  }
  // f for mode m: c sigma on a slipping wheel; a stuck wheel's solves omega'_i = 0
  Vec2 stuck_friction(const Vec2& a0, const Mode& m) const {
    const double c = act_.coulomb_friction_n_m;
    Vec2 f(m.stuck[0] ? 0.0 : c * m.sigma[0], m.stuck[1] ? 0.0 : c * m.sigma[1]);
    if (m.stuck[0] && m.stuck[1]) return a_.inverse() * a0;
    for (int i = 0; i < 2; ++i) {
      const int j = 1 - i;
      if (m.stuck[i]) f(i) = (a0(i) - a_(i, j) * f(j)) / a_(i, i);
    }
    return f;
  }
  // The wheels flagged at rest have omega_i = 0 exactly (v and w from the other's speed).
  void set_at_rest(State& s, const bool rest[2]) const {
    const double r = p_.wheel_radius_m, R = p_.half_track_m;
    if (rest[0] && rest[1]) {
      s[3] = s[4] = 0.0;
    } else if (rest[0] || rest[1]) {
      const Vec2 om = wheel_speeds(s);
      const double other = rest[0] ? om(1) : om(0);
      s[3] = 0.5 * r * other;
      s[4] = (rest[0] ? -0.5 : 0.5) * r * other / R;
    }
  }
  // The mode from (s, t): the wheels at rest (rest_) by the complementarity problem above,
  // the others slipping with their sign.
  Mode mode_at(const State& s, double t, const WheelTorques& cmd, const Disturbance& dist) const {
    const double c = act_.coulomb_friction_n_m;
    const Vec2 om = wheel_speeds(s);
    Mode m;
    for (int i = 0; i < 2; ++i) m.sigma[i] = om(i) > 0.0 ? 1.0 : -1.0;
    if (!rest_[0] && !rest_[1]) return m;
    const Vec2 a0 = free_wheel_accel(s, t, cmd, dist);
    auto consistent = [&](const Mode& cand) {
      const Vec2 f = stuck_friction(a0, cand);
      const Vec2 od = a0 - a_ * f;
      for (int i = 0; i < 2; ++i) {
        if (cand.stuck[i]) {
          if (!(std::abs(f(i)) <= c)) return false;
        } else if (rest_[i] && !(cand.sigma[i] * od(i) > 0.0)) {
          return false;
        }
      }
      return true;
    };
    // candidates: a wheel at rest sticks or slips either way; a moving one keeps its sign
    Mode best = m;
    best.stuck[0] = rest_[0];
    best.stuck[1] = rest_[1];
    const double signs[3] = {0.0, 1.0, -1.0};  // 0: stuck
    for (int k = 0; k < 9; ++k) {
      const double g0 = signs[k / 3], g1 = signs[k % 3];
      if ((g0 == 0.0 && !rest_[0]) || (g1 == 0.0 && !rest_[1])) continue;
      if ((!rest_[0] && g0 != m.sigma[0]) || (!rest_[1] && g1 != m.sigma[1])) continue;
      Mode cand;
      cand.stuck[0] = g0 == 0.0;
      cand.stuck[1] = g1 == 0.0;
      cand.sigma[0] = g0 == 0.0 ? 1.0 : g0;
      cand.sigma[1] = g1 == 0.0 ? 1.0 : g1;
      if (consistent(cand)) return cand;  // stuck candidates first: a tie goes to sticking
    }
    return best;  // none consistent only through rounding at a boundary: stay at rest
  }

  const RobotParams& p_;
  const ActuatorSpec& act_;
  Mat2 a_;
  long rhs_evals_ = 0, steps_ = 0, events_ = 0, fallback_segments_ = 0;
  // the wheels at rest at the end of the last segment (initially: the initial speeds' zeros)
  bool rest_[2] = {false, false};
};

}  // namespace nhtrack::detail
