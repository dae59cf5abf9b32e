// Kinematic (velocity) controllers: given the true pose and velocities and a reference sample,
// compute the virtual control x2* = (v*, w*) and its exact time derivative along the TRUE
// motion (pose moving with the true v, w; reference moving by (8); h(t) and v_r, w_r with
// their own rates). The derivative is obtained by forward-mode dual numbers, never by finite
// differences.
//
// Tracking error in the robot frame (9), with dx = x_r - x, dy = y_r - y:
//   x_e = cos(theta) dx + sin(theta) dy,  y_e = -sin(theta) dx + cos(theta) dy,
//   theta_e = theta_r - theta (continuous, never wrapped inside a controller).
// Error dynamics (10) (NOTES item 1):
//   dx_e/dt = w y_e - v + v_r cos(theta_e),  dy_e/dt = -w x_e + v_r sin(theta_e),
//   dtheta_e/dt = w_r - w.
//
// Paper's controller, eqs. (11)-(14) with the corrections of NOTES items 2-6:
//   x0 = theta_e, x1 = y_e, x2 = -x_e                    (rad, m, m; mixed units, as printed)
//   Lambda = x0^2 + x1^2 + x2^2, s = sqrt(Lambda), D = 1 + s,
//   h = 1 + gamma cos(t - t0), dh/dt = -gamma sin(t - t0),
//   xbar0 = x0 + eps h x1 / D,
//   alpha = 1 - eps h x2 / D - eps h x1 x0 / (D^2 s),
//   beta  = eps [ (dh/dt x1 + h w_r x2 + h v_r sin x0) / D
//                 - h x1 (x1 v_r sin x0 - k0 x2^2) / (D^2 s) ],
//   v* = -k0 x2 + v_r cos x0                                   (14a)
//   w* = w_r + beta / alpha + k1 xbar0                          (14b)
// The two quotients by s are O(s) and are defined as 0 at s = 0. Along the kinematic loop,
// dxbar0/dt = (w_r - w) alpha + beta, hence dxbar0/dt = -k1 alpha xbar0 under (14b).
// |x2|/D < 1 and |x0 x1|/(D^2 s) <= 1/8, so alpha >= 1 - eps (1 + gamma) 9/8 > 0 whenever
// eps (1 + gamma) < 8/9; the parameters are validated against this sufficient condition.
// Units of the gains: k0 [1/s], k1 [1/s]; eps, gamma dimensionless; t0 [s].
//
// Kanayama et al. (1990):
//   v* = v_r cos(theta_e) + k_x x_e,   w* = w_r + v_r (k_y y_e + k_theta sin(theta_e)),
//   k_x [1/s], k_y [1/m^2], k_theta [1/m], all > 0. It needs v_r != 0 to converge; it cannot
//   regulate to a fixed pose.
#pragma once

#include <variant>

#include "nhtrack/core/types.hpp"
#include "nhtrack/reference/reference.hpp"

namespace nhtrack {

// x2* and its exact time derivative along the true motion.
struct VelocityCommand {
  double v = 0.0, w = 0.0;          // v* [m/s], w* [rad/s]
  double v_dot = 0.0, w_dot = 0.0;  // dv*/dt [m/s^2], dw*/dt [rad/s^2]
};

struct TrackingError {
  double x_e = 0.0, y_e = 0.0, theta_e = 0.0;  // m, m, rad (continuous)
};

// (9).
TrackingError tracking_error(const Pose& q, const ReferenceSample& r);

struct PaperControllerParams {
  double k0_per_s = 4.0;
  double k1_per_s = 4.0;
  double epsilon = 1.0 / 3.0;
  double gamma = 0.5;
  double t0_s = 0.0;
  // Throws InvalidInput unless k0, k1 > 0, 0 < gamma < 1, eps > 0, eps (1 + gamma) < 8/9,
  // t0 finite.
  void validate(const char* prefix = "velocity_controller") const;
};

// Values inside (13)-(14) at one instant, for tests and diagnostics.
struct PaperInternals {
  double x0 = 0.0, x1 = 0.0, x2 = 0.0;
  double lambda = 0.0, h = 0.0, xbar0 = 0.0, alpha = 0.0, beta = 0.0;
};

class PaperVelocityController {
 public:
  explicit PaperVelocityController(const PaperControllerParams& p);
  const PaperControllerParams& params() const { return p_; }

  void compute(double t, const Pose& q, const Velocity& x2, const ReferenceSample& r,
               VelocityCommand& out) const;
  Velocity command(double t, const Pose& q, const ReferenceSample& r) const;
  PaperInternals internals(double t, const Pose& q, const ReferenceSample& r) const;

 private:
  PaperControllerParams p_;
};

struct KanayamaControllerParams {
  double kx_per_s = 10.0;
  double ky_per_m2 = 64.0;
  double ktheta_per_m = 16.0;
  void validate(const char* prefix = "velocity_controller") const;
};

class KanayamaVelocityController {
 public:
  explicit KanayamaVelocityController(const KanayamaControllerParams& p);
  const KanayamaControllerParams& params() const { return p_; }

  void compute(double t, const Pose& q, const Velocity& x2, const ReferenceSample& r,
               VelocityCommand& out) const;
  Velocity command(double t, const Pose& q, const ReferenceSample& r) const;

 private:
  KanayamaControllerParams p_;
};

// A velocity controller is a small value type; dispatch is by std::visit.
using VelocityController = std::variant<PaperVelocityController, KanayamaVelocityController>;

inline void compute(const VelocityController& c, double t, const Pose& q, const Velocity& x2,
                    const ReferenceSample& r, VelocityCommand& out) {
  std::visit([&](const auto& k) { k.compute(t, q, x2, r, out); }, c);
}
inline Velocity command(const VelocityController& c, double t, const Pose& q,
                        const ReferenceSample& r) {
  return std::visit([&](const auto& k) { return k.command(t, q, r); }, c);
}

}  // namespace nhtrack
