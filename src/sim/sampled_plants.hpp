// Internal: the two plants of the sampled-data loop behind one interface. Each advances over a
// segment [t0, t1] with one command held (the loop cuts a period at latency switches), applies
// the actuator model (sensing/actuator.hpp) and reports the wheel angles the encoders read.
//
// Ideal plant, three integrations (chosen once from the scenario):
//   exact     every actuator key at its default and no encoders: the reduced model (6) in
//             (x, y, theta, v, w), integrated with tau_bar held, as before the actuator layer;
//   smooth    lag and/or viscous wheel friction, or encoders read: (x, y, theta, v, w, s,
//             tau_aR, tau_aL), s = arc length (wheel angles phi_R,L = (s +- R (theta -
//             theta0)) / r), tau_a the lagged torques, with the wheel torques
//             tau_i - b omega_i mapped through (22);
//   coulomb   Coulomb friction (coulomb_plant.hpp): the plant integrator between located
//             stick-slip events (actuator.friction_solver events), or the time-stepping
//             scheme of actuator.hpp with step actuator.friction_step_s (time_stepping).
// The integrator's message names the time of a failure.
// Below the plants: the command path ahead of them (quantisation, latency), also shared.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/LU>

#include "nhtrack/core/error.hpp"
#include "nhtrack/sensing/actuator.hpp"
#include "nhtrack/sensing/sensing.hpp"
#include "nhtrack/sim/integrator.hpp"
#include "nhtrack/sim/simulator.hpp"
#include "coulomb_plant.hpp"

#ifdef NHTRACK_HAVE_MUJOCO
#include "nhtrack/sim/mujoco_plant.hpp"
#endif

