// The `auto` settings (include/nhtrack/control/derived_settings.hpp).
#include "nhtrack/control/derived_settings.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "nhtrack/control/estimator.hpp"
#include "nhtrack/core/error.hpp"

namespace nhtrack {

void AdaptiveTorqueParams::with_derived(real limit_n_m, real rate_hz, AdaptiveTorqueParams& q,
                                        const char* prefix) const {
  q = *this;
  const std::string pf(prefix);
  const real om = adaptation_frequency_rad_per_s;
  if (!std::isnan(om)) {
    if (!(std::isfinite(om) && om > 0.0))
      NHTRACK_THROW(InvalidInput(pf + ".adaptation_frequency_rad_per_s", format_number(om), "must be finite and > 0"));
    if (!gamma_auto)
      NHTRACK_THROW(InvalidInput(pf + ".adaptation_frequency_rad_per_s", format_number(om),
                                 "sizes gamma: auto only (gamma is given)"));
  }
  const bool scales = gamma_auto || excitation_threshold_auto;
  if (scales) {
    const char* key = gamma_auto ? ".gamma" : ".robust.excitation_threshold";
    const real m_n = std::isnan(nominal_mass_kg) ? theta_hat0(0) : nominal_mass_kg;
    const real i_n = std::isnan(nominal_yaw_inertia_kg_m2) ? theta_hat0(1) : nominal_yaw_inertia_kg_m2;
    if (!(m_n > 0.0 && i_n > 0.0 && std::isfinite(m_n) && std::isfinite(i_n)))
      NHTRACK_THROW(InvalidInput(pf + key, "auto",
                                 "needs a scale for M and I: set " + pf +
                                     ".nominal_mass_kg and nominal_yaw_inertia_kg_m2, or theta_hat0's M and I > 0"));
    if (!(wheel_radius_m > 0.0 && half_track_m > 0.0 && std::isfinite(wheel_radius_m) && std::isfinite(half_track_m)))
      NHTRACK_THROW(InvalidInput(pf + key, "auto", "needs the geometry (robot.wheel_radius_m, half_track_m)"));
    const Vec4 s2 = full_torque_scales(*this, limit_n_m, m_n, i_n).sq;
    if (gamma_auto) {
      // Gamma_i = s_i^2 / (omega_a^2 m_i): M, c, d, b_v in the force row, I and b_w in the torque row
      const real w2 = std::isnan(om) ? kDefaultAdaptationFrequencyRadPerS * kDefaultAdaptationFrequencyRadPerS
                                     : om * om;
      const Vec4 m_i(m_n, i_n, m_n, model_friction ? i_n : m_n);
      q.gamma = Mat4::Identity();
      for (int i = 0; i < num_params(); ++i) q.gamma(i, i) = s2(i) / (w2 * m_i(i));
      q.gamma_auto = false;
    }
    if (excitation_threshold_auto) {
      q.robust.excitation_threshold = kGateFractionOfFullTorque * Vec2(std::sqrt(s2(0)), std::sqrt(s2(1)));
      q.excitation_threshold_auto = false;
    }
  }
  if (regressor_velocity_time_constant_auto) {
    if (!(rate_hz > 0.0))
      NHTRACK_THROW(InvalidInput(pf + ".robust.regressor_velocity_time_constant_s", "auto",
                                 "needs the sampled-data loop: set control.rate_hz (10 to 10000 Hz)"));
    q.robust.regressor_velocity_time_constant_s = std::max<real>(real(2) / rate_hz, real(0.02));
    q.regressor_velocity_time_constant_auto = false;
  }
  q.adaptation_frequency_rad_per_s = std::numeric_limits<real>::quiet_NaN();
}

}  // namespace nhtrack
