// nhtrack::Controller: the object a robot's loop calls once per control period, and the one
// the sampled-data simulator runs (both plants), so that there is one copy of the loop's
// control logic. Parameters (ControllerParams, immutable, validated once) are kept apart from
// the state (ControllerState), like MuJoCo's mjModel and mjData.
//
// One update at the measurement's time t_k [s], with the measured pose q_k, velocity x2_k:
//  1. Advance the estimates over the measured period h = t_k - t_{k-1} [s] (not the nominal
//     one, so that a loop that jitters stays exact), with the rates of sample k-1 held:
//       Theta_hat += h dTheta_hat/dt, then clamped into the projection box (if any);
//       tau_m_hat  = Phi(h) tau_m_hat + Psi(h) (dtau_m_hat/dt - E tau_m_hat)   (exact_hold)
//                  = tau_m_hat + h dtau_m_hat/dt                                (euler)
//     Phi = e^{E h}, Psi = int_0^h e^{E s} ds (docs/derivation.md section 14): with the error
//     held, (20) is linear in tau_m_hat, so the hold is exact for any h. The nominal
//     period's Phi and Psi (computed once) are used when h is within 1e-9 of it: a period
//     measured from sample times differs from the nominal one in its last bits, and the
//     matrix exponential is most of an update's cost (341 M of 435 M instructions on 60 s of
//     the circle at 1 kHz before issue 32).
//     The regressor velocity's low-pass (robust.regressor_velocity_time_constant_s = T > 0):
//       x2_f += a (x2_{k-1} - x2_f),  a = 1 - exp(-h / T),
//     exact for a first-order filter with its input held over the period; the nominal
//     period's a is used when h is within 1e-9 of it (the same value to the last bit). A
//     shorter last period (duration_s not a whole number of periods) gets its own a: the loop
//     before issue 30 used the nominal one there, which changes that last sample's command.
//  2. The velocity law (14) (or the scenario's other velocity controller) at (t_k, q_k) with
//     x2_f (or x2_k without the filter), giving x2* and dx2*/dt; the torque law (18) and the
//     rates (19), (20) at x2_k.
//  3. The wheel torques (22) of tau_bar, clamped to +-L (L = limit [N m]; saturated if
//     clamped), quantised to the actuator resolution (then clamped again); with
//     freeze_adaptation_when_saturated, the rates are zero for this sample.
//  With estimator.type composite or least_squares (control/estimator.hpp), step 1 also advances
//  the prediction error's filters to x2_k (exact for the torque held and the velocity linear
//  over the period; exp(-h / T_s) of the nominal period when h is within 1e-9 of it), and
//  least_squares takes its step on P and Theta_hat there (after the clamp, clamped again);
//  step 2 adds composite's prediction-error term to the rate of (19) after the freeze (it
//  uses the torque applied, valid when saturated), projected again; least_squares holds a
//  zero rate of Theta_hat. Step 3 keeps tau_bar + F tau_m_hat for the next period's filter.
// The first update (k = 0) skips step 1 and starts the filter at x2_0 (the prediction
// error's at x2_0, Y_0(x2_0) and a zero torque).
//
// update() allocates nothing, throws nothing and makes no virtual call (tests/test_no_alloc,
// test_controller). A measurement that is not finite, or whose time does not increase, is
// Status::kInvalidMeasurement: the command is zero torque and the state is left as it was.
// Without exceptions (-fno-exceptions -fno-rtti; NHTRACK_THROW in core/error.hpp) the
// parameter checks record the same message in an ErrorCapture; a controller whose checks
// failed is !valid() and commands zero torque (kInvalidMeasurement). The state's file form
// (format/parse_controller_state) is in builds with exceptions only.
#pragma once

#include <limits>
#include <memory>
#include <string>

#include "nhtrack/control/adaptive_torque.hpp"
#include "nhtrack/control/estimator.hpp"
#include "nhtrack/control/hold_map.hpp"
#include "nhtrack/control/velocity_controller.hpp"
#include "nhtrack/core/error.hpp"
#include "nhtrack/core/types.hpp"
#include "nhtrack/model/robot.hpp"