namespace nhtrack::detail {

// control.plant_integrator auto: the exact mode's held period [t0, t0 + h], tau_bar constant,
// by one step of the s = 4 stage Gauss-Legendre collocation method (order 2s = 8). The model
// is triangular: v' = (tau_1 + d_1(t))/M - alpha v and w' likewise (alpha = b_v/M, beta =
// b_w/I) are linear and depend on t alone through the disturbance; theta' = w; x', y' depend
// on v and theta, and nothing depends on x, y. So the implicit stage equations are solved
// exactly, with no iteration:
//   V = (I + alpha h A)^-1 (v0 1 + h A g_v),   g_v,j = (tau_1 + d_1(t0 + c_j h))/M   (W alike),
//   Theta = theta0 + h A W,
//   v1 = v0 + h b.(g_v - alpha V),   theta1 = theta0 + h b.W,   x1 = x0 + h b.(V cos Theta),
// which is the Gauss-Legendre step of the whole 5-state system, to rounding: 4 disturbance
// evaluations and 4 sincos per period, against dop853's 12 to 14 right-hand sides.
// The local error of the step is estimated a priori (not a bound) by the Gauss quadrature error
// constant c_s = (s!)^4 / ((2s+1) ((2s)!)^3) times h^(2s+1) times the 2s-th derivative,
// estimated as amplitude times rate^(2s) for each part of the solution: the state's own rates
// (|w| over the period, alpha, beta) with the velocities and accelerations, and each term of
// the disturbance with its own rate (omega; sqrt(2) for e^-t sin t; 2|t| + 4 for e^-t^2, whose
// 8th derivative is H_8(t) e^-t^2).
class HeldGaussLegendre {
 public:
  static constexpr int kStages = 4;
  HeldGaussLegendre() {
    using L = long double;
    using ML = Eigen::Matrix<L, kStages, kStages>;
    using VL = Eigen::Matrix<L, kStages, 1>;
    const L r = std::sqrt(L(6) / L(5)) * L(2) / L(7);
    const L xb = std::sqrt(L(3) / L(7) + r), xs = std::sqrt(L(3) / L(7) - r);
    const VL c(L(0.5) * (1 - xb), L(0.5) * (1 - xs), L(0.5) * (1 + xs), L(0.5) * (1 + xb));
    ML vand;  // row k: c_j^k
    for (int k = 0; k < kStages; ++k)
      for (int j = 0; j < kStages; ++j) vand(k, j) = std::pow(c(j), k);
    const Eigen::PartialPivLU<ML> lu(vand);
    VL rhs;
    for (int k = 0; k < kStages; ++k) rhs(k) = L(1) / L(k + 1);
    const VL b = lu.solve(rhs);  // sum_j b_j c_j^k = 1/(k+1)
    for (int i = 0; i < kStages; ++i) {
      for (int k = 0; k < kStages; ++k) rhs(k) = std::pow(c(i), k + 1) / L(k + 1);
      const VL a = lu.solve(rhs);  // sum_j a_ij c_j^k = c_i^(k+1)/(k+1)
      for (int j = 0; j < kStages; ++j) a_(i, j) = static_cast<double>(a(j));
      c_(i) = static_cast<double>(c(i));
      b_(i) = static_cast<double>(b(i));
    }
  }
  static constexpr double error_constant() {
    // (4!)^4 / (9 (8!)^3)
    return 331776.0 / (9.0 * 40320.0 * 40320.0 * 40320.0);
  }
  // The step's matrices for period h and damping rates alpha, beta [1/s]. Two sets are kept (a
  // period cut by a latency switch alternates between two lengths); a set is reused while h is
  // within the rounding of the times it is the difference of, 1e-12 h + 16 eps |t| (t1 - t0 of
  // equal periods differs in its last bits). A reused set advances the state by its own h,
  // the same for every such period, so the plant's time does not drift from the loop's: over N
  // periods the two differ by N times the rounding of 1/rate (4e-13 s in 1 h at 1 kHz).
  void prepare(double h, double t_abs, double alpha, double beta) {
    const double slack = 1e-12 * h + 16.0 * std::numeric_limits<double>::epsilon() * std::abs(t_abs);
    for (int k = 0; k < 2; ++k)
      if (std::abs(h - set_[k].h) <= slack) {
        cur_ = k;
        return;
      }
    cur_ = next_;
    next_ = 1 - next_;
    Set& z = set_[cur_];
    z.h = h;
    for (int j = 0; j < kStages; ++j) {
      z.sin_ch(j) = std::sin(c_(j) * h);
      z.cos_ch(j) = std::cos(c_(j) * h);
    }
    const Mat4 ha = h * a_;
    const Mat4 kv = (Mat4::Identity() + alpha * ha).inverse();
    const Mat4 kw = (Mat4::Identity() + beta * ha).inverse();
    z.pv = kv * ha;
    z.pw = kw * ha;
    z.qv = kv * Vec4::Ones();
    z.qw = kw * Vec4::Ones();
    z.ha = ha;
    z.hb = h * b_;
  }
  double node(int i) const { return c_(i); }
  // sin and cos of t0 + c_i h from those of t0 (angle sum)
  void node_trig(int i, double sin_t0, double cos_t0, double& sin_t, double& cos_t) const {
    const Set& z = set_[cur_];
    sin_t = sin_t0 * z.cos_ch(i) + cos_t0 * z.sin_ch(i);
    cos_t = cos_t0 * z.cos_ch(i) - sin_t0 * z.sin_ch(i);
  }
  // one step from (x, y, theta, v, w) with the forcing g_v, g_w [m/s^2, rad/s^2] at the nodes
  void step(std::array<double, 5>& s, const Vec4& gv, const Vec4& gw, double alpha,
            double beta) const {
    const Set& z = set_[cur_];
    const Vec4 v = z.qv * s[3] + z.pv * gv;
    const Vec4 w = z.qw * s[4] + z.pw * gw;
    const Vec4 dth = z.ha * w;  // Theta_j - theta0
    double dx = 0.0, dy = 0.0;
    if (dth.cwiseAbs().maxCoeff() <= 0.1) {
      // sin Theta_j and cos Theta_j by the angle sum, with those of the small angle by their
      // Taylor polynomials to degree 9 and 10 (remainders below 0.1^11 / 11! = 2.5e-19)
      const double s0 = std::sin(s[2]), c0 = std::cos(s[2]);
      for (int j = 0; j < kStages; ++j) {
        const double d = dth(j), d2 = d * d;
        const double sd = d * (1.0 - d2 / 6.0 * (1.0 - d2 / 20.0 * (1.0 - d2 / 42.0 * (1.0 - d2 / 72.0))));
        const double cd =
            1.0 - d2 / 2.0 * (1.0 - d2 / 12.0 * (1.0 - d2 / 30.0 * (1.0 - d2 / 56.0 * (1.0 - d2 / 90.0))));
        dx += z.hb(j) * v(j) * (c0 * cd - s0 * sd);
        dy += z.hb(j) * v(j) * (s0 * cd + c0 * sd);
      }
    } else {
      for (int j = 0; j < kStages; ++j) {
        const double th = s[2] + dth(j);
        dx += z.hb(j) * v(j) * std::cos(th);
        dy += z.hb(j) * v(j) * std::sin(th);
      }
    }
    s[0] += dx;
    s[1] += dy;
    s[2] += z.hb.dot(w);
    s[3] += z.hb.dot(gv - alpha * v);
    s[4] += z.hb.dot(gw - beta * w);
  }

