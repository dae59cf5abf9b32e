#include "nhtrack/sensing/actuator.hpp"

#include <Eigen/LU>
#include <cmath>
#include <limits>

#include "nhtrack/core/error.hpp"

namespace nhtrack {

void ActuatorSpec::validate() const {
  const std::pair<const char*, double> v[] = {
      {"actuator.time_constant_s", time_constant_s},
      {"actuator.coulomb_friction_n_m", coulomb_friction_n_m},
      {"actuator.viscous_friction_n_m_s", viscous_friction_n_m_s},
      {"actuator.torque_resolution_n_m", torque_resolution_n_m}};
  for (const auto& [f, x] : v)
    if (!(std::isfinite(x) && x >= 0.0)) throw InvalidInput(f, format_number(x), "must be finite and >= 0");
  if (time_constant_s > 1.0)
    throw InvalidInput("actuator.time_constant_s", format_number(time_constant_s),
                       "must be at most 1 s");
  if (!(std::isfinite(friction_step_s) && friction_step_s > 0.0 && friction_step_s <= 0.01))
    throw InvalidInput("actuator.friction_step_s", format_number(friction_step_s),
                       "must be > 0 and at most 0.01 s");
}

const char* to_string(ActuatorSpec::FrictionSolver s) {
  return s == ActuatorSpec::FrictionSolver::kEvents ? "events" : "time_stepping";
}

LagStep lag_step(double applied, double command, double time_constant_s, double h) {
  if (!(time_constant_s > 0.0)) return {command, command};
  const double x = h / time_constant_s;
  const double decay = std::exp(-x);
  const double mean_factor = x > 1e-8 ? -std::expm1(-x) / x : 1.0 - 0.5 * x;
  return {command + (applied - command) * decay, command + (applied - command) * mean_factor};
}

Vec2 coulomb_impulse(const Mat2& b, const Vec2& omega_free, double limit) {
  if (!(limit > 0.0)) return Vec2::Zero();
  // each wheel: 0 stick (omega+ = 0), 1 at -limit, 2 at +limit
  const double tol = 1e-12 * (1.0 + omega_free.cwiseAbs().maxCoeff());
  Vec2 best = Vec2::Zero();
  double best_cost = std::numeric_limits<double>::infinity();
  for (int sr = 0; sr < 3; ++sr) {
    for (int sl = 0; sl < 3; ++sl) {
      const int s[2] = {sr, sl};
      Vec2 p = Vec2::Zero();
      for (int i = 0; i < 2; ++i)
        if (s[i] != 0) p(i) = s[i] == 1 ? -limit : limit;
      // solve the sticking wheels for omega+ = 0
      if (sr == 0 && sl == 0) {
        p = -(b.inverse() * omega_free);
      } else if (sr == 0) {
        p(0) = -(omega_free(0) + b(0, 1) * p(1)) / b(0, 0);
      } else if (sl == 0) {
        p(1) = -(omega_free(1) + b(1, 0) * p(0)) / b(1, 1);
      }
      const Vec2 om = omega_free + b * p;
      bool ok = true;
      for (int i = 0; i < 2; ++i) {
        if (s[i] == 0) ok = ok && std::abs(p(i)) <= limit * (1.0 + 1e-12);
        else if (s[i] == 1) ok = ok && om(i) >= -tol;  // p = -limit opposes omega+ >= 0
        else ok = ok && om(i) <= tol;
      }
      if (!ok) continue;
      const double cost = 0.5 * p.dot(b * p) + p.dot(omega_free);
      if (cost < best_cost) {
        best_cost = cost;
        best = p;
      }
    }
  }
  return best;
}

}  // namespace nhtrack