namespace nhtrack {

class Reference;
struct Scenario;

// How the internal-model state (20) is advanced over a period (control.estimator_update).
enum class EstimatorUpdate { kEuler, kExactHold };
const char* to_string(EstimatorUpdate u);  // euler, exact_hold

// What the controller reads at one sample (the sensing layer's estimate, or the truth).
struct ControllerMeasurement {
  double t_s = 0.0;  // sample time [s], strictly increasing from one update to the next
  Pose pose;         // measured or estimated pose
  Velocity velocity; // measured velocity
};

struct ControllerParams {
  VelocityController velocity;  // the velocity law (built against the scenario's reference)
  AdaptiveTorqueController torque;  // (18)-(20) with every option (with geometry set)
  RobotParams geometry;  // the controller's assumed wheel radius and half track (r, R) for (22)
  real wheel_torque_limit_n_m = std::numeric_limits<real>::infinity();  // L
  bool freeze_adaptation_when_saturated = true;
  real torque_resolution_n_m = 0.0;  // 0 = exact commands
  EstimatorUpdate estimator_update = EstimatorUpdate::kExactHold;
  real rate_hz = 100.0;  // nominal control rate (its period's filter constant is exact)
  real regressor_velocity_time_constant_s = 0.0;  // T, 0 = off
};

// The estimates and filter states: what a robot carries from one update to the next (and
// from one run to the next, with state() / set_state()).
struct ControllerState {
  Vec4 theta_hat = Vec4::Zero();  // (M [kg], I [kg m^2], friction...) entries beyond p are 0
  Vec4 tau_m_hat = Vec4::Zero();  // internal-model state, entries beyond q are 0
  Velocity x2_filtered;           // the regressor velocity's low-pass state
  // the last sample (for step 1 of the next update)
  bool started = false;
  double t_last_s = 0.0;  // double in every build (core/types.hpp)
  Velocity x2_last;
  Vec4 theta_hat_dot = Vec4::Zero();  // rates of the last sample, as held (zero when frozen)
  Vec4 tau_m_hat_dot = Vec4::Zero();
  WheelTorques last_command;
  // composite and least_squares (estimator.hpp): the filters of the prediction error and P
  // (P = P0 when it is all zero at construction or set_state)
  EstimatorState estimator;
};

struct ControllerOutput {
  WheelTorques wheels;         // the command [N m]: (22) after the limit and quantisation
  Vec2 tau_bar = Vec2::Zero(); // (force [N], yaw torque [N m]) of those wheel torques
  bool saturated = false;      // a wheel torque was clamped at L
  ReferenceSample ref;         // the reference at t_k
  SharedTrig trig;             // sines and cosines of (t_k, measured theta, theta_r)
  TrackingError believed_error;  // (9) of the measured pose
  VelocityCommand cmd;         // x2* and dx2*/dt
  TorqueOutput torque;         // (18) before the limit; the rates as held (zero when frozen)
  Vec4 theta_hat = Vec4::Zero();  // the estimates this sample used
  Vec4 tau_m_hat = Vec4::Zero();
  Identification identification;  // composite, least_squares: excitation, sd (estimator.hpp)
};

class Controller {
 public:
  // From parameters built elsewhere (validated by AdaptiveTorqueController's constructor and
  // here: InvalidInput naming the field). Without a reference, only the streamed update works.
  Controller(ControllerParams params, const ControllerState& initial);
  // The same with a reference for update(measurement, out): shared, or owned elsewhere (an
  // aliasing shared_ptr; it must then outlive the controller).
  Controller(ControllerParams params, const ControllerState& initial,
             std::shared_ptr<const Reference> reference);
  // From a scenario (validated; InvalidInput naming the field): its controllers, limits,
  // actuator resolution, control rate and initial estimates, and its reference for
  // update(measurement, out). plant_torque_limit_n_m: the plant's own limit (a MuJoCo model's
  // ctrlrange), combined with actuator_limits.wheel_torque_n_m as their minimum.
  explicit Controller(const Scenario& sc,
                      real plant_torque_limit_n_m = std::numeric_limits<real>::infinity());
  // The same with the scenario's reference already built (sc validated), shared or aliased.
  Controller(const Scenario& sc, std::shared_ptr<const Reference> reference,
             real plant_torque_limit_n_m);

