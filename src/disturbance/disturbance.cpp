#include "nhtrack/disturbance/disturbance.hpp"

#include <cmath>
#include <string>

#include "nhtrack/core/dual.hpp"
#include "nhtrack/core/error.hpp"

namespace nhtrack {
namespace {
void fin(const char* prefix, const char* name, double v) {
  if (!std::isfinite(v))
    throw InvalidInput(std::string(prefix) + "." + name, format_number(v), "must be finite");
}
}  // namespace

void DisturbanceParams::validate(const char* prefix) const {
  fin(prefix, "amplitude", amplitude);
  fin(prefix, "frequency_rad_per_s", frequency_rad_per_s);
  if (std::abs(frequency_rad_per_s) > kMaxDisturbanceFrequency_rad_per_s)
    throw InvalidInput(std::string(prefix) + ".frequency_rad_per_s", format_number(frequency_rad_per_s),
                       "must be within +/- " + format_number(kMaxDisturbanceFrequency_rad_per_s) +
                           " rad/s (the integrator resolves every period)");
  fin(prefix, "offset", offset);
  fin(prefix, "transient_gain", transient_gain);
}

Mat3 DisturbanceParams::internal_model_e() const {
  Mat3 e = Mat3::Zero();
  e(0, 1) = frequency_rad_per_s;
  e(1, 0) = -frequency_rad_per_s;
  return e;
}

Mat23 DisturbanceParams::internal_model_f() {
  return (Mat23() << 1.0, 0.0, 1.0, 0.0, 1.0, 1.0).finished();
}

Vec3 Disturbance::tau_m(double t) const {
  if (!p.enabled) return Vec3::Zero();
  const double ph = p.frequency_rad_per_s * t;
  return {p.amplitude * std::sin(ph), p.amplitude * std::cos(ph), p.offset};
}

Vec2 Disturbance::tau_l(double t) const {
  if (!p.enabled) return Vec2::Zero();
  return {p.transient_gain * std::exp(-t) * std::sin(t), p.transient_gain * std::exp(-t * t)};
}

Vec2 Disturbance::tau_bar_d(double t) const {
  if (!p.enabled) return Vec2::Zero();
  double s1, c1;
  sincos_of(t, s1, c1);
  return tau_bar_d(t, s1, c1);
}

Vec2 Disturbance::tau_bar_d(double t, double s1, double c1) const {
  if (!p.enabled) return Vec2::Zero();
  const double om = p.frequency_rad_per_s;
  double sw, cw;
  if (om >= 1.0 && om <= 16.0 && om == std::floor(om)) {
    // sin((k+1) t) = sin(k t) cos t + cos(k t) sin t, cos((k+1) t) = cos(k t) cos t - sin(k t) sin t
    sw = s1;
    cw = c1;
    for (int k = 1; k < static_cast<int>(om); ++k) {
      const double s = sw * c1 + cw * s1;
      cw = cw * c1 - sw * s1;
      sw = s;
    }
  } else {
    sincos_of(om * t, sw, cw);
  }
  // tau_l + F tau_m, with F = [[1, 0, 1], [0, 1, 1]]. e^{-x} is exactly 0 in double for
  // x > 745.14, so beyond 746 the call is skipped (bit for bit the same; long runs are cheaper)
  const double e1 = t > 746.0 ? 0.0 : std::exp(-t);
  const double e2 = t * t > 746.0 ? 0.0 : std::exp(-t * t);
  return {p.transient_gain * e1 * s1 + p.amplitude * sw + p.offset,
          p.transient_gain * e2 + p.amplitude * cw + p.offset};
}

void VelocityDisturbanceParams::validate(const char* prefix) const {
  fin(prefix, "amplitude_v_m_per_s", amplitude_v_m_per_s);
  fin(prefix, "amplitude_w_rad_per_s", amplitude_w_rad_per_s);
  if (!std::isfinite(decay_rate_per_s) || decay_rate_per_s <= 0.0)
    throw InvalidInput(std::string(prefix) + ".decay_rate_per_s", format_number(decay_rate_per_s),
                       "must be finite and > 0 (v_d must be square integrable)");
}

Velocity VelocityDisturbanceParams::at(double t) const {
  const double k = std::exp(-decay_rate_per_s * t);
  return {amplitude_v_m_per_s * k, amplitude_w_rad_per_s * k};
}

}  // namespace nhtrack
