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
//   coulomb   Coulomb friction: the time-stepping scheme of actuator.hpp with step
//             actuator.friction_step_s (or less, so that it divides the segment).
// The integrator's message names the time of a failure.
// Below the plants: the command path ahead of them (quantisation, latency), also shared.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include <Eigen/LU>

#include "nhtrack/core/error.hpp"
#include "nhtrack/sensing/actuator.hpp"
#include "nhtrack/sensing/sensing.hpp"
#include "nhtrack/sim/integrator.hpp"
#include "nhtrack/sim/simulator.hpp"

#ifdef NHTRACK_HAVE_MUJOCO
#include "nhtrack/sim/mujoco_plant.hpp"
#endif

namespace nhtrack::detail {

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
    advance_coulomb(t0, t1, wheels);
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
  long rhs_evals() const { return rhs_evals_; }
  long steps() const { return steps_; }
  double max_tilt_rad() const { return 0.0; }  // the planar model cannot tip

 private:
  Status finish(const IntervalOutcome& r, std::string& err) {
    steps_ += r.steps;
    err = r.message;
    return r.kind == IntervalOutcome::kDone ? Status::kOk : Status::kStepLimit;
  }
  Status advance_exact(double t0, double t1, const Vec2& tau_bar, std::string& err) {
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
  void advance_coulomb(double t0, double t1, const WheelTorques& cmd) {
    const RobotParams& p = sc_.robot;
    const double r = p.wheel_radius_m, R = p.half_track_m;
    const double im = 1.0 / p.mass_kg, ii = R * R / p.yaw_inertia_kg_m2;
    Mat2 a;
    a << im + ii, im - ii, im - ii, im + ii;
    a /= r * r;
    const long n = std::max(1L, static_cast<long>(std::ceil((t1 - t0) / act_.friction_step_s - 1e-9)));
    const double h = (t1 - t0) / static_cast<double>(n);
    const Mat2 nmat = (Mat2::Identity() + h * act_.viscous_friction_n_m_s * a).inverse();
    const Mat2 bmat = nmat * a;
    for (long k = 0; k < n; ++k) {
      const double t = t0 + static_cast<double>(k) * h;
      const LagStep lr = lag_step(xs_[6], cmd.right_n_m, act_.time_constant_s, h);
      const LagStep ll = lag_step(xs_[7], cmd.left_n_m, act_.time_constant_s, h);
      xs_[6] = lr.end;
      xs_[7] = ll.end;
      const double v = xs_[3], w = xs_[4];
      // the disturbance and the robot's own viscous terms as wheel-space accelerations
      const Vec2 d = dist_.tau_bar_d(t);
      const double av = (d(0) - p.friction_v_n_s_per_m * v) / p.mass_kg;
      const double aw = (d(1) - p.friction_w_n_m_s * w) / p.yaw_inertia_kg_m2;
      const Vec2 ad((av + R * aw) / r, (av - R * aw) / r);
      const Vec2 om((v + R * w) / r, (v - R * w) / r);
      const Vec2 free = nmat * (om + h * (a * Vec2(lr.mean, ll.mean)) + h * ad);
      const Vec2 imp = coulomb_impulse(bmat, free, act_.coulomb_friction_n_m * h);
      Vec2 op = free + bmat * imp;
      // a sticking wheel is at rest exactly (not to rounding)
      const double lim = act_.coulomb_friction_n_m * h;
      for (int i = 0; i < 2; ++i)
        if (std::abs(imp(i)) < lim * (1.0 - 1e-12)) op(i) = 0.0;
      const double v1 = 0.5 * r * (op(0) + op(1)), w1 = 0.5 * r * (op(0) - op(1)) / R;
      const Vec2 dq = PoseFilter::arc(xs_[2], v1 * h, w1 * h);
      xs_[0] += dq(0);
      xs_[1] += dq(1);
      xs_[2] += w1 * h;
      xs_[3] = v1;
      xs_[4] = w1;
      xs_[5] += v1 * h;
      ++steps_;
    }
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
