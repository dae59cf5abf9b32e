// Small fixed-size value types shared by every layer.
#pragma once

#include <Eigen/Core>

namespace nhtrack {

// The controller's scalar. double everywhere, except in the single-precision build of the
// controller alone (NHTRACK_FLOAT: the CMake target nhtrack_controller_float and the
// microcontroller firmware, docs/deploy.md), where it is float and floating constants are
// float too (-fsingle-precision-constant). Times stay double in every build (a float's 24
// bits resolve only 0.24 ms at t = 1 h): ControllerMeasurement::t_s, and the measured period
// is their difference in double.
#if defined(NHTRACK_FLOAT)
using real = float;
#else
using real = double;
#endif
using MatX = Eigen::Matrix<real, Eigen::Dynamic, Eigen::Dynamic>;
using VecX = Eigen::Matrix<real, Eigen::Dynamic, 1>;

using Vec2 = Eigen::Matrix<real, 2, 1>;
using Vec3 = Eigen::Matrix<real, 3, 1>;
using Vec4 = Eigen::Matrix<real, 4, 1>;
using Mat2 = Eigen::Matrix<real, 2, 2>;
using Mat3 = Eigen::Matrix<real, 3, 3>;
using Mat4 = Eigen::Matrix<real, 4, 4>;
using Mat23 = Eigen::Matrix<real, 2, 3>;
using Mat24 = Eigen::Matrix<real, 2, 4>;

// Planar pose q = (x [m], y [m], theta [rad]). theta is continuous (never wrapped).
struct Pose {
  real x = 0.0;
  real y = 0.0;
  real theta = 0.0;
};

// Robot velocities x2 = (v [m/s], w [rad/s]); w > 0 is counter-clockwise.
struct Velocity {
  real v = 0.0;
  real w = 0.0;
};

constexpr real kPi = 3.14159265358979323846;

// Wraps an angle to (-pi, pi]. For display only; the controllers use continuous angles.
real wrap_angle(real a);

// The fastest disturbance (and internal model, torque_controller.e) accepted [rad/s]: the
// integrator resolves every period, so a run's steps grow with omega x duration_s; at
// omega = 1e6 a 60 s circle took 17 s of CPU (docs/scenarios.md, limits).
constexpr double kMaxDisturbanceFrequency_rad_per_s = 1000.0;


}  // namespace nhtrack
