// Sampled-data loop: the controller runs at control.rate_hz with a zero-order hold, on the
// ideal model or on MuJoCo.
#include <array>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <type_traits>
#include <vector>

#include "../core/data_dir.hpp"
#include "nhtrack/core/error.hpp"
#include "nhtrack/sim/integrator.hpp"
#include "nhtrack/sim/simulator.hpp"
#include "hold_map.hpp"
#include "sampled_plants.hpp"
#include "summary_accumulator.hpp"


namespace nhtrack {

bool have_mujoco() {
#ifdef NHTRACK_HAVE_MUJOCO
  return true;
#else
  return false;
#endif
}

std::string resolve_model_path(const PlantSpec& p) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (p.model != "shipped") {
    if (!fs::is_regular_file(p.model, ec))
      throw InvalidInput("plant.model", p.model, "no such MJCF file");
    return p.model;
  }
  const std::string dir = detail::find_data_dir("NHTRACK_MODEL_DIR", "models", "diffdrive.xml");
  if (!dir.empty()) return (fs::path(dir) / "diffdrive.xml").string();
  throw InvalidInput("plant.model", "shipped",
                     "models/diffdrive.xml not found; set NHTRACK_MODEL_DIR to the project's models/ "
                     "folder");
}

namespace detail {
namespace {

template <class Plant>
SimResult run(const Scenario& sc, const SimOptions& opt, Plant& plant, double plant_limit) {
  const auto t_start = std::chrono::steady_clock::now();
  const ClosedLoop loop(sc);  // validated controllers and reference
  const Reference& ref = loop.reference();
  const AdaptiveTorqueController& torque = loop.torque_controller();
  const Disturbance dist{sc.disturbance};
  const double limit = std::min(sc.actuator_limits.wheel_torque_n_m, plant_limit);
  SummaryAccumulator acc(sc, torque.num_params(), ref);
  double tipped_at = std::numeric_limits<double>::quiet_NaN();
  SimResult res;
  Summary& s = res.summary;
  Vec4 theta_hat = sc.torque_controller.theta_hat0;
  Vec4 tau_m_hat = sc.torque_controller.tau_m_hat0;
  const double rate = sc.control.rate_hz;
  const long n = static_cast<long>(std::ceil(sc.duration_s * rate - 1e-9));
  const double dt_out = sc.output_dt_s;
  double next_grid = 0.0;
  long grid_i = 0;
  Observation o, last;
  State last_state{};
  double t_last = 0.0;
  // what the controller reads
  const bool truth = sc.sensing.is_truth();
  Sensors sensors(sc.sensing, sc.robot, 1.0 / rate);
  Measurement meas;
  SharedTrig trig_m;  // of the measured pose (sensing other than truth)
  // what the motors do: quantisation here, lag and friction in the plant, latency below
  const double resolution = sc.actuator.torque_resolution_n_m;
  CommandDelay delay(sc.control.latency_s, rate);
  const bool exact_hold = sc.control.estimator_update == EstimatorUpdate::kExactHold;
  HoldMap hold;
  // torque_controller.robust.regressor_velocity_time_constant_s: dx2*/dt along a low-pass of
  // the measured velocity (exact first-order filter over one period)
  const double reg_tau = sc.torque_controller.robust.regressor_velocity_time_constant_s;
  const bool reg_filter = reg_tau > 0.0;
  const double reg_alpha = reg_filter ? -std::expm1(-1.0 / (rate * reg_tau)) : 1.0;
  Velocity x2_reg{};
  if (opt.record_trace)
    res.trace.reserve(static_cast<std::size_t>(sc.duration_s / std::max(dt_out, 1.0 / rate)) + 2);
  for (long k = 0; k <= n; ++k) {
    const double t = std::min(static_cast<double>(k) / rate, sc.duration_s);
    // sample
    const Pose q = plant.pose();
    const Velocity x2 = plant.velocity();
    o.ref = ref.sample(t);
    o.trig = shared_trig(t, q, o.ref);
    o.error = tracking_error(q, o.ref, o.trig);
    o.x2 = x2;
    if (truth) {
      if (k == 0) x2_reg = x2;
      compute(loop.velocity_controller(), t, q, reg_filter ? x2_reg : x2, o.ref, o.trig, o.cmd);
      torque.compute(x2, o.cmd, theta_hat, tau_m_hat, o.torque);
    } else {
      if (k == 0) sensors.start(q, x2, plant.wheel_angles(), meas);
      else sensors.sample(t, q, x2, plant.wheel_angles(), meas);
      if (k == 0) x2_reg = meas.x2;
      trig_m = shared_trig(t, meas.pose, o.ref);
      compute(loop.velocity_controller(), t, meas.pose, reg_filter ? x2_reg : meas.x2, o.ref,
              trig_m, o.cmd);
      torque.compute(meas.x2, o.cmd, theta_hat, tau_m_hat, o.torque);
    }
    // the regressor's velocity: the low-pass state before this sample, then this sample enters
    if (reg_filter) {
      const Velocity& in = truth ? x2 : meas.x2;
      x2_reg.v += reg_alpha * (in.v - x2_reg.v);
      x2_reg.w += reg_alpha * (in.w - x2_reg.w);
    }
    o.saturated = saturate_wheels(sc.robot, limit, o.torque.tau_bar, o.wheels);
    if (resolution > 0.0) quantise_command(sc.robot, resolution, limit, o.wheels, o.torque.tau_bar);
    if (o.saturated && sc.actuator_limits.freeze_adaptation_when_saturated) {
      o.torque.theta_hat_dot.setZero();
      o.torque.tau_m_hat_dot.setZero();
    }
    o.tau_d = dist.tau_bar_d(t, o.trig.sin_t, o.trig.cos_t);
    const State st = {q.x,          q.y,          q.theta,      x2.v,
                      x2.w,         theta_hat(0), theta_hat(1), theta_hat(2),
                      theta_hat(3), tau_m_hat(0), tau_m_hat(1), tau_m_hat(2),
                      tau_m_hat(3)};
    if (const char* bad = non_finite(st, o)) {
      s.status = Status::kDiverged;
      s.message = std::string("non-finite ") + bad + " at t = " + format_number(t) + " s";
      break;
    }
    acc.add_peak(o);
    acc.add_sample(t, o);
    if (t >= next_grid - 1e-9 * dt_out || k == n) {
      acc.add_grid(t, o, st);
      if (!truth) acc.add_believed(t, tracking_error(meas.pose, o.ref, trig_m));
      if (opt.record_trace) {
        res.trace.push_back(make_row(t, st, o));
        res.trace.back().believed = truth ? q : meas.pose;
      }
      while (next_grid <= t + 1e-9 * dt_out) next_grid = static_cast<double>(++grid_i) * dt_out;
    }
    last = o;
    last_state = st;
    t_last = t;
    if (k == n) break;
    // hold tau_bar for one period; advance the estimates over it
    const double t1 = std::min(static_cast<double>(k + 1) / rate, sc.duration_s);
    const double h = t1 - t;
    theta_hat += h * o.torque.theta_hat_dot;  // exact for the rate held over the period
    torque.clamp_to_box(theta_hat);  // the projection box holds after the step too
    if (exact_hold) {
      if (hold.h != h) hold.set(sc.torque_controller.e, sc.torque_controller.q(), h);
      // forcing b = rate - E tau_m_hat (zero when adaptation is frozen: then tau_m_hat stays)
      const Vec4 b = o.torque.tau_m_hat_dot - sc.torque_controller.e * tau_m_hat;
      tau_m_hat = hold.phi * tau_m_hat + hold.psi * b;
    } else {
      tau_m_hat += h * o.torque.tau_m_hat_dot;  // forward Euler (the loop before exact_hold)
    }
    std::string err;
    const Status st1 = delay.advance(plant, t, t1, o.torque.tau_bar, o.wheels, err);
    if (st1 != Status::kOk) {
      s.status = st1;
      s.message = err;
      break;
    }
    if (std::isnan(tipped_at) && plant.max_tilt_rad() > sc.goal.max_tilt_rad) tipped_at = t1;
  }
  const auto t_stop = std::chrono::steady_clock::now();
  acc.finish(s, last_state, t_last, last);
  const IntegratorKind method = resolved_integrator(sc.integrator, false).kind;
  s.integrator.name = std::string(sc.plant.kind == PlantKind::kMujoco ? "mujoco" : to_string(method));
  if constexpr (std::is_same_v<Plant, IdealPlant>) {
    if (plant.mode() == IdealPlant::Mode::kCoulomb) s.integrator.name = "coulomb_time_stepping";
  }
  if (s.integrator.name == "coulomb_time_stepping") {
    s.integrator.step_s = sc.actuator.friction_step_s;
  } else if (sc.plant.kind == PlantKind::kIdeal) {
    if (is_adaptive(method)) {
      s.integrator.rtol = sc.integrator.rtol;
      s.integrator.atol = sc.integrator.atol;
    } else {
      s.integrator.step_s = sc.integrator.step_s;
    }
  }
  s.integrator.steps = plant.steps();
  s.integrator.rhs_evals = plant.rhs_evals();
  s.wall_time_s = std::chrono::duration<double>(t_stop - t_start).count();
  s.control_rate_hz = rate;
  s.plant = plant.info();
  s.plant.torque_limit_n_m = limit;
  s.plant.tipped_at_s = tipped_at;
  return res;
}

}  // namespace

SimResult simulate_sampled(const Scenario& sc, const SimOptions& opt) {
  sc.validate();
  if (sc.plant.kind == PlantKind::kMujoco) {
#ifdef NHTRACK_HAVE_MUJOCO
    MujocoAdapter plant(sc);
    return run(sc, opt, plant, plant.torque_limit());
#else
    throw InvalidInput("plant.type", "mujoco", "this build of nhtrack has no MuJoCo support "
                                               "(configure with -DNHTRACK_WITH_MUJOCO=ON)");
#endif
  }
  IdealPlant plant(sc);
  return run(sc, opt, plant, std::numeric_limits<double>::infinity());
}

}  // namespace detail
}  // namespace nhtrack
