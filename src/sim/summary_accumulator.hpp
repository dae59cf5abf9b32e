// Streaming summary: constant memory, independent of the number of grid points.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

#include "nhtrack/sim/collision.hpp"
#include "nhtrack/sim/simulator.hpp"
#include "path_corridor.hpp"
#include "step_peaks.hpp"

namespace nhtrack {

// |tau_bar_1|, |tau_bar_2|, |tau_r|, |tau_l| of an observation: the quantities with peaks
inline detail::PeakValues peak_values(const Observation& o) {
  return {std::abs(o.torque.tau_bar(0)), std::abs(o.torque.tau_bar(1)),
          std::abs(o.wheels.right_n_m), std::abs(o.wheels.left_n_m)};
}

// one trace row from a sampled or integrated instant
inline TraceRow make_row(double t, const State& s, const Observation& o) {
  TraceRow r;
  r.t = t;
  r.pose = {s[0], s[1], s[2]};
  r.ref = o.ref;
  r.error = o.error;
  r.x2 = o.x2;
  r.cmd = o.cmd;
  r.tau_bar = o.torque.tau_bar;
  r.wheels = o.wheels;
  r.theta_hat = Vec4(s[5], s[6], s[7], s[8]);
  r.tau_m_hat = Vec4(s[9], s[10], s[11], s[12]);
  r.tau_d = o.tau_d;
  r.saturated = o.saturated;
  return r;
}

// first non-finite quantity of a state or of the controller's outputs, or nullptr
inline const char* non_finite(const State& s, const Observation& o) {
  // the usual case in one vectorised pass: x - x is 0 when x is finite, NaN otherwise, and a
  // sum with a NaN is NaN (in any order); then the names in order
  using S = Eigen::Matrix<double, kStateSize, 1>;
  using O = Eigen::Matrix<double, 6, 1>;
  const O out(o.cmd.v, o.cmd.w, o.cmd.v_dot, o.cmd.w_dot, o.torque.tau_bar(0), o.torque.tau_bar(1));
  const Eigen::Map<const S> x(s.data());
  if ((x - x).sum() + (out - out).sum() == 0.0) return nullptr;
  for (std::size_t i = 0; i < kStateSize; ++i)
    if (!std::isfinite(s[i])) return state_name(i);
  if (!std::isfinite(o.cmd.v)) return "v_star";
  if (!std::isfinite(o.cmd.w)) return "w_star";
  if (!std::isfinite(o.cmd.v_dot)) return "v_star_dot";
  if (!std::isfinite(o.cmd.w_dot)) return "w_star_dot";
  if (!std::isfinite(o.torque.tau_bar(0))) return "tau_bar[0]";
  if (!std::isfinite(o.torque.tau_bar(1))) return "tau_bar[1]";
  return nullptr;
}

class SummaryAccumulator {
 public:
  // ref: the run's reference (its rest time, Reference::rest_time_s, and its path)
  SummaryAccumulator(const Scenario& sc, int num_params, const Reference& ref)
      : name_(sc.name), last5_from_(sc.duration_s - 5.0), num_params_(num_params), corridor_(ref),
        collision_(sc.footprint_polygon(), obstacle_polygons(sc)) {
    const double rest_time_s = ref.rest_time_s();
    conv_.rest_time_s = rest_time_s;
    conv_.window_start_s = sc.duration_s - sc.goal.window_s;
    if (rest_time_s > conv_.window_start_s && rest_time_s < sc.duration_s)
      conv_.window_start_s = rest_time_s;
    conv_.window_start_s = std::max(0.0, conv_.window_start_s);
    drift_from_ = sc.duration_s - std::min(sc.goal.drift_window_s, 0.5 * sc.duration_s);
    sensed_ = !sc.sensing.is_truth();
    wheel_friction_ = sc.torque_controller.wheel_friction.enabled;
    internal_model_size_ = sc.torque_controller.q();
  }

