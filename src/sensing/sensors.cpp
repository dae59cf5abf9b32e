#include <cmath>

#include "../core/splitmix64.hpp"
#include "nhtrack/core/error.hpp"
#include "nhtrack/sensing/sensing.hpp"

namespace nhtrack {

const char* to_string(PoseSource p) {
  switch (p) {
    case PoseSource::kTruth: return "truth";
    case PoseSource::kOdometry: return "odometry";
    case PoseSource::kLocalization: return "localization";
    case PoseSource::kFused: return "fused";
  }
  return "?";
}

const char* to_string(VelocitySource v) { return v == VelocitySource::kTruth ? "truth" : "encoders"; }

bool SensingSpec::is_truth() const {
  return pose == PoseSource::kTruth && velocity == VelocitySource::kTruth && !noise.any();
}

namespace {
void nonneg(const std::string& field, double v) {
  if (!(std::isfinite(v) && v >= 0.0))
    throw InvalidInput(field, format_number(v), "must be finite and >= 0");
}
void rel_error(const std::string& field, double v) {
  if (!(std::isfinite(v) && v > -1.0 && v < 1.0))
    throw InvalidInput(field, format_number(v),
                       "must be a relative error between -1 and 1 (0.002 = 0.2 %)");
}
}  // namespace

void SensingSpec::validate(double control_rate_hz) const {
  if (encoders.counts_per_rev < 0)
    throw InvalidInput("sensing.encoders.counts_per_rev", std::to_string(encoders.counts_per_rev),
                       "must be an integer >= 0 (0 = exact angles)");
  if (encoders.counts_per_rev > 1'000'000'000L)
    throw InvalidInput("sensing.encoders.counts_per_rev", std::to_string(encoders.counts_per_rev),
                       "must be at most 1e9");
  nonneg("sensing.encoders.velocity_filter_time_constant_s",
         encoders.velocity_filter_time_constant_s);
  rel_error("sensing.odometry.wheel_radius_error", odometry.wheel_radius_error);
  rel_error("sensing.odometry.right_wheel_radius_error", odometry.right_wheel_radius_error);
  rel_error("sensing.odometry.left_wheel_radius_error", odometry.left_wheel_radius_error);
  rel_error("sensing.odometry.half_track_error", odometry.half_track_error);
  if (!(1.0 + odometry.wheel_radius_error + odometry.right_wheel_radius_error > 0.0 &&
        1.0 + odometry.wheel_radius_error + odometry.left_wheel_radius_error > 0.0))
    throw InvalidInput("sensing.odometry.wheel_radius_error",
                       format_number(odometry.wheel_radius_error),
                       "with the per-wheel error gives a wheel radius <= 0");
  const auto& l = localization;
  nonneg("sensing.localization.rate_hz", l.rate_hz);
  nonneg("sensing.localization.position_sd_m", l.position_sd_m);
  nonneg("sensing.localization.heading_sd_rad", l.heading_sd_rad);
  nonneg("sensing.localization.latency_s", l.latency_s);
  if (l.latency_s > 1.0)
    throw InvalidInput("sensing.localization.latency_s", format_number(l.latency_s),
                       "must be between 0 and 1 s");
  if (l.rate_hz > 0.0 && control_rate_hz > 0.0 && l.rate_hz > control_rate_hz * (1.0 + 1e-12))
    throw InvalidInput("sensing.localization.rate_hz", format_number(l.rate_hz),
                       "must not exceed control.rate_hz = " + format_number(control_rate_hz) +
                           " (fixes are taken at control samples)");
  if ((pose == PoseSource::kLocalization || pose == PoseSource::kFused) && !(l.rate_hz > 0.0))
    throw InvalidInput("sensing.localization.rate_hz", format_number(l.rate_hz),
                       std::string("must be > 0 for sensing.pose ") + to_string(pose));
  nonneg("sensing.noise.position_sd_m", noise.position_sd_m);
  nonneg("sensing.noise.heading_sd_rad", noise.heading_sd_rad);
  nonneg("sensing.noise.velocity_relative_sd", noise.velocity_relative_sd);
  nonneg("sensing.noise.velocity_sd_m_per_s", noise.velocity_sd_m_per_s);
  nonneg("sensing.noise.angular_velocity_sd_rad_per_s", noise.angular_velocity_sd_rad_per_s);
  nonneg("sensing.fused.wheel_increment_relative_sd", fused.wheel_increment_relative_sd);
}

using detail::splitmix64;

NormalStream::NormalStream(std::uint64_t seed, std::uint64_t stream)
    : g_(splitmix64(splitmix64(seed) ^ splitmix64(stream + 0x632BE59BD9B4E019ULL))) {}

double NormalStream::uniform() {
  return (static_cast<double>(g_() >> 11) + 1.0) * (1.0 / 9007199254740992.0);
}

double NormalStream::normal() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  const double u1 = uniform(), u2 = uniform();
  const double rad = std::sqrt(-2.0 * std::log(u1));
  const double ang = 2.0 * kPi * u2;
  spare_ = rad * std::sin(ang);
  has_spare_ = true;
  return rad * std::cos(ang);
}

double Sensors::quantise(double phi, long counts_per_rev) {
  if (counts_per_rev <= 0) return phi;
  const double q = 2.0 * kPi / static_cast<double>(counts_per_rev);
  return std::floor(phi / q) * q;
}

std::int64_t Sensors::count(double phi, long counts_per_rev) {
  return static_cast<std::int64_t>(std::floor(phi / (2.0 * kPi / static_cast<double>(counts_per_rev))));
}

Sensors::Sensors(const SensingSpec& spec, const RobotParams& robot, double period_s)
    : spec_(spec), h_(period_s), fix_noise_(spec.seed, 1), read_noise_(spec.seed, 2) {
  const auto& o = spec.odometry;
  r_right_ = robot.wheel_radius_m * (1.0 + o.wheel_radius_error + o.right_wheel_radius_error);
  r_left_ = robot.wheel_radius_m * (1.0 + o.wheel_radius_error + o.left_wheel_radius_error);
  half_track_ = robot.half_track_m * (1.0 + o.half_track_error);
  // the robot's odometry on the assumed geometry (SensingSpec::validate keeps it > 0), fed
  // with the modelled encoders' angles (update_angles: the counts and counter width are unused)
  odom_.set_params({r_right_, r_left_, half_track_, spec.encoders.counts_per_rev, 64});
  true_radius_ = robot.wheel_radius_m;
  true_half_track_ = robot.half_track_m;
  const double tc = spec.encoders.velocity_filter_time_constant_s;
  lp_alpha_ = tc > 0.0 ? -std::expm1(-h_ / tc) : 1.0;
  const std::size_t lag_steps =
      static_cast<std::size_t>(std::ceil(spec.localization.latency_s / h_ + 1e-9)) + 2;
  pending_.resize(lag_steps + 1);
  filter_.reset({}, lag_steps + 1);
  const long cpr = spec.encoders.counts_per_rev;
  const double q = cpr > 0 ? 2.0 * kPi / static_cast<double>(cpr) : 0.0;
  // one increment's quantisation error: the difference of two uniform errors on [0, q)
  filter_.set_geometry(r_right_, r_left_, half_track_, q / std::sqrt(6.0),
                       spec.fused.wheel_increment_relative_sd);
}

void Sensors::read_encoders(const WheelAngles& phi, double& d_right, double& d_left) {
  const long cpr = spec_.encoders.counts_per_rev;
  const WheelAngles now{quantise(phi.right_rad, cpr), quantise(phi.left_rad, cpr)};
  d_right = now.right_rad - last_q_.right_rad;
  d_left = now.left_rad - last_q_.left_rad;
  last_q_ = now;
  speed_right_ += lp_alpha_ * (d_right / h_ - speed_right_);
  speed_left_ += lp_alpha_ * (d_left / h_ - speed_left_);
}

void Sensors::localise(double t, const Pose& q) {
  arrivals_ = 0;
  const LocalizationSpec& l = spec_.localization;
  if (!(l.rate_hz > 0.0)) return;
  // take the fixes due at or before t (at most one per sample: rate <= control rate)
  if (static_cast<double>(next_fix_) / l.rate_hz <= t + 1e-9 / l.rate_hz) {
    while (static_cast<double>(next_fix_) / l.rate_hz <= t + 1e-9 / l.rate_hz) ++next_fix_;
    Pose z = q;
    z.x += l.position_sd_m * fix_noise_.normal();
    z.y += l.position_sd_m * fix_noise_.normal();
    z.theta += l.heading_sd_rad * fix_noise_.normal();
    const std::size_t n = pending_.size();
    if (pending_size_ == n) {  // cannot happen: the ring holds the latency in periods + 2
      pending_head_ = (pending_head_ + 1) % n;
      --pending_size_;
    }
    pending_[(pending_head_ + pending_size_) % n] = {t + l.latency_s, step_, z};
    ++pending_size_;
  }
  // deliver the fixes that have arrived, oldest first
  const Mat3 rm = Vec3(l.position_sd_m * l.position_sd_m, l.position_sd_m * l.position_sd_m,
                       l.heading_sd_rad * l.heading_sd_rad)
                      .asDiagonal();
  // a filter needs a non-singular innovation: exact fixes get a floor of (1 um, 1 urad)
  const Mat3 rm_filter = rm + 1e-12 * Mat3::Identity();
  while (pending_size_ > 0) {
    const PendingFix& f = pending_[pending_head_];
    if (f.arrive_s > t + 1e-9 * h_) break;
    held_fix_ = f.pose;
    if (arrivals_ < kMaxArrivals) arrived_[arrivals_] = {static_cast<std::size_t>(step_ - f.step), f.pose};
    ++arrivals_;
    if (spec_.pose == PoseSource::kFused)
      filter_.correct(static_cast<std::size_t>(step_ - f.step), f.pose, rm_filter);
    pending_head_ = (pending_head_ + 1) % pending_.size();
    --pending_size_;
  }
}

void Sensors::add_noise(Measurement& m) {
  const NoiseSpec& n = spec_.noise;
  if (!n.any()) return;
  m.pose.x += n.position_sd_m * read_noise_.normal();
  m.pose.y += n.position_sd_m * read_noise_.normal();
  m.pose.theta += n.heading_sd_rad * read_noise_.normal();
  const double v = m.x2.v, w = m.x2.w;
  m.x2.v += std::abs(v) * n.velocity_relative_sd * read_noise_.normal() +
            n.velocity_sd_m_per_s * read_noise_.normal();
  m.x2.w += std::abs(w) * n.velocity_relative_sd * read_noise_.normal() +
            n.angular_velocity_sd_rad_per_s * read_noise_.normal();
}

void Sensors::start(const Pose& q, const Velocity& x2, const WheelAngles& phi, Measurement& out) {
  step_ = 0;
  odom_.reset(q);
  held_fix_ = q;
  filter_.reset(q, pending_.size());
  // the encoders ran before t = 0 at the initial wheel speeds (the plant's true geometry)
  const long cpr = spec_.encoders.counts_per_rev;
  last_q_ = {quantise(phi.right_rad, cpr), quantise(phi.left_rad, cpr)};
  speed_right_ = (x2.v + true_half_track_ * x2.w) / true_radius_;
  speed_left_ = (x2.v - true_half_track_ * x2.w) / true_radius_;
  next_fix_ = 0;
  pending_size_ = pending_head_ = 0;
  out.pose = q;
  localise(0.0, q);
  if (spec_.pose == PoseSource::kLocalization) out.pose = held_fix_;
  if (spec_.pose == PoseSource::kFused) out.pose = filter_.pose();
  out.x2 = spec_.velocity == VelocitySource::kEncoders ? encoder_velocity() : x2;
  add_noise(out);
}

Velocity Sensors::encoder_velocity() const {
  return Odometry::body_velocity(r_right_, r_left_, half_track_, speed_right_, speed_left_);
}

void Sensors::sample(double t, const Pose& q, const Velocity& x2, const WheelAngles& phi,
                     Measurement& out) {
  ++step_;
  double dr = 0.0, dl = 0.0;
  if (spec_.uses_encoders()) {
    read_encoders(phi, dr, dl);
    OdometryStep step;
    odom_.update_angles(dr, dl, h_, step);
    if (spec_.pose == PoseSource::kFused) filter_.predict(dr, dl);
  }
  localise(t, q);
  switch (spec_.pose) {
    case PoseSource::kTruth: out.pose = q; break;
    case PoseSource::kOdometry: out.pose = odom_.pose(); break;
    case PoseSource::kLocalization: out.pose = held_fix_; break;
    case PoseSource::kFused: out.pose = filter_.pose(); break;
  }
  out.x2 = spec_.velocity == VelocitySource::kEncoders ? encoder_velocity() : x2;
  add_noise(out);
}

}  // namespace nhtrack
