#include "nhtrack/sim/closed_loop.hpp"

#include "nhtrack/core/dual.hpp"

namespace nhtrack {

const char* state_name(std::size_t i) {
  static constexpr const char* kNames[kStateSize] = {
      "x",            "y",            "theta",        "v",           "w",           "theta_hat[0]",
      "theta_hat[1]", "theta_hat[2]", "theta_hat[3]", "tau_m_hat[0]", "tau_m_hat[1]", "tau_m_hat[2]",
      "tau_m_hat[3]"};
  return i < kStateSize ? kNames[i] : "?";
}

namespace {
const Scenario& validated(const Scenario& sc) {
  sc.validate();
  return sc;
}
}  // namespace

ClosedLoop::ClosedLoop(const Scenario& sc)
    : sc_(validated(sc)),
      reference_(sc.build_reference()),
      velocity_(sc.velocity_controller.build(reference_)),
      torque_(sc.effective_torque_controller()),
      disturbance_{sc.disturbance} {
  set_piece(0);
}

std::vector<double> ClosedLoop::controller_breakpoints() const {
  if (const auto* h = std::get_if<HandoverVelocityController>(&velocity_)) {
    if (h->end_s() > h->start_s()) return {h->start_s(), h->end_s()};
    return {h->start_s()};
  }
  return {};
}

void ClosedLoop::set_piece(std::size_t k) {
  piece_ = k;
  const auto* h = std::get_if<HoldPrimitive>(&reference_.pieces()[k].shape);
  hold_ = h != nullptr;
  if (h) sincos_of(h->theta_rad, hold_sin_, hold_cos_);
}

State ClosedLoop::initial_state() const {
  State s{};
  const InitialState& i = sc_.initial_state;
  s[0] = i.x_m;
  s[1] = i.y_m;
  s[2] = i.theta_rad;
  if (sc_.plant_mode == PlantMode::kDynamic) {
    s[3] = i.v_m_per_s;
    s[4] = i.w_rad_per_s;
  }
  for (int k = 0; k < kMaxParams; ++k) s[5 + k] = sc_.torque_controller.theta_hat0(k);
  for (int k = 0; k < 4; ++k) s[9 + k] = sc_.torque_controller.tau_m_hat0(k);
  return s;
}

void ClosedLoop::evaluate(const State& s, double t, Observation& o, bool for_rhs,
                          bool with_disturbance, const TimeValues* at_t) const {
  const Pose q{s[0], s[1], s[2]};
  o.ref = at_t ? at_t->ref : reference_.sample(t, piece_);
  if (hold_) {
    o.ref.has_trig = true;
    o.ref.sin_theta = hold_sin_;
    o.ref.cos_theta = hold_cos_;
  }
  if (at_t)
    o.trig = shared_trig(q, o.ref, at_t->sin_t, at_t->cos_t);
  else
    o.trig = shared_trig(t, q, o.ref);
  if (sc_.plant_mode == PlantMode::kKinematic) {
    // tpvc: velocities are x2* + v_d, no torque layer
    const Velocity c = command(velocity_, t, q, o.ref, o.trig);
    const Velocity vd = sc_.kinematic_disturbance.at(t);
    o.cmd = {c.v, c.w, 0.0, 0.0};
    o.x2 = {c.v + vd.v, c.w + vd.w};
    o.torque = TorqueOutput{};
    o.wheels = {};
    o.tau_d.setZero();
    return;
  }
  o.x2 = {s[3], s[4]};
  compute(velocity_, t, q, o.x2, o.ref, o.trig, o.cmd);
  const Vec4 theta_hat(s[5], s[6], s[7], s[8]);
  const Vec4 tau_m_hat(s[9], s[10], s[11], s[12]);
  torque_.compute(o.x2, o.cmd, theta_hat, tau_m_hat, o.torque, /*with_rates=*/for_rhs);
  o.saturated = saturate_wheels(sc_.robot, sc_.actuator_limits.wheel_torque_n_m,
                                o.torque.tau_bar, o.wheels);
  if (o.saturated && sc_.actuator_limits.freeze_adaptation_when_saturated) {
    // no wind-up: the estimates wait while the actuators cannot follow
    o.torque.theta_hat_dot.setZero();
    o.torque.tau_m_hat_dot.setZero();
  }
  if (with_disturbance)
    o.tau_d = disturbance_.tau_bar_d(t, o.trig.sin_t, o.trig.cos_t);
  else
    o.tau_d.setZero();
}

void ClosedLoop::rhs(const State& s, State& ds, double t, Observation* obs) const {
  Observation local;
  Observation& o = obs ? *obs : local;
  evaluate(s, t, o, true, true);
  const Pose dq = pose_rate(o.x2, o.trig.sin_theta, o.trig.cos_theta);
  ds[0] = dq.x;
  ds[1] = dq.y;
  ds[2] = dq.theta;
  if (sc_.plant_mode == PlantMode::kKinematic) {
    for (std::size_t i = 3; i < kStateSize; ++i) ds[i] = 0.0;
    return;
  }
  const Vec2 dx2 = velocity_rate(sc_.robot, o.x2, o.torque.tau_bar, o.tau_d);
  ds[3] = dx2(0);
  ds[4] = dx2(1);
  for (int k = 0; k < kMaxParams; ++k) ds[5 + k] = o.torque.theta_hat_dot(k);
  for (int k = 0; k < 4; ++k) ds[9 + k] = o.torque.tau_m_hat_dot(k);
}

Observation ClosedLoop::observe(const State& s, double t, bool with_disturbance) const {
  return observe(s, t, with_disturbance, nullptr);
}

Observation ClosedLoop::observe(const State& s, double t, bool with_disturbance,
                                const TimeValues* at_t) const {
  Observation o;
  evaluate(s, t, o, false, with_disturbance, at_t);
  with_error(s, o);
  return o;
}

}  // namespace nhtrack
