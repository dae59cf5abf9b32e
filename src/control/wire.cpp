// The controller's wire format (include/nhtrack/control/wire.hpp).
#include "nhtrack/control/wire.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <type_traits>
#include <variant>

#include "nhtrack/core/error.hpp"

namespace nhtrack::wire {

std::uint16_t crc16(const std::uint8_t* data, std::size_t n, std::uint16_t crc) {
  for (std::size_t i = 0; i < n; ++i) {
    crc = static_cast<std::uint16_t>(crc ^ (data[i] << 8));
    for (int b = 0; b < 8; ++b)
      crc = static_cast<std::uint16_t>((crc & 0x8000) ? (crc << 1) ^ 0x1021 : crc << 1);
  }
  return crc;
}

std::size_t encode_frame(std::uint8_t type, const std::uint8_t* payload, std::size_t n,
                         std::uint8_t* out) {
  if (n > kMaxPayload) return 0;
  out[0] = kSync0;
  out[1] = kSync1;
  out[2] = type;
  out[3] = static_cast<std::uint8_t>(n & 0xFF);
  out[4] = static_cast<std::uint8_t>(n >> 8);
  if (n > 0) std::memcpy(out + 5, payload, n);
  const std::uint16_t c = crc16(out + 2, n + 3);
  out[5 + n] = static_cast<std::uint8_t>(c & 0xFF);
  out[6 + n] = static_cast<std::uint8_t>(c >> 8);
  return n + kFrameOverhead;
}

FrameDecoder::Result FrameDecoder::feed(std::uint8_t b) {
  switch (stage_) {
    case 0:
      if (b == kSync0) stage_ = 1;
      return kNeedMore;
    case 1:
      stage_ = b == kSync1 ? 2 : (b == kSync0 ? 1 : 0);
      return kNeedMore;
    case 2:
      type_ = b;
      crc_ = crc16(&b, 1);
      stage_ = 3;
      return kNeedMore;
    case 3:
      n_ = b;
      crc_ = crc16(&b, 1, crc_);
      stage_ = 4;
      return kNeedMore;
    case 4:
      n_ |= static_cast<std::size_t>(b) << 8;
      crc_ = crc16(&b, 1, crc_);
      got_ = 0;
      if (n_ > kMaxPayload) {
        stage_ = 0;
        return kTooLong;
      }
      stage_ = n_ > 0 ? 5 : 6;
      return kNeedMore;
    case 5:
      buf_[got_++] = b;
      crc_ = crc16(&b, 1, crc_);
      if (got_ == n_) stage_ = 6;
      return kNeedMore;
    case 6:
      crc_ = static_cast<std::uint16_t>(crc_ ^ b);  // low byte first
      stage_ = 7;
      return kNeedMore;
    default:
      stage_ = 0;
      return (crc_ ^ (static_cast<std::uint16_t>(b) << 8)) == 0 ? kFrame : kBadCrc;
  }
}

namespace {

// little-endian copies (the format's byte order is the targets' own: static_assert in the header)
template <class T>
void put(std::uint8_t*& p, T x) {
  std::memcpy(p, &x, sizeof x);
  p += sizeof x;
}
template <class T>
T get(const std::uint8_t*& p) {
  T x;
  std::memcpy(&x, p, sizeof x);
  p += sizeof x;
  return x;
}
void put_f(std::uint8_t*& p, real x) { put<float>(p, static_cast<float>(x)); }
real get_f(const std::uint8_t*& p) { return static_cast<real>(get<float>(p)); }

}  // namespace

void encode_measurement(const MeasurementFrame& f, std::uint8_t* out) {
  std::uint8_t* p = out;
  put<double>(p, f.t_s);
  put(p, f.counts_right);
  put(p, f.counts_left);
  put<std::uint8_t>(p, f.has_fix ? 1 : 0);
  put(p, f.fix_steps_ago);
  put_f(p, f.fix.x);
  put_f(p, f.fix.y);
  put_f(p, f.fix.theta);
  const ReferenceSample& r = f.ref;
  for (real x : {r.x, r.y, r.theta, r.v, r.w, r.v_dot, r.w_dot}) put_f(p, x);
  put<std::uint8_t>(p, r.has_trig ? 1 : 0);
  put_f(p, r.sin_theta);
  put_f(p, r.cos_theta);
}

bool decode_measurement(const std::uint8_t* in, std::size_t n, MeasurementFrame& f) {
  if (n != kMeasurementBytes) return false;
  const std::uint8_t* p = in;
  f.t_s = get<double>(p);
  f.counts_right = get<std::uint32_t>(p);
  f.counts_left = get<std::uint32_t>(p);
  const std::uint8_t has_fix = get<std::uint8_t>(p);
  if (has_fix > 1) return false;
  f.has_fix = has_fix == 1;
  f.fix_steps_ago = get<std::uint8_t>(p);
  f.fix.x = get_f(p);
  f.fix.y = get_f(p);
  f.fix.theta = get_f(p);
  ReferenceSample& r = f.ref;
  for (real* x : {&r.x, &r.y, &r.theta, &r.v, &r.w, &r.v_dot, &r.w_dot}) *x = get_f(p);
  r.has_trig = get<std::uint8_t>(p) != 0;
  r.sin_theta = get_f(p);
  r.cos_theta = get_f(p);
  return true;
}

void encode_command(const CommandFrame& c, std::uint8_t* out) {
  std::uint8_t* p = out;
  put(p, c.status);
  put(p, c.right_n_m);
  put(p, c.left_n_m);
  put(p, c.saturated);
  put(p, c.x_e_m);
  put(p, c.y_e_m);
  put(p, c.theta_e_rad);
  for (float x : c.theta_hat) put(p, x);
  for (float x : c.tau_m_hat) put(p, x);
  put(p, c.update_ticks);
  put(p, c.estimator_ticks);
  put(p, c.allocated_bytes);
  put(p, c.stack_bytes);
}

bool decode_command(const std::uint8_t* in, std::size_t n, CommandFrame& c) {
  if (n != kCommandBytes) return false;
  const std::uint8_t* p = in;
  c.status = get<std::uint8_t>(p);
  c.right_n_m = get<float>(p);
  c.left_n_m = get<float>(p);
  c.saturated = get<std::uint8_t>(p);
  c.x_e_m = get<float>(p);
  c.y_e_m = get<float>(p);
  c.theta_e_rad = get<float>(p);
  for (float& x : c.theta_hat) x = get<float>(p);
  for (float& x : c.tau_m_hat) x = get<float>(p);
  c.update_ticks = get<std::uint32_t>(p);
  c.estimator_ticks = get<std::uint32_t>(p);
  c.allocated_bytes = get<std::uint32_t>(p);
  c.stack_bytes = get<std::uint32_t>(p);
  return true;
}

CommandFrame command_of(Status s, const ControllerOutput& out) {
  CommandFrame c;
  c.status = static_cast<std::uint8_t>(s);
  c.right_n_m = static_cast<float>(out.wheels.right_n_m);
  c.left_n_m = static_cast<float>(out.wheels.left_n_m);
  c.saturated = out.saturated ? 1 : 0;
  c.x_e_m = static_cast<float>(out.believed_error.x_e);
  c.y_e_m = static_cast<float>(out.believed_error.y_e);
  c.theta_e_rad = static_cast<float>(out.believed_error.theta_e);
  for (int i = 0; i < 4; ++i) {
    c.theta_hat[i] = static_cast<float>(out.theta_hat(i));
    c.tau_m_hat[i] = static_cast<float>(out.tau_m_hat(i));
  }
  return c;
}

// --- the parameters: one list of fields, read by the writer and the reader ------------------

namespace {

struct Writer {
  double* out;
  int n = 0;
  void num(double x) {
    if (n < kMaxParamValues) out[n] = x;
    ++n;
  }
};

struct Reader {
  const double* in;
  int size;
  int n = 0;
  const char* why = nullptr;
  double next() {
    if (n >= size) {
      if (!why) why = "params: the frame ends early";
      ++n;
      return 0.0;
    }
    return in[n++];
  }
};

// a field of any kind, both ways
template <class A, class T>
void field(A& a, T& x) {
  if constexpr (std::is_same_v<A, Writer>) {
    if constexpr (std::is_same_v<T, bool>)
      a.num(x ? 1.0 : 0.0);
    else if constexpr (std::is_enum_v<T>)
      a.num(static_cast<double>(static_cast<int>(x)));
    else
      a.num(static_cast<double>(x));
  } else {
    const double v = a.next();
    if constexpr (std::is_same_v<T, bool>) {
      if (v != 0.0 && v != 1.0 && !a.why) a.why = "params: a flag is not 0 or 1";
      x = v == 1.0;
    } else if constexpr (std::is_enum_v<T> || std::is_integral_v<T>) {
      if (!(v >= -1e6 && v <= 1e6) || v != std::floor(v)) {
        if (!a.why) a.why = "params: a count or choice is not an integer";
        x = T{};
      } else if constexpr (std::is_enum_v<T>) {
        x = static_cast<T>(static_cast<int>(v));
      } else {
        x = static_cast<T>(v);
      }
    } else {
      x = static_cast<T>(v);  // rounded once to the device's scalar
    }
  }
}
template <class A, class S, int R, int C, int O, int MR, int MC>
void field(A& a, Eigen::Matrix<S, R, C, O, MR, MC>& m) {
  for (int i = 0; i < R; ++i)
    for (int j = 0; j < C; ++j) field(a, m(i, j));
}

template <class A>
void fields(A& a, ParamsSpec& s) {
  int version = kParamsVersion;
  field(a, version);
  if constexpr (!std::is_same_v<A, Writer>)
    if (version != kParamsVersion && !a.why) a.why = "params: not this version's layout";
  field(a, s.velocity_law);
  field(a, s.primary_law);
  PaperControllerParams& pp = s.paper;
  field(a, pp.k0_per_s), field(a, pp.k1_per_s), field(a, pp.epsilon), field(a, pp.gamma);
  field(a, pp.t0_s), field(a, pp.max_feedback_speed_m_per_s);
  field(a, pp.max_feedback_turn_rate_rad_per_s);
  KanayamaControllerParams& kp = s.kanayama;
  field(a, kp.kx_per_s), field(a, kp.ky_per_m2), field(a, kp.ktheta_per_m);
  PolarControllerParams& po = s.polar;
  field(a, po.bandwidth_rad_per_s), field(a, po.k_rho_per_s), field(a, po.k_alpha_per_s);
  field(a, po.h), field(a, po.regularization_m), field(a, po.direction);
  field(a, po.max_heading_rad), field(a, po.shuffle_period_s), field(a, po.lateral_tolerance_m);
  field(a, s.handover_start_s), field(a, s.handover_blend_s);
  AdaptiveTorqueParams& t = s.torque;
  field(a, t.adaptive), field(a, t.model_friction), field(a, t.kp), field(a, t.gamma);
  field(a, t.internal_model_size), field(a, t.p), field(a, t.e), field(a, t.f);
  field(a, t.theta_hat0), field(a, t.tau_m_hat0), field(a, t.bandwidth_rad_per_s);
  field(a, t.nominal_mass_kg), field(a, t.nominal_yaw_inertia_kg_m2), field(a, t.projection);
  field(a, t.projection_mass_kg), field(a, t.projection_yaw_inertia_kg_m2);
  field(a, t.wheel_friction.enabled), field(a, t.wheel_friction.sign_smoothing_rad_per_s);
  RobustAdaptation& r = t.robust;
  field(a, r.leakage), field(a, r.sigma_per_s), field(a, r.e_modification_per_m);
  field(a, r.theta0), field(a, r.dead_zone_m_per_s), field(a, r.excitation_threshold);
  field(a, r.regressor_velocity_time_constant_s);
  EstimatorParams& es = t.estimator;  // version 2
  field(a, es.type), field(a, es.filter_time_constant_s), field(a, es.prediction_gain_s_per_kg);
  field(a, es.prediction_gain_yaw_s_per_kg_m2);
  field(a, es.forgetting_rate_per_s), field(a, es.initial_information_s), field(a, es.max_gain_ratio);
  field(a, es.identification_window_s), field(a, es.min_excitation), field(a, es.hold_unexcited);  // version 3
  field(a, t.com_offset_m);  // version 4
  field(a, es.torque_lag_s);  // version 6
  field(a, t.wheel_radius_m), field(a, t.half_track_m);
  RobotParams& g = s.geometry;
  field(a, g.mass_kg), field(a, g.yaw_inertia_kg_m2), field(a, g.wheel_radius_m);
  field(a, g.half_track_m), field(a, g.friction_v_n_s_per_m), field(a, g.friction_w_n_m_s);
  field(a, s.wheel_torque_limit_n_m), field(a, s.freeze_adaptation_when_saturated);
  field(a, s.torque_resolution_n_m), field(a, s.estimator_update), field(a, s.rate_hz);
  field(a, s.regressor_velocity_time_constant_s);
  field(a, s.theta_hat0), field(a, s.tau_m_hat0);
  RobotSideSpec& o = s.robot_side;  // version 5
  field(a, o.counts_per_rev), field(a, o.counter_bits), field(a, o.wheel_radius_right_m);
  field(a, o.wheel_radius_left_m), field(a, o.half_track_m);
  field(a, o.initial_pose.x), field(a, o.initial_pose.y), field(a, o.initial_pose.theta);
  field(a, o.initial_velocity.v), field(a, o.initial_velocity.w), field(a, o.fused);
  field(a, o.quantisation_sd_rad), field(a, o.wheel_increment_relative_sd), field(a, o.history);
  field(a, o.fix_position_sd_m), field(a, o.fix_heading_sd_rad);
}

int law_of(const PaperVelocityController&) { return 0; }
int law_of(const KanayamaVelocityController&) { return 1; }
int law_of(const PolarVelocityController&) { return 2; }
int law_of(const HandoverVelocityController&) { return 3; }

void set_law(ParamsSpec& s, const PaperVelocityController& c) { s.paper = c.params(); }
void set_law(ParamsSpec& s, const KanayamaVelocityController& c) { s.kanayama = c.params(); }
void set_law(ParamsSpec& s, const PolarVelocityController& c) { s.polar = c.params(); }
void set_law(ParamsSpec& s, const HandoverVelocityController& c) {
  std::visit(
      [&](const auto& k) {
        s.primary_law = law_of(k);
        set_law(s, k);
      },
      c.primary());
  s.polar = c.polar().params();
  s.handover_start_s = c.start_s();
  s.handover_blend_s = c.blend_s();
}

}  // namespace

int encode_params(const ControllerParams& p, const ControllerState& initial, double* out,
                  const RobotSideSpec& side) {
  ParamsSpec s;
  std::visit(
      [&](const auto& k) {
        s.velocity_law = law_of(k);
        set_law(s, k);
      },
      p.velocity);
  s.torque = p.torque.params();
  s.geometry = p.geometry;
  s.wheel_torque_limit_n_m = p.wheel_torque_limit_n_m;
  s.freeze_adaptation_when_saturated = p.freeze_adaptation_when_saturated;
  s.torque_resolution_n_m = p.torque_resolution_n_m;
  s.estimator_update = p.estimator_update;
  s.rate_hz = p.rate_hz;
  s.regressor_velocity_time_constant_s = p.regressor_velocity_time_constant_s;
  s.theta_hat0 = initial.theta_hat;
  s.tau_m_hat0 = initial.tau_m_hat;
  s.robot_side = side;
  Writer w{out};
  fields(w, s);
  return w.n <= kMaxParamValues ? w.n : -1;
}

bool decode_params(const double* v, int n, ParamsSpec& spec, const char*& why) {
  Reader r{v, n};
  fields(r, spec);
  if (!r.why && r.n != n) r.why = "params: the frame is longer than this version's layout";
  if (!r.why && (spec.velocity_law < 0 || spec.velocity_law > 3 || spec.primary_law < 0 ||
                 spec.primary_law > 1))
    r.why = "params: unknown velocity law";
  if (!r.why && (static_cast<int>(spec.torque.estimator.type) < 0 || static_cast<int>(spec.torque.estimator.type) > 2))
    r.why = "params: unknown estimator type";
  if (!r.why && (spec.torque.internal_model_size < 1 || spec.torque.internal_model_size > 4))
    r.why = "params: the internal model must have 1 to 4 states";
  why = r.why;
  return why == nullptr;
}

ControllerParams make_controller_params(const ParamsSpec& s) {
  auto primary = [&]() -> PrimaryVelocityController {
    if (s.primary_law == 1) return KanayamaVelocityController(s.kanayama);
    return PaperVelocityController(s.paper);
  };
  auto velocity = [&]() -> VelocityController {
    switch (s.velocity_law) {
      case 1: return KanayamaVelocityController(s.kanayama);
      case 2: return PolarVelocityController(s.polar);
      case 3:
        return HandoverVelocityController(primary(), PolarVelocityController(s.polar), s.handover_start_s,
                                          HandoverParams{0.0, s.handover_blend_s});
      default: return PaperVelocityController(s.paper);
    }
  };
  return ControllerParams{velocity(),
                          AdaptiveTorqueController(s.torque),
                          s.geometry,
                          s.wheel_torque_limit_n_m,
                          s.freeze_adaptation_when_saturated,
                          s.torque_resolution_n_m,
                          s.estimator_update,
                          s.rate_hz,
                          s.regressor_velocity_time_constant_s};
}

ControllerState initial_state_of(const ParamsSpec& spec) {
  ControllerState s;
  s.theta_hat = spec.theta_hat0;
  s.tau_m_hat = spec.tau_m_hat0;
  return s;
}

// --- the robot side: counts and fixes -> the measurement -----------------------------------

bool RobotSide::set_up(const RobotSideSpec& spec) {
  ready_ = started_ = false;
  if (!odo_.set_params({spec.wheel_radius_right_m, spec.wheel_radius_left_m, spec.half_track_m,
                        spec.counts_per_rev, spec.counter_bits}))
    return false;
  if (spec.counts_per_rev == 0) {
    // the odometry's angle mode (update_angles) has no frame here: every update would fail
    // (in a void function: without exceptions NHTRACK_THROW records and returns)
    ErrorCapture check{ErrorCapture::Internal{}};
    [] {
      NHTRACK_THROW(InvalidInput("odometry.counts_per_rev", "0",
                                 "must be > 0 on the robot side (its measurement frames carry the encoders' counts)"));
    }();
    if (check.failed()) return false;
  }
  if (spec.fused) {
    if (!filter_.set_geometry(spec.wheel_radius_right_m, spec.wheel_radius_left_m, spec.half_track_m,
                              spec.quantisation_sd_rad, spec.wheel_increment_relative_sd))
      return false;
    // (a history below 1 as 0: pose_filter.history's message)
    if (!filter_.reset(spec.initial_pose, static_cast<std::size_t>(std::max(spec.history, 0)))) return false;
    // the fixes' standard deviations (squared below: a negative one would pass as its square)
    ErrorCapture check{ErrorCapture::Internal{}};
    const auto nonneg = [](const char* field, real v) {
      if (!(std::isfinite(v) && v >= 0.0))
        NHTRACK_THROW(InvalidInput(field, format_number(v), "must be finite and >= 0"));
    };
    nonneg("pose_filter.fix_position_sd_m", spec.fix_position_sd_m);
    nonneg("pose_filter.fix_heading_sd_rad", spec.fix_heading_sd_rad);
    if (check.failed()) return false;
  }
  const real sp = spec.fix_position_sd_m * spec.fix_position_sd_m;
  const real sh = spec.fix_heading_sd_rad * spec.fix_heading_sd_rad;
  fix_cov_ = Vec3(sp, sp, sh).asDiagonal();
  fix_cov_ += real(1e-12) * Mat3::Identity();
  spec_ = spec;
  ready_ = true;
  return true;
}

Status RobotSide::measure(const MeasurementFrame& f, ControllerMeasurement& m) {
  if (!ready_) return Status::kInvalidMeasurement;
  Pose pose = spec_.initial_pose;
  Velocity velocity = spec_.initial_velocity;
  if (!started_) {
    // the first reading: the counters start here, at the known pose
    odo_.reset(spec_.initial_pose, f.counts_right, f.counts_left);
    if (spec_.fused) filter_.reset(spec_.initial_pose, static_cast<std::size_t>(spec_.history));
  } else {
    OdometryStep step;
    if (odo_.update(f.counts_right, f.counts_left, f.t_s - t_last_s_, step) != Status::kOk)
      return Status::kInvalidMeasurement;
    pose = step.pose;
    velocity = step.velocity;
    if (spec_.fused) filter_.predict(step.dphi_right_rad, step.dphi_left_rad);
  }
  if (spec_.fused) {
    if (f.has_fix) filter_.correct(f.fix_steps_ago, f.fix, fix_cov_);
    pose = filter_.pose();
  }
  started_ = true;
  t_last_s_ = f.t_s;
  m = {f.t_s, pose, velocity};
  return Status::kOk;
}

}  // namespace nhtrack::wire