 private:
  using Mat4 = Eigen::Matrix<double, kStages, kStages>;
  using Vec4 = Eigen::Matrix<double, kStages, 1>;
  struct Set {
    double h = -1.0;
    Mat4 pv, pw, ha;
    Vec4 qv, qw, hb, sin_ch, cos_ch;
  };
  Mat4 a_;
  Vec4 b_, c_;
  std::array<Set, 2> set_;
  int cur_ = 0, next_ = 0;
};

class IdealPlant {
 public:
  enum class Mode { kExact, kSmooth, kCoulomb };

  explicit IdealPlant(const Scenario& sc) : sc_(sc), act_(sc.actuator), dist_{sc.disturbance} {
    const auto& i = sc.initial_state;
    x_ = {i.x_m, i.y_m, i.theta_rad, i.v_m_per_s, i.w_rad_per_s};
    xs_ = {i.x_m, i.y_m, i.theta_rad, i.v_m_per_s, i.w_rad_per_s, 0.0, 0.0, 0.0};
    theta0_ = i.theta_rad;
    if (act_.coulomb_friction_n_m > 0.0) mode_ = Mode::kCoulomb;
    else if (!act_.is_ideal() || sc.sensing.uses_encoders()) mode_ = Mode::kSmooth;
  }
  Mode mode() const { return mode_; }
  Pose pose() const {
    if (mode_ == Mode::kExact) return {x_[0], x_[1], x_[2]};
    return {xs_[0], xs_[1], xs_[2]};
  }
  Velocity velocity() const {
    if (mode_ == Mode::kExact) return {x_[3], x_[4]};
    return {xs_[3], xs_[4]};
  }
  WheelAngles wheel_angles() const {
    const double r = sc_.robot.wheel_radius_m, R = sc_.robot.half_track_m;
    const double dth = (mode_ == Mode::kExact ? x_[2] : xs_[2]) - theta0_;
    return {(xs_[5] + R * dth) / r, (xs_[5] - R * dth) / r};
  }
  // kStepLimit (with message) if the integrator failed
  Status advance(double t0, double t1, const Vec2& tau_bar, const WheelTorques& wheels,
                 std::string& err) {
    if (mode_ == Mode::kExact) return advance_exact(t0, t1, tau_bar, err);
    if (mode_ == Mode::kSmooth) return advance_smooth(t0, t1, wheels, err);
    if (act_.friction_solver == ActuatorSpec::FrictionSolver::kEvents)
      return coulomb_.advance_events(xs_, t0, t1, wheels, dist_, integ_, budget_, err);
    coulomb_.advance_time_stepping(xs_, t0, t1, wheels, dist_);
    return Status::kOk;
  }
  PlantInfo info() const {
    PlantInfo p;
    p.type = "ideal";
    p.effective_mass_kg = sc_.robot.mass_kg;
    p.effective_yaw_inertia_kg_m2 = sc_.robot.yaw_inertia_kg_m2;
    p.total_mass_kg = sc_.robot.mass_kg;
    return p;
  }
  long rhs_evals() const { return rhs_evals_ + coulomb_.rhs_evals(); }
  const CoulombPlant& coulomb() const { return coulomb_; }
  // periods of the exact mode advanced by HeldGaussLegendre and by the integrator
  long held_periods() const { return held_periods_; }
  long integrator_periods() const { return integrator_periods_; }
  long steps() const { return steps_ + coulomb_.steps(); }
  double max_tilt_rad() const { return 0.0; }  // the planar model cannot tip