  // a control sample of the sampled-data loop (peak in the window, chatter)
  void add_sample(double t, const Observation& o) {
    const double peak = std::max(std::abs(o.wheels.right_n_m), std::abs(o.wheels.left_n_m));
    if (t >= conv_.window_start_s - 1e-12) window_peak_ = std::max(window_peak_, peak);
    if (t >= drift_from_ - 1e-12) drift_peak_ = std::max(drift_peak_, peak);
    if (has_prev_) {
      const double dr = o.wheels.right_n_m - prev_wheels_.right_n_m;
      const double dl = o.wheels.left_n_m - prev_wheels_.left_n_m;
      chatter_sq_ += 0.5 * (dr * dr + dl * dl);
      ++chatter_n_;
    }
    prev_wheels_ = o.wheels;
    has_prev_ = true;
    sampled_ = true;
  }
  // the controller's own error at a grid point (sensing other than truth)
  void add_believed(double t, const TrackingError& e) {
    const double ex = e.x_e, ey = e.y_e, et = wrap_angle(e.theta_e);
    b_sq_.x_e += ex * ex;
    b_sq_.y_e += ey * ey;
    b_sq_.theta_e += et * et;
    ++b_n_;
    b_final_ = std::hypot(ex, ey);
    if (t >= conv_.window_start_s - 1e-12) b_window_ = std::max(b_window_, b_final_);
  }

  void add_peak(const Observation& o) {
    ++evaluations_;
    saturated_ += o.saturated ? 1 : 0;
    peak_tau_(0) = std::max(peak_tau_(0), std::abs(o.torque.tau_bar(0)));
    peak_tau_(1) = std::max(peak_tau_(1), std::abs(o.torque.tau_bar(1)));
    peak_wheel_.right_n_m = std::max(peak_wheel_.right_n_m, std::abs(o.wheels.right_n_m));
    peak_wheel_.left_n_m = std::max(peak_wheel_.left_n_m, std::abs(o.wheels.left_n_m));
  }

  // a sample taken to refine a peak (step_peaks.hpp): raises the peaks, and is not counted as
  // a control evaluation in saturated_fraction
  void raise_peaks(const detail::PeakValues& v) {
    peak_tau_(0) = std::max(peak_tau_(0), v[0]);
    peak_tau_(1) = std::max(peak_tau_(1), v[1]);
    peak_wheel_.right_n_m = std::max(peak_wheel_.right_n_m, v[2]);
    peak_wheel_.left_n_m = std::max(peak_wheel_.left_n_m, v[3]);
  }

  void add_grid(double t, const Observation& o, const State& x) {
    add_peak(o);
    if (n_ == 0) min_theta_hat_ = Vec2(x[5], x[6]);
    min_theta_hat_ = min_theta_hat_.cwiseMin(Vec2(x[5], x[6]));
    const double ex = o.error.x_e, ey = o.error.y_e, et = wrap_angle(o.error.theta_e);
    sum_sq_.x_e += ex * ex;
    sum_sq_.y_e += ey * ey;
    sum_sq_.theta_e += et * et;
    ++n_;
    if (t >= last5_from_ - 1e-12) {
      last5_reached_ = true;
      last5_.x_e = std::max(last5_.x_e, std::abs(ex));
      last5_.y_e = std::max(last5_.y_e, std::abs(ey));
      last5_.theta_e = std::max(last5_.theta_e, std::abs(et));
    }
    if (t >= drift_from_ - 1e-12) {
      // least-squares slope of M_hat, I_hat against t (centred at the window start)
      const double u = t - drift_from_;
      ++d_n_;
      d_t_ += u;
      d_tt_ += u * u;
      d_m_ += x[5];
      d_i_ += x[6];
      d_tm_ += u * x[5];
      d_ti_ += u * x[6];
      d_pos_sq_ += ex * ex + ey * ey;
      if (!sampled_)
        drift_peak_ = std::max({drift_peak_, std::abs(o.wheels.right_n_m), std::abs(o.wheels.left_n_m)});
    }
    if (!sampled_ && t >= conv_.window_start_s - 1e-12)
      window_peak_ = std::max({window_peak_, std::abs(o.wheels.right_n_m), std::abs(o.wheels.left_n_m)});
    corridor_.add(t, x[0], x[1], x[2]);
    if (!collision_.empty()) collision_.add_pose(t, Pose{x[0], x[1], x[2]});
    if (t >= conv_.window_start_s - 1e-12) {
      conv_.window_reached = true;
      conv_.max_position_error_m = std::max(conv_.max_position_error_m, std::hypot(ex, ey));
      conv_.max_heading_error_rad = std::max(conv_.max_heading_error_rad, std::abs(et));
    }
  }

