// nhtrack::Controller from a scenario, and its update with the scenario's reference
// (include/nhtrack/controller.hpp): the full library's side of the controller.
#include <algorithm>
#include <memory>

#include "nhtrack/controller.hpp"
#include "nhtrack/sim/scenario.hpp"

namespace nhtrack {

ControllerParams controller_params(const Scenario& sc, VelocityController velocity,
                                   double plant_torque_limit_n_m) {
  if (!(sc.control.rate_hz > 0.0))
    throw InvalidInput("control.rate_hz", format_number(sc.control.rate_hz),
                       "a Controller runs a sampled-data loop: set control.rate_hz (10 to 10000 Hz)");
  RobotParams geometry;  // the controller's assumed geometry; never the plant's mass or inertia
  geometry.wheel_radius_m = sc.robot.wheel_radius_m;
  geometry.half_track_m = sc.robot.half_track_m;
  const double limit = std::min(sc.actuator_limits.wheel_torque_n_m, plant_torque_limit_n_m);
  AdaptiveTorqueParams torque = sc.effective_torque_controller(limit);
  const double regressor_t = torque.robust.regressor_velocity_time_constant_s;
  return ControllerParams{std::move(velocity),
                          AdaptiveTorqueController(std::move(torque)),
                          geometry,
                          limit,
                          sc.actuator_limits.freeze_adaptation_when_saturated,
                          sc.actuator.torque_resolution_n_m,
                          sc.control.estimator_update,
                          sc.control.rate_hz,
                          regressor_t};
}

ControllerState initial_controller_state(const Scenario& sc) {
  ControllerState s;
  s.theta_hat = sc.torque_controller.theta_hat0;
  s.tau_m_hat = sc.torque_controller.tau_m_hat0;
  return s;
}

namespace {

std::shared_ptr<const Reference> validated_reference(const Scenario& sc) {
  sc.validate();
  return std::make_shared<const Reference>(sc.build_reference());
}

}  // namespace

Controller::Controller(const Scenario& sc, double plant_torque_limit_n_m)
    : Controller(sc, validated_reference(sc), plant_torque_limit_n_m) {}

Controller::Controller(const Scenario& sc, std::shared_ptr<const Reference> reference,
                       double plant_torque_limit_n_m)
    : Controller(controller_params(sc, sc.velocity_controller.build(*reference), plant_torque_limit_n_m),
                 initial_controller_state(sc), reference) {}

Status Controller::update(const ControllerMeasurement& m, ControllerOutput& out) {
  if (!reference_) {
    out.wheels = WheelTorques{};
    out.tau_bar.setZero();
    out.saturated = false;
    return Status::kInvalidMeasurement;
  }
  return update(m, reference_->sample(m.t_s), out);
}

}  // namespace nhtrack