 private:
  Status finish(const IntervalOutcome& r, std::string& err) {
    steps_ += r.steps;
    err = r.message;
    return r.kind == IntervalOutcome::kDone ? Status::kOk : Status::kStepLimit;
  }
  // control.plant_integrator auto: the Gauss-Legendre step's local-error estimate (see
  // HeldGaussLegendre) for this period
  double held_error_estimate(double t0, double t1, const Vec2& tau_bar) const {
    const RobotParams& p = sc_.robot;
    const double h = t1 - t0;
    const double v = std::abs(x_[3]), w = std::abs(x_[4]);
    double d1 = 0.0, d2 = 0.0, dist_part = 0.0;
    auto pow8 = [](double z) {
      const double z2 = z * z, z4 = z2 * z2;
      return z4 * z4;
    };
    if (dist_.p.enabled) {
      const DisturbanceParams& d = dist_.p;
      const double tr = std::abs(d.transient_gain) * std::exp(-t0);
      const double tg = std::abs(d.transient_gain) * std::exp(-t0 * t0);
      const double tm = std::max(std::abs(t0), std::abs(t1));
      d1 = std::abs(d.offset) + std::abs(d.amplitude) + tr;
      d2 = std::abs(d.offset) + std::abs(d.amplitude) + tg;
      const double per_mass = 1.0 / p.mass_kg + 1.0 / p.yaw_inertia_kg_m2;
      dist_part = per_mass * (std::abs(d.amplitude) * pow8(std::abs(d.frequency_rad_per_s) * h) +
                              tr * pow8(std::sqrt(2.0) * h)) +
                  tg / p.yaw_inertia_kg_m2 * pow8((2.0 * tm + 4.0) * h);
    }
    const double a_v = (std::abs(tau_bar(0)) + d1 + p.friction_v_n_s_per_m * v) / p.mass_kg;
    const double a_w = (std::abs(tau_bar(1)) + d2 + p.friction_w_n_m_s * w) / p.yaw_inertia_kg_m2;
    const double rate = std::max({w + h * a_w, alpha_, beta_});
    const double state_part = (v + w + h * (a_v + a_w) + a_v + a_w) * pow8(rate * h);
    return HeldGaussLegendre::error_constant() * h * (state_part + dist_part);
  }
  // the held step needs the v and w equations linear and decoupled: not with C(x2) (d != 0)
  bool use_held(double t0, double t1, const Vec2& tau_bar) const {
    return held_ && sc_.robot.com_offset_m == 0.0 && held_error_estimate(t0, t1, tau_bar) <= held_tol_;
  }
  void advance_held(double t0, double t1, const Vec2& tau_bar) {
    const RobotParams& p = sc_.robot;
    const double h = t1 - t0;
    gl_.prepare(h, t1, alpha_, beta_);
    Eigen::Vector4d gv, gw;
    const double sin_t0 = std::sin(t0), cos_t0 = std::cos(t0);
    for (int j = 0; j < HeldGaussLegendre::kStages; ++j) {
      double sin_t, cos_t;
      gl_.node_trig(j, sin_t0, cos_t0, sin_t, cos_t);
      const Vec2 d = dist_.tau_bar_d(t0 + gl_.node(j) * h, sin_t, cos_t);
      gv(j) = (tau_bar(0) + d(0)) / p.mass_kg;
      gw(j) = (tau_bar(1) + d(1)) / p.yaw_inertia_kg_m2;
    }
    gl_.step(x_, gv, gw, alpha_, beta_);
    rhs_evals_ += HeldGaussLegendre::kStages;
    ++steps_;
    ++held_periods_;
  }
  Status advance_exact(double t0, double t1, const Vec2& tau_bar, std::string& err) {
    if (use_held(t0, t1, tau_bar)) {
      advance_held(t0, t1, tau_bar);
      return Status::kOk;
    }
    ++integrator_periods_;
    auto sys = [&](const std::array<double, 5>& s, std::array<double, 5>& ds, double t) {
      ++rhs_evals_;
      const Vec2 a = velocity_rate(sc_.robot, {s[3], s[4]}, tau_bar, dist_.tau_bar_d(t));
      const Pose dq = pose_rate({s[0], s[1], s[2]}, {s[3], s[4]});
      ds = {dq.x, dq.y, dq.theta, a(0), a(1)};
    };
    const auto r = integrate_interval(integ_, sys, x_, t0, t1, budget_,
                                      [](double, double, const auto&, auto&&) { return true; });
    return finish(r, err);
  }
  // generalized input of wheel torques tau_i less the viscous wheel friction b omega_i
  Vec2 wheel_input(double tr, double tl, double v, double w) const {
    const double r = sc_.robot.wheel_radius_m, R = sc_.robot.half_track_m;
    const double b = act_.viscous_friction_n_m_s;
    const double wr = (v + R * w) / r, wl = (v - R * w) / r;
    return generalized_from_wheel_torques(sc_.robot, {tr - b * wr, tl - b * wl});
  }
  Status advance_smooth(double t0, double t1, const WheelTorques& cmd, std::string& err) {
    const double tc = act_.time_constant_s;
    auto sys = [&](const std::array<double, 8>& s, std::array<double, 8>& ds, double t) {
      ++rhs_evals_;
      const double tr = tc > 0.0 ? s[6] : cmd.right_n_m;
      const double tl = tc > 0.0 ? s[7] : cmd.left_n_m;
      const Vec2 a = velocity_rate(sc_.robot, {s[3], s[4]}, wheel_input(tr, tl, s[3], s[4]),
                                   dist_.tau_bar_d(t));
      const Pose dq = pose_rate({s[0], s[1], s[2]}, {s[3], s[4]});
      ds = {dq.x, dq.y, dq.theta, a(0), a(1), s[3],
            tc > 0.0 ? (cmd.right_n_m - s[6]) / tc : 0.0, tc > 0.0 ? (cmd.left_n_m - s[7]) / tc : 0.0};
    };
    const auto r = integrate_interval(integ_, sys, xs_, t0, t1, budget_,
                                      [](double, double, const auto&, auto&&) { return true; });
    return finish(r, err);
  }
  const Scenario& sc_;
  const ActuatorSpec act_;
  // the plant's ODE between samples is analytic in t (the disturbance is; the reference is not in it)
  const IntegratorOptions integ_ = resolved_integrator(sc_.integrator, false);
  Disturbance dist_;
  Mode mode_ = Mode::kExact;
  std::array<double, 5> x_{};
  std::array<double, 8> xs_{};
  double theta0_ = 0.0;
  long rhs_evals_ = 0;
  long steps_ = 0;
  // control.plant_integrator auto (HeldGaussLegendre) with an adaptive integrator
  const bool held_ = sc_.control.plant_integrator == PlantIntegrator::kAuto && is_adaptive(integ_.kind);
  const double held_tol_ = 1e-3 * std::min(integ_.rtol, integ_.atol);
  const double alpha_ = sc_.robot.friction_v_n_s_per_m / sc_.robot.mass_kg;
  const double beta_ = sc_.robot.friction_w_n_m_s / sc_.robot.yaw_inertia_kg_m2;
  HeldGaussLegendre gl_;
  CoulombPlant coulomb_{sc_.robot, act_, sc_.initial_state.v_m_per_s, sc_.initial_state.w_rad_per_s};
  long held_periods_ = 0, integrator_periods_ = 0;
  // the integrator's accepted steps against integrator.max_steps, projected to the run's end
  StepBudget budget_{integ_.max_steps, sc_.duration_s};
};

#ifdef NHTRACK_HAVE_MUJOCO
class MujocoAdapter {
 public:
  explicit MujocoAdapter(const Scenario& sc)
      : sc_(sc),
        path_(resolve_model_path(sc.plant)),
        plant_(path_, MujocoNames{sc.plant.chassis_body, sc.plant.right_actuator,
                                  sc.plant.left_actuator}),
        dist_{sc.disturbance} {
    const MujocoEffectiveParams e = plant_.effective_params();
    // the controller's wheel map must match the model's wheels
    auto same = [](double a, double b) { return std::abs(a - b) <= 1e-6 * std::max(1.0, std::abs(b)); };
    if (!same(sc.robot.wheel_radius_m, e.wheel_radius_m))
      throw InvalidInput("robot.wheel_radius_m", format_number(sc.robot.wheel_radius_m),
                         "must match the MuJoCo model's wheel radius " +
                             format_number(e.wheel_radius_m) + " m (" + path_ + ")");
    if (!same(sc.robot.half_track_m, e.half_track_m))
      throw InvalidInput("robot.half_track_m", format_number(sc.robot.half_track_m),
                         "must match the MuJoCo model's half track " + format_number(e.half_track_m) +
                             " m (" + path_ + ")");
    // whole physics steps per control period: keep the model's timestep if it divides the
    // period, else use the largest smaller one that does (e.g. 0.1 ms at 10 kHz)
    const double period = 1.0 / sc.control.rate_hz;
    const double dt_model = plant_.timestep_s();
    substeps_ = std::max(1L, static_cast<long>(std::ceil(period / dt_model - 1e-9)));
    const double dt = period / static_cast<double>(substeps_);
    if (std::abs(dt - dt_model) > 1e-12 * dt_model) plant_.set_timestep_s(dt);
    dt_ = plant_.timestep_s();
    plant_.add_wheel_friction(sc.actuator.coulomb_friction_n_m, sc.actuator.viscous_friction_n_m_s);
    const auto& i = sc.initial_state;
    plant_.reset(i.x_m, i.y_m, i.theta_rad, i.v_m_per_s, i.w_rad_per_s);
  }
  Pose pose() const { return plant_.pose(); }
  Velocity velocity() const { return plant_.velocity(); }
  WheelAngles wheel_angles() const {
    const Vec2 a = plant_.wheel_angles();
    return {a(0), a(1)};
  }
  Status advance(double t0, double t1, const Vec2&, const WheelTorques& wheels, std::string& err) {
    long n = substeps_;
    double dt = dt_;
    const bool whole = std::abs((t1 - t0) - static_cast<double>(substeps_) * dt_) <= 1e-9 * dt_;
    if (!whole) {
      if (sc_.control.latency_s > 0.0) {
        // a segment cut by a latency switch: equal steps that end on t1 exactly
        n = std::max(1L, static_cast<long>(std::ceil((t1 - t0) / dt_ - 1e-9)));
        dt = (t1 - t0) / static_cast<double>(n);
      } else if (t1 - t0 < (static_cast<double>(substeps_) - 0.5) * dt_) {  // a shorter final sample
        n = std::max(1L, static_cast<long>(std::lround((t1 - t0) / dt_)));
      }
    }
    if (dt != dt_) plant_.set_timestep_s(dt);
    const double tc = sc_.actuator.time_constant_s;
    try {
      for (long i = 0; i < n; ++i) {
        WheelTorques applied = wheels;
        if (tc > 0.0) {  // the motor lag, exact for the command held over the physics step
          const LagStep lr = lag_step(lag_.right_n_m, wheels.right_n_m, tc, dt);
          const LagStep ll = lag_step(lag_.left_n_m, wheels.left_n_m, tc, dt);
          lag_ = {lr.end, ll.end};
          applied = {lr.mean, ll.mean};
        }
        plant_.step(applied, dist_.tau_bar_d(t0 + static_cast<double>(i) * dt));
        ++steps_;
      }
    } catch (const std::exception& e) {
      if (dt != dt_) plant_.set_timestep_s(dt_);
      err = std::string("MuJoCo failed at t = ") + format_number(t0) + " s: " + e.what();
      return Status::kDiverged;
    }
    if (dt != dt_) plant_.set_timestep_s(dt_);
    if (plant_.diverged()) {
      err = "MuJoCo reported an unstable simulation (bad qpos/qvel/qacc) at t = " +
            format_number(t1) + " s";
      return Status::kDiverged;
    }
    return Status::kOk;
  }
  PlantInfo info() const {
    const MujocoEffectiveParams e = plant_.effective_params();
    PlantInfo p;
    p.type = "mujoco";
    p.model = path_;
    p.effective_mass_kg = e.mass_kg;
    p.effective_yaw_inertia_kg_m2 = e.yaw_inertia_kg_m2;
    p.total_mass_kg = e.total_mass_kg;
    p.max_tilt_rad = plant_.max_tilt_rad();
    p.timestep_s = plant_.timestep_s();
    return p;
  }
  double torque_limit() const {
    const WheelTorques l = plant_.effective_params().torque_limit_n_m;
    return std::min(l.right_n_m, l.left_n_m);
  }
  long rhs_evals() const { return 0; }
  long steps() const { return steps_; }
  double max_tilt_rad() const { return plant_.max_tilt_rad(); }