  void finish(Summary& s, const State& x, double t_end, const Observation& last) const {
    finish(s, x, t_end, last.error);
  }
  // last: the tracking error at t_end
  void finish(Summary& s, const State& x, double t_end, const TrackingError& last) const {
    s.scenario = name_;
    s.t_end = t_end;
    s.final_error = {last.x_e, last.y_e, wrap_angle(last.theta_e)};
    s.max_abs_error_last_5s = last5_;
    s.last_5s_reached = last5_reached_;
    const double n = n_ > 0 ? static_cast<double>(n_) : 1.0;
    s.rms_error = {std::sqrt(sum_sq_.x_e / n), std::sqrt(sum_sq_.y_e / n),
                   std::sqrt(sum_sq_.theta_e / n)};
    s.peak_abs_tau_bar = peak_tau_;
    s.peak_abs_wheel_torque = peak_wheel_;
    s.num_params = num_params_;
    s.wheel_friction = wheel_friction_;
    s.internal_model_size = internal_model_size_;
    s.final_theta_hat = Vec4(x[5], x[6], x[7], x[8]);
    s.final_tau_m_hat = Vec4(x[9], x[10], x[11], x[12]);
    s.final_state = x;
    s.min_theta_hat = min_theta_hat_;
    s.convergence = conv_;
    s.convergence.final_position_error_m = std::hypot(last.x_e, last.y_e);
    s.saturated_fraction =
        evaluations_ > 0 ? static_cast<double>(saturated_) / static_cast<double>(evaluations_) : 0.0;
    s.drift_window_start_s = drift_from_;
    const double nd = static_cast<double>(d_n_);
    const double den = nd * d_tt_ - d_t_ * d_t_;
    if (d_n_ >= 2 && den > 0.0)
      s.estimate_drift_per_h = 3600.0 * Vec2((nd * d_tm_ - d_t_ * d_m_) / den,
                                             (nd * d_ti_ - d_t_ * d_i_) / den);
    s.peak_wheel_torque_window_n_m = window_peak_;
    s.drift_window_peak_wheel_torque_n_m = drift_peak_;
    s.drift_window_rms_position_error_m = d_n_ > 0 ? std::sqrt(d_pos_sq_ / nd) : 0.0;
    s.torque_chatter_rms_n_m = chatter_n_ > 0 ? std::sqrt(chatter_sq_ / static_cast<double>(chatter_n_))
                               : sampled_   ? 0.0
                                            : std::numeric_limits<double>::quiet_NaN();
    s.corridor_max_path_distance_m = corridor_.max_path_distance_m();
    s.swing_max_heading_excursion_rad = corridor_.max_heading_excursion_rad();
    if (!collision_.empty()) {
      s.has_obstacles = true;
      s.obstacles = collision_.obstacles();
      s.min_clearance_m = collision_.min_clearance_m();
      s.collided_at_s = collision_.collided_at_s();
      s.collided_with = collision_.collided_with();
    }
    s.sensed = sensed_;
    if (sensed_) {
      const double nb = b_n_ > 0 ? static_cast<double>(b_n_) : 1.0;
      s.believed_rms_error = {std::sqrt(b_sq_.x_e / nb), std::sqrt(b_sq_.y_e / nb),
                              std::sqrt(b_sq_.theta_e / nb)};
      s.believed_max_position_error_window_m = b_window_;
      s.believed_final_position_error_m = b_final_;
    }
  }

 private:
  std::string name_;
  double last5_from_;
  int num_params_;
  Vec2 peak_tau_ = Vec2::Zero();
  WheelTorques peak_wheel_;
  ErrorTriple sum_sq_;
  ErrorTriple last5_;
  long n_ = 0;
  long evaluations_ = 0;
  long saturated_ = 0;
  Vec2 min_theta_hat_ = Vec2::Zero();
  Convergence conv_;
  bool last5_reached_ = false;
  double drift_from_ = 0.0;
  long d_n_ = 0;
  double d_t_ = 0, d_tt_ = 0, d_m_ = 0, d_i_ = 0, d_tm_ = 0, d_ti_ = 0;
  double window_peak_ = 0.0;
  double drift_peak_ = 0.0, d_pos_sq_ = 0.0;
  WheelTorques prev_wheels_;
  bool has_prev_ = false, sampled_ = false;
  double chatter_sq_ = 0.0;
  long chatter_n_ = 0;
  bool sensed_ = false;
  bool wheel_friction_ = false;
  int internal_model_size_ = 3;
  ErrorTriple b_sq_;
  long b_n_ = 0;
  double b_final_ = 0.0, b_window_ = 0.0;
  detail::PathCorridor corridor_;
  CollisionChecker collision_;

  static std::vector<Polygon2> obstacle_polygons(const Scenario& sc) {
    std::vector<Polygon2> out;
    for (const ObstacleSpec& o : sc.obstacles) out.push_back(o.polygon());
    return out;
  }
};

}  // namespace nhtrack
