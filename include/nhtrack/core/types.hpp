// Small fixed-size value types shared by every layer.
#pragma once

#include <Eigen/Core>

namespace nhtrack {

using Vec2 = Eigen::Matrix<double, 2, 1>;
using Vec3 = Eigen::Matrix<double, 3, 1>;
using Vec4 = Eigen::Matrix<double, 4, 1>;
using Mat2 = Eigen::Matrix<double, 2, 2>;
using Mat3 = Eigen::Matrix<double, 3, 3>;
using Mat4 = Eigen::Matrix<double, 4, 4>;
using Mat23 = Eigen::Matrix<double, 2, 3>;
using Mat24 = Eigen::Matrix<double, 2, 4>;

// Planar pose q = (x [m], y [m], theta [rad]). theta is continuous (never wrapped).
struct Pose {
  double x = 0.0;
  double y = 0.0;
  double theta = 0.0;
};

// Robot velocities x2 = (v [m/s], w [rad/s]); w > 0 is counter-clockwise.
struct Velocity {
  double v = 0.0;
  double w = 0.0;
};

constexpr double kPi = 3.14159265358979323846;

// Wraps an angle to (-pi, pi]. For display only; the controllers use continuous angles.
double wrap_angle(double a);

// The fastest disturbance (and internal model, torque_controller.e) accepted [rad/s]: the
// integrator resolves every period, so a run's steps grow with omega x duration_s; at
// omega = 1e6 a 60 s circle took 17 s of CPU (docs/scenarios.md, limits).
constexpr double kMaxDisturbanceFrequency_rad_per_s = 1000.0;


}  // namespace nhtrack