  // One period with the scenario's reference sampled at m.t_s. kInvalidMeasurement (zero
  // torque) when the controller was built without a reference.
  Status update(const ControllerMeasurement& m, ControllerOutput& out);
  // One period with a reference sample streamed from elsewhere (at m.t_s).
  Status update(const ControllerMeasurement& m, const ReferenceSample& r, ControllerOutput& out);

  const ControllerParams& params() const { return p_; }
  // torque_controller.estimator with its defaults derived (estimator.hpp)
  const ResolvedEstimator& estimator() const { return est_; }
  const ControllerState& state() const { return s_; }
  // Sets the estimates and filters (e.g. where the last run ended). The next update is then a
  // first one (k = 0) unless s.started. InvalidInput if an entry is not finite or an entry
  // beyond p or q is not 0.
  // true when accepted (without exceptions: false, the state left as it was, the message in
  // the ErrorCapture alive).
  bool set_state(const ControllerState& s);
  // The estimates only, keeping the loop's timing: the start of a new run from old estimates.
  bool set_estimates(const Vec4& theta_hat, const Vec4& tau_m_hat);
  // false when a parameter check failed in a build without exceptions (ErrorCapture has the
  // message; update then commands zero torque); with exceptions the constructor throws
  bool valid() const { return valid_; }

 private:
  void construct(const ControllerState& initial);
  void start_gain();  // P = P0 when it is all zero (least squares)

  ControllerParams p_;
  ControllerState s_;
  bool valid_ = true;
  std::shared_ptr<const Reference> reference_;  // the scenario's (null when built from params)
  detail::HoldMap hold_;          // of the last period that was not the nominal one
  detail::HoldMap hold_nominal_;  // of the nominal period (exact_hold)
  real nominal_period_s_ = 0.01;
  real nominal_alpha_ = 1.0;
  ResolvedEstimator est_;        // torque_controller.estimator with its defaults derived
  Identification ident_;         // of the state's information (start_gain, update)
  real est_nominal_window_decay_ = 0.0;  // exp(-1 / (rate T_w))
  real est_nominal_decay_ = 0.0;  // exp(-h / T_s) of the nominal period
  real est_nominal_lag_decay_ = 0.0;  // exp(-h / T_a) of the nominal period (0 without a lag)
};

// The parameters of a scenario's controller (what Controller(sc) uses): its velocity law (built
// against its reference by the caller: velocity_controller.build(reference)), the torque law
// with the robot's geometry, the limits (with the plant's own, as their minimum), the actuator
// resolution, the estimator update, the control rate and the regressor filter. sc must be
// validated; control.rate_hz must be > 0.
ControllerParams controller_params(const Scenario& sc, VelocityController velocity,
                                   real plant_torque_limit_n_m = std::numeric_limits<real>::infinity());
// The scenario's initial estimates (torque_controller.theta_hat0, tau_m_hat0).
ControllerState initial_controller_state(const Scenario& sc);

#if NHTRACK_HAS_EXCEPTIONS
// The state's small file form: one `key: value` line per entry (a YAML mapping), with units in
// the keys; theta_hat and tau_m_hat as lists. parse_controller_state reads it back exactly
// (shortest round-trip numbers); InvalidInput "FILE:LINE:COL: FIELD: VALUE: rule" otherwise.
std::string format_controller_state(const ControllerState& s);
ControllerState parse_controller_state(const std::string& text, const std::string& file = "state");
#endif

}  // namespace nhtrack