 private:
  const Scenario& sc_;
  std::string path_;
  MujocoPlant plant_;
  Disturbance dist_;
  long substeps_ = 1;
  double dt_ = 0.0;
  WheelTorques lag_;
  long steps_ = 0;
};
#endif

// The command path ahead of either plant, shared by the sampled-data loop (sampled.cpp) and
// SampledPlant (plant.cpp, the Python nhtrack.Plant); quantisation is quantise_command
// (nhtrack/model/robot.hpp), which the Controller applies:
//   CommandDelay      control.latency_s: each command waits in a ring (sized once: the latency
//                     in periods plus 2) and is applied from t_k + latency on, the period being
//                     cut there; zero torque until the first command arrives.
class CommandDelay {
 public:
  CommandDelay(double latency_s, double rate_hz)
      : latency_(latency_s),
        queue_(static_cast<std::size_t>(std::ceil(latency_s * rate_hz + 1e-9)) + 2) {}
  // Holds the command computed at t over [t, t1] (after the latency), on the plant.
  template <class Plant>
  Status advance(Plant& plant, double t, double t1, const Vec2& tau_bar, const WheelTorques& wheels,
                 std::string& err) {
    if (latency_ == 0.0) return plant.advance(t, t1, tau_bar, wheels, err);
    // queue this command; apply each one from its time on, cutting the period there
    queue_[(head_ + size_) % queue_.size()] = {t + latency_, tau_bar, wheels};
    ++size_;
    Status st = Status::kOk;
    double cur = t;
    while (st == Status::kOk && cur < t1) {
      while (size_ > 0 && queue_[head_].apply_s <= cur + 1e-12 * (1.0 + cur)) {
        applied_ = queue_[head_];
        head_ = (head_ + 1) % queue_.size();
        --size_;
      }
      double next = t1;
      if (size_ > 0 && queue_[head_].apply_s < t1 - 1e-12 * (1.0 + t1)) next = queue_[head_].apply_s;
      st = plant.advance(cur, next, applied_.tau_bar, applied_.wheels, err);
      cur = next;
    }
    return st;
  }

 private:
  // a command waiting for its application time
  struct Pending {
    double apply_s;
    Vec2 tau_bar;
    WheelTorques wheels;
  };
  double latency_;
  std::vector<Pending> queue_;
  std::size_t head_ = 0, size_ = 0;
  Pending applied_{0.0, Vec2::Zero(), WheelTorques{}};  // zero torque until the first arrives
};

}  // namespace nhtrack::detail
