// nhtrack::Controller: one period of the sampled-data control loop (include/nhtrack/controller.hpp).
#include "nhtrack/controller.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <utility>

namespace nhtrack {

const char* to_string(EstimatorUpdate u) {
  return u == EstimatorUpdate::kEuler ? "euler" : "exact_hold";
}

namespace {

bool finite(const Vec4& v) { return v.allFinite(); }

// the entries of a state that must be zero (beyond p, beyond q) and finite
void check_state(const ControllerState& s, int np, int q) {
  for (int i = 0; i < 4; ++i) {
    if (!std::isfinite(s.theta_hat(i)))
      NHTRACK_THROW(InvalidInput("state.theta_hat[" + std::to_string(i) + "]", format_number(s.theta_hat(i)),
                         "must be finite"));
    if (i >= np && s.theta_hat(i) != 0.0)
      NHTRACK_THROW(InvalidInput("state.theta_hat[" + std::to_string(i) + "]", format_number(s.theta_hat(i)),
                         "must be 0: the controller has " + std::to_string(np) + " parameters"));
    if (!std::isfinite(s.tau_m_hat(i)))
      NHTRACK_THROW(InvalidInput("state.tau_m_hat[" + std::to_string(i) + "]", format_number(s.tau_m_hat(i)),
                         "must be finite"));
    if (i >= q && s.tau_m_hat(i) != 0.0)
      NHTRACK_THROW(InvalidInput("state.tau_m_hat[" + std::to_string(i) + "]", format_number(s.tau_m_hat(i)),
                         "must be 0: the internal model has q = " + std::to_string(q) + " states"));
  }
  for (int i = 0; i < 4; ++i)
    if ((i >= np && s.theta_hat_dot(i) != 0.0) || (i >= q && s.tau_m_hat_dot(i) != 0.0))
      NHTRACK_THROW(InvalidInput("state", "(rates beyond p or q)",
                                 "the rates beyond the controller's " + std::to_string(np) +
                                     " parameters and " + std::to_string(q) +
                                     " internal-model states must be 0"));
  const EstimatorState& e = s.estimator;
  if (!e.velocity_filtered.allFinite() || !e.torque_filtered.allFinite() || !e.friction_filtered.allFinite() ||
      !e.torque_last.allFinite() || !e.command_last.allFinite() || !e.torque_applied.allFinite() ||
      !e.gain.allFinite() || !e.information.allFinite() ||
      !e.residual_information.allFinite())
    NHTRACK_THROW(InvalidInput("state.estimator", "(not finite)", "every filter state and gain must be finite"));
  if (!finite(s.theta_hat_dot) || !finite(s.tau_m_hat_dot) || !std::isfinite(s.t_last_s) ||
      !std::isfinite(s.x2_filtered.v) || !std::isfinite(s.x2_filtered.w) ||
      !std::isfinite(s.x2_last.v) || !std::isfinite(s.x2_last.w))
    NHTRACK_THROW(InvalidInput("state", "(not finite)", "every rate, time and filter state must be finite"));
}

}  // namespace

Controller::Controller(ControllerParams params, const ControllerState& initial)
    : p_(std::move(params)) {
  // without exceptions a failed check returns here with valid_ false (update then commands
  // zero torque); the caller's ErrorCapture has the message
  valid_ = false;
  if (!p_.torque.valid()) return;
  ErrorCapture check{ErrorCapture::Internal{}};
  construct(initial);
  valid_ = !check.failed();
}

void Controller::construct(const ControllerState& initial) {
  // the geometry of the wheel map (22): inf or NaN torques otherwise
  if (!(p_.geometry.wheel_radius_m > 0.0) || !std::isfinite(p_.geometry.wheel_radius_m))
    NHTRACK_THROW(InvalidInput("robot.wheel_radius_m", format_number(p_.geometry.wheel_radius_m),
                               "must be finite and > 0"));
  if (!(p_.geometry.half_track_m > 0.0) || !std::isfinite(p_.geometry.half_track_m))
    NHTRACK_THROW(InvalidInput("robot.half_track_m", format_number(p_.geometry.half_track_m),
                               "must be finite and > 0"));
  if (!(p_.rate_hz > 0.0) || !std::isfinite(p_.rate_hz))
    NHTRACK_THROW(InvalidInput("control.rate_hz", format_number(p_.rate_hz), "must be finite and > 0"));
  if (!(p_.wheel_torque_limit_n_m > 0.0))
    NHTRACK_THROW(InvalidInput("actuator_limits.wheel_torque_n_m", format_number(p_.wheel_torque_limit_n_m),
                       "must be > 0"));
  if (!(p_.torque_resolution_n_m >= 0.0) || !std::isfinite(p_.torque_resolution_n_m))
    NHTRACK_THROW(InvalidInput("actuator.torque_resolution_n_m", format_number(p_.torque_resolution_n_m),
                       "must be finite and >= 0"));
  const real tau = p_.regressor_velocity_time_constant_s;
  if (!(tau >= 0.0) || !std::isfinite(tau))
    NHTRACK_THROW(InvalidInput("torque_controller.robust.regressor_velocity_time_constant_s",
                       format_number(tau), "must be finite and >= 0"));
  nominal_period_s_ = 1.0 / p_.rate_hz;
  nominal_alpha_ = tau > 0.0 ? -std::expm1(-1.0 / (p_.rate_hz * tau)) : 1.0;
  if (p_.estimator_update == EstimatorUpdate::kExactHold)
    hold_nominal_.set(p_.torque.params().e, p_.torque.params().q(), nominal_period_s_);
  ErrorCapture check{ErrorCapture::Internal{}};
  resolve_estimator(p_.torque.params(), p_.rate_hz, p_.wheel_torque_limit_n_m, est_);
  if (check.failed()) return;
  if (est_.type != EstimatorType::kGradient) {
    est_nominal_decay_ = std::exp(-1.0 / (p_.rate_hz * est_.filter_time_constant_s));
    est_nominal_window_decay_ = std::exp(-1.0 / (p_.rate_hz * est_.identification_window_s));
    est_nominal_lag_decay_ = est_.torque_lag_s > 0.0 ? std::exp(-1.0 / (p_.rate_hz * est_.torque_lag_s)) : 0.0;
  }
  check_state(initial, p_.torque.num_params(), p_.torque.params().q());
  if (check.failed()) return;
  s_ = initial;
  start_gain();
}

void Controller::start_gain() {
  if (est_.type == EstimatorType::kLeastSquares && (s_.estimator.gain.array() == 0.0).all())
    s_.estimator.gain = est_.p0_diagonal.asDiagonal();
  ident_ = Identification{};
  if (est_.type != EstimatorType::kGradient && p_.torque.params().adaptive)
    identify(est_, p_.torque.num_params(), s_.estimator, ident_);
}

Controller::Controller(ControllerParams params, const ControllerState& initial,
                       std::shared_ptr<const Reference> reference)
    : Controller(std::move(params), initial) {
  reference_ = std::move(reference);
}

bool Controller::set_state(const ControllerState& s) {
  ErrorCapture check{ErrorCapture::Internal{}};
  check_state(s, p_.torque.num_params(), p_.torque.params().q());
  if (check.failed()) return false;  // (without exceptions) the state is left as it was
  s_ = s;
  start_gain();
  return true;
}

bool Controller::set_estimates(const Vec4& theta_hat, const Vec4& tau_m_hat) {
  ControllerState s = s_;
  s.theta_hat = theta_hat;
  s.tau_m_hat = tau_m_hat;
  return set_state(s);
}

Status Controller::update(const ControllerMeasurement& m, const ReferenceSample& r,
                          ControllerOutput& out) {
  const double t = m.t_s;  // double in every build (core/types.hpp)
  const bool bad = !valid_ || !std::isfinite(t) || !std::isfinite(m.pose.x) || !std::isfinite(m.pose.y) ||
                   !std::isfinite(m.pose.theta) || !std::isfinite(m.velocity.v) ||
                   !std::isfinite(m.velocity.w) || (s_.started && !(t > s_.t_last_s));
  if (bad) {
    out.wheels = WheelTorques{};
    out.tau_bar.setZero();
    out.saturated = false;
    return Status::kInvalidMeasurement;
  }
  const AdaptiveTorqueParams& tp = p_.torque.params();
  const bool filter = p_.regressor_velocity_time_constant_s > 0.0;
  // 1. the last sample's rates held over the measured period
  if (s_.started) {
    const real h = static_cast<real>(t - s_.t_last_s);
    s_.theta_hat += h * s_.theta_hat_dot;  // exact for the rate held over the period
    p_.torque.clamp_to_box(s_.theta_hat);  // the projection box holds after the step too
    if ((s_.tau_m_hat_dot.array() == 0.0).all()) {
      // a zero rate held (frozen adaptation, or no adaptation): tau_m_hat stays, exactly
      // (Phi tau + Psi (-E tau) equals tau only to rounding)
    } else if (p_.estimator_update == EstimatorUpdate::kExactHold) {
      // the nominal period's map when h is within 1e-9 of it (a period measured from sample
      // times differs from the nominal one in its last bits, and the exponential is most of an
      // update's cost); otherwise this period's own
      const bool nominal = std::abs(h - nominal_period_s_) <= 1e-9 * nominal_period_s_;
      if (!nominal && hold_.h != h) hold_.set(tp.e, tp.q(), h);
      const detail::HoldMap& map = nominal ? hold_nominal_ : hold_;
      // the held forcing b = P^-1 F^T e = rate - E tau_m_hat
      const Vec4 b = s_.tau_m_hat_dot - tp.e * s_.tau_m_hat;
      s_.tau_m_hat = map.phi * s_.tau_m_hat + map.psi * b;
    } else {
      s_.tau_m_hat += h * s_.tau_m_hat_dot;  // forward Euler
    }
    if (filter) {
      const real a = std::abs(h - nominal_period_s_) <= 1e-9 * nominal_period_s_
                           ? nominal_alpha_
                           : -std::expm1(-h / p_.regressor_velocity_time_constant_s);
      s_.x2_filtered.v += a * (s_.x2_last.v - s_.x2_filtered.v);
      s_.x2_filtered.w += a * (s_.x2_last.w - s_.x2_filtered.w);
    }
    if (est_.type != EstimatorType::kGradient && tp.adaptive) {
      const real ts = est_.filter_time_constant_s;
      const real d = std::abs(h - nominal_period_s_) <= 1e-9 * nominal_period_s_ ? est_nominal_decay_
                                                                                : std::exp(-h / ts);
      const real ta = est_.torque_lag_s;
      const real dl = ta == 0.0 ? 0.0
                      : std::abs(h - nominal_period_s_) <= 1e-9 * nominal_period_s_ ? est_nominal_lag_decay_
                                                                                   : std::exp(-h / ta);
      advance_filters(s_.estimator, s_.x2_last, measured_regressor(tp, s_.x2_last), m.velocity,
                      measured_regressor(tp, m.velocity), h, ts, d, ta, dl);
      // the window's information and the a-priori error, then what they say (estimator.hpp)
      const Mat24 w = filtered_regressor(s_.estimator, m.velocity, ts);
      const Vec2 eps = w * s_.theta_hat - s_.estimator.torque_filtered;
      const real dw = std::abs(h - nominal_period_s_) <= 1e-9 * nominal_period_s_
                          ? est_nominal_window_decay_
                          : std::exp(-h / est_.identification_window_s);
      const int np = p_.torque.num_params();
      advance_information(est_, np, w, eps, dw, s_.estimator);
      identify(est_, np, s_.estimator, ident_);
      if (est_.type == EstimatorType::kLeastSquares) {
        least_squares_step(est_, np, w, s_.estimator.torque_filtered, h, s_.estimator.gain, s_.theta_hat,
                           ident_.hold);
        p_.torque.clamp_to_box(s_.theta_hat);
      }
    }
  } else {
    s_.x2_filtered = m.velocity;
    if (est_.type != EstimatorType::kGradient) {
      s_.estimator.velocity_filtered = Vec2(m.velocity.v, m.velocity.w);
      s_.estimator.friction_filtered = measured_regressor(tp, m.velocity);
      s_.estimator.torque_filtered.setZero();
      s_.estimator.torque_applied.setZero();
    }
  }
  // 2. the velocity law and the torque law
  out.ref = r;
  out.trig = shared_trig(t, m.pose, r);
  out.believed_error = tracking_error(m.pose, r, out.trig);
  compute(p_.velocity, static_cast<real>(t), m.pose, filter ? s_.x2_filtered : m.velocity, r, out.trig, out.cmd);
  p_.torque.compute(m.velocity, out.cmd, s_.theta_hat, s_.tau_m_hat, out.torque);
  out.theta_hat = s_.theta_hat;
  out.tau_m_hat = s_.tau_m_hat;
  // 3. the wheels: limit, quantisation, frozen adaptation
  out.tau_bar = out.torque.tau_bar;
  const real limit = p_.wheel_torque_limit_n_m;
  out.saturated = saturate_wheels(p_.geometry, limit, out.tau_bar, out.wheels);
  const real res = p_.torque_resolution_n_m;
  if (res > 0.0) quantise_command(p_.geometry, res, limit, out.wheels, out.tau_bar);
  if (out.saturated && p_.freeze_adaptation_when_saturated) {
    out.torque.theta_hat_dot.setZero();
    out.torque.tau_m_hat_dot.setZero();
  }
  if (est_.type != EstimatorType::kGradient && tp.adaptive) {
    if (est_.type == EstimatorType::kComposite) {
      const Mat24 w = filtered_regressor(s_.estimator, m.velocity, est_.filter_time_constant_s);
      const Vec2 eps = w * s_.theta_hat - s_.estimator.torque_filtered;
      out.torque.theta_hat_dot += composite_rate(est_, p_.torque.gamma_inv(), w, eps);
      // hold_unexcited: the whole rate (the tracking-error term too) onto the excited directions
      if (est_.hold_unexcited) out.torque.theta_hat_dot = (ident_.hold * out.torque.theta_hat_dot).eval();
      p_.torque.project_rate(s_.theta_hat, out.torque.theta_hat_dot);
    } else {
      out.torque.theta_hat_dot.setZero();  // least squares moves Theta_hat in step 1
    }
    s_.estimator.torque_last = out.tau_bar + tp.f * s_.tau_m_hat;
    if (est_.torque_lag_s > 0.0) s_.estimator.command_last = out.tau_bar;
  }
  out.identification = ident_;
  s_.theta_hat_dot = out.torque.theta_hat_dot;
  s_.tau_m_hat_dot = out.torque.tau_m_hat_dot;
  s_.x2_last = m.velocity;
  s_.t_last_s = t;
  s_.started = true;
  s_.last_command = out.wheels;
  return Status::kOk;
}

// --- the state's file form (the library with exceptions: it reads text) --------------------
#if NHTRACK_HAS_EXCEPTIONS

namespace {

void put(std::string& out, const char* key, double v) {
  out.append(key).append(": ").append(format_number(v)).append("\n");
}
template <class M>
void put_list(std::string& out, const char* key, const M& v) {
  out.append(key).append(": [");
  int n = 0;
  for (int i = 0; i < v.rows(); ++i)  // row by row
    for (int j = 0; j < v.cols(); ++j) out.append(n++ ? ", " : "").append(format_number(v(i, j)));
  out.append("]\n");
}
void put4(std::string& out, const char* key, const Vec4& v) { put_list(out, key, v); }

}  // namespace

std::string format_controller_state(const ControllerState& s) {
  std::string out = "# nhtrack controller state (Controller::state(); nhtrack::parse_controller_state)\n";
  put4(out, "theta_hat", s.theta_hat);
  put4(out, "tau_m_hat", s.tau_m_hat);
  put(out, "x2_filtered_v_m_per_s", s.x2_filtered.v);
  put(out, "x2_filtered_w_rad_per_s", s.x2_filtered.w);
  out.append("started: ").append(s.started ? "true" : "false").append("\n");
  put(out, "t_last_s", s.t_last_s);
  put(out, "x2_last_v_m_per_s", s.x2_last.v);
  put(out, "x2_last_w_rad_per_s", s.x2_last.w);
  put4(out, "theta_hat_dot", s.theta_hat_dot);
  put4(out, "tau_m_hat_dot", s.tau_m_hat_dot);
  put(out, "last_command_right_n_m", s.last_command.right_n_m);
  put(out, "last_command_left_n_m", s.last_command.left_n_m);
  // composite and least_squares (optional when reading: all zero if absent)
  const EstimatorState& e = s.estimator;
  put_list(out, "estimator_velocity_filtered", e.velocity_filtered);
  put_list(out, "estimator_torque_filtered", e.torque_filtered);
  put_list(out, "estimator_friction_filtered", e.friction_filtered);
  put_list(out, "estimator_torque_last", e.torque_last);
  put_list(out, "estimator_gain", e.gain);
  put_list(out, "estimator_information", e.information);
  put_list(out, "estimator_residual_information", e.residual_information);
  // torque_controller.estimator.torque_lag_s > 0 only (absent: zero)
  if ((e.command_last.array() != 0.0).any() || (e.torque_applied.array() != 0.0).any()) {
    put_list(out, "estimator_command_last", e.command_last);
    put_list(out, "estimator_torque_applied", e.torque_applied);
  }
  return out;
}

namespace {

// a number as format_number writes it (and inf, nan), the whole of [b, e)
bool parse_double(const std::string& s, double& out) {
  if (s.empty()) return false;
  if (s == "nan" || s == "inf" || s == "-inf") {
    out = s == "nan" ? std::nan("") : (s[0] == '-' ? -INFINITY : INFINITY);
    return true;
  }
  // from_chars: the C locale whatever the process set (strtod reads "0.5" as 0 under a
  // decimal-comma locale), and only the forms format_number writes
  const auto r = std::from_chars(s.data(), s.data() + s.size(), out);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

std::string trim_blanks(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

}  // namespace

ControllerState parse_controller_state(const std::string& text, const std::string& file) {
  ControllerState s;
  static const char* keys[] = {"theta_hat",          "tau_m_hat",
                               "x2_filtered_v_m_per_s", "x2_filtered_w_rad_per_s",
                               "started",            "t_last_s",
                               "x2_last_v_m_per_s",  "x2_last_w_rad_per_s",
                               "theta_hat_dot",      "tau_m_hat_dot",
                               "last_command_right_n_m", "last_command_left_n_m",
                               "estimator_velocity_filtered", "estimator_torque_filtered",
                               "estimator_friction_filtered", "estimator_torque_last",
                               "estimator_gain", "estimator_information",
                               "estimator_residual_information", "estimator_command_last",
                               "estimator_torque_applied"};
  constexpr int kKeys = 21;
  constexpr int kRequired = 12;  // the estimator's keys may be absent (a state written before them)
  bool seen[kKeys] = {};
  int line_no = 0;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    const std::size_t nl = text.find('\n', pos);
    const std::string line = text.substr(pos, nl == std::string::npos ? std::string::npos : nl - pos);
    pos = nl == std::string::npos ? text.size() + 1 : nl + 1;
    ++line_no;
    const std::string body = trim_blanks(line.substr(0, line.find('#')));
    if (body.empty()) continue;
    const std::size_t colon = body.find(':');
    const int col0 = static_cast<int>(line.find_first_not_of(" \t")) + 1;
    if (colon == std::string::npos)
      NHTRACK_THROW(InvalidInput("state", body, "must be `key: value`", {file, line_no, col0}));
    const std::string key = trim_blanks(body.substr(0, colon));
    const std::string val = trim_blanks(body.substr(colon + 1));
    const int vcol = static_cast<int>(line.find(val, line.find(':'))) + 1;
    const SourceLocation at{file, line_no, vcol};
    int k = -1;
    for (int i = 0; i < kKeys; ++i)
      if (key == keys[i]) k = i;
    if (k < 0) NHTRACK_THROW(InvalidInput("state." + key, key, "unknown key", {file, line_no, col0}));
    if (seen[k]) NHTRACK_THROW(InvalidInput("state." + key, key, "duplicate key", {file, line_no, col0}));
    seen[k] = true;
    const std::string field = "state." + key;
    if (k == 4) {
      if (val != "true" && val != "false") NHTRACK_THROW(InvalidInput(field, val, "must be true or false", at));
      s.started = val == "true";
      continue;
    }
    if (k == 0 || k == 1 || k == 8 || k == 9 || k >= kRequired) {
      static const int sizes[] = {2, 2, 8, 2, 16, 16, 16, 2, 2};
      const int len = k >= kRequired ? sizes[k - kRequired] : 4;
      const std::string rule = "must be a list of " + std::to_string(len) + " finite numbers";
      if (val.size() < 2 || val.front() != '[' || val.back() != ']') NHTRACK_THROW(InvalidInput(field, val, rule, at));
      Eigen::Matrix<real, 16, 1> v = Eigen::Matrix<real, 16, 1>::Zero();
      std::string inner = val.substr(1, val.size() - 2);
      int n = 0;
      std::size_t p0 = 0;
      while (p0 <= inner.size()) {
        const std::size_t c = inner.find(',', p0);
        const std::string item = trim_blanks(inner.substr(p0, c == std::string::npos ? std::string::npos : c - p0));
        double x = 0.0;
        if (n >= len || !parse_double(item, x) || !std::isfinite(x))
          NHTRACK_THROW(InvalidInput(field, val, rule, at));
        v(n++) = static_cast<real>(x);
        if (c == std::string::npos) break;
        p0 = c + 1;
      }
      if (n != len) NHTRACK_THROW(InvalidInput(field, val, rule, at));
      EstimatorState& e = s.estimator;
      switch (k) {
        case 12: e.velocity_filtered = v.head<2>(); break;
        case 13: e.torque_filtered = v.head<2>(); break;
        case 14:
          for (int i = 0; i < 8; ++i) e.friction_filtered(i / 4, i % 4) = v(i);
          break;
        case 15: e.torque_last = v.head<2>(); break;
        case 16:
          for (int i = 0; i < 16; ++i) e.gain(i / 4, i % 4) = v(i);
          break;
        case 17:
          for (int i = 0; i < 16; ++i) e.information(i / 4, i % 4) = v(i);
          break;
        case 18:
          for (int i = 0; i < 16; ++i) e.residual_information(i / 4, i % 4) = v(i);
          break;
        case 19: e.command_last = v.head<2>(); break;
        case 20: e.torque_applied = v.head<2>(); break;
        default:
          (k == 0 ? s.theta_hat : k == 1 ? s.tau_m_hat : k == 8 ? s.theta_hat_dot : s.tau_m_hat_dot) = v.head<4>();
      }
      continue;
    }
    double x = 0.0;
    if (!parse_double(val, x) || !std::isfinite(x)) NHTRACK_THROW(InvalidInput(field, val, "must be a finite number", at));
    switch (k) {
      case 2: s.x2_filtered.v = static_cast<real>(x); break;
      case 3: s.x2_filtered.w = static_cast<real>(x); break;
      case 5: s.t_last_s = x; break;
      case 6: s.x2_last.v = static_cast<real>(x); break;
      case 7: s.x2_last.w = static_cast<real>(x); break;
      case 10: s.last_command.right_n_m = static_cast<real>(x); break;
      default: s.last_command.left_n_m = static_cast<real>(x); break;
    }
  }
  for (int i = 0; i < kRequired; ++i)
    if (!seen[i]) NHTRACK_THROW(InvalidInput(std::string("state.") + keys[i], "(missing)", "is required", {file, 0, 0}));
  return s;
}

#endif  // NHTRACK_HAS_EXCEPTIONS

}  // namespace nhtrack
