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
#include "nhtrack/controller.hpp"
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
  // the controller a robot runs (include/nhtrack/controller.hpp), with the loop's reference
  // (aliased: the loop owns it); it owns the estimates, the filters, limits and quantisation
  Controller ctl(controller_params(sc, loop.velocity_controller(), plant_limit),
                 initial_controller_state(sc),
                 std::shared_ptr<const Reference>(std::shared_ptr<const Reference>(), &ref));
  ControllerMeasurement cm;
  ControllerOutput out;
  // what the motors do: quantisation in the controller, lag and friction in the plant,
  // latency below
  CommandDelay delay(sc.control.latency_s, rate);
  // excited control samples of each parameter (composite, least_squares)
  Vec4 excited_samples = Vec4::Zero();
  long samples = 0;
  if (opt.record_trace)
    res.trace.reserve(static_cast<std::size_t>(sc.duration_s / std::max(dt_out, 1.0 / rate)) + 2);
  for (long k = 0; k <= n; ++k) {
    const double t = std::min(static_cast<double>(k) / rate, sc.duration_s);
    // sample
    const Pose q = plant.pose();
    const Velocity x2 = plant.velocity();
    if (truth) {
      cm = {t, q, x2};
    } else {
      if (k == 0) sensors.start(q, x2, plant.wheel_angles(), meas);
      else sensors.sample(t, q, x2, plant.wheel_angles(), meas);
      cm = {t, meas.pose, meas.x2};
    }
    const Status cs = ctl.update(cm, out);
    o.ref = out.ref;
    // with truth sensing the controller read the true pose: its trig and error are the truth's
    o.trig = truth ? out.trig : shared_trig(t, q, o.ref);
    o.error = truth ? out.believed_error : tracking_error(q, o.ref, o.trig);
    o.x2 = x2;
    o.cmd = out.cmd;
    o.torque = out.torque;
    o.torque.tau_bar = out.tau_bar;  // after the limit and quantisation
    o.wheels = out.wheels;
    o.saturated = out.saturated;
    o.tau_d = dist.tau_bar_d(t, o.trig.sin_t, o.trig.cos_t);
    const Vec4& theta_hat = out.theta_hat;
    const Vec4& tau_m_hat = out.tau_m_hat;
    const State st = {q.x,          q.y,          q.theta,      x2.v,
                      x2.w,         theta_hat(0), theta_hat(1), theta_hat(2),
                      theta_hat(3), tau_m_hat(0), tau_m_hat(1), tau_m_hat(2),
                      tau_m_hat(3)};
    if (const char* bad = non_finite(st, o)) {
      s.status = Status::kDiverged;
      s.message = std::string("non-finite ") + bad + " at t = " + format_number(t) + " s";
      break;
    }
    if (cs != Status::kOk) {
      s.status = Status::kDiverged;
      s.message = "non-finite measured pose or velocity at t = " + format_number(t) + " s";
      break;
    }
    acc.add_peak(o);
    acc.add_sample(t, o);
    ++samples;
    for (int i = 0; i < 4; ++i)
      if (out.identification.excited & (1u << i)) excited_samples(i) += 1.0;
    if (t >= next_grid - 1e-9 * dt_out || k == n) {
      acc.add_grid(t, o, st);
      if (!truth) acc.add_believed(t, out.believed_error);
      if (opt.record_trace) {
        res.trace.push_back(make_row(t, st, o));
        res.trace.back().believed = truth ? q : meas.pose;
        res.trace.back().theta_sd = out.identification.sd;
      }
      while (next_grid <= t + 1e-9 * dt_out) next_grid = static_cast<double>(++grid_i) * dt_out;
    }
    last = o;
    last_state = st;
    t_last = t;
    if (k == n) break;
    // hold the command for one period (the controller advances its estimates over it at the
    // next update, from the measured period)
    const double t1 = std::min(static_cast<double>(k + 1) / rate, sc.duration_s);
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
  if (out.identification.available) {
    const ResolvedEstimator& e = ctl.estimator();
    Summary::Identification& id = s.identification;
    id.available = true;
    id.window_s = e.identification_window_s;
    id.min_excitation = e.min_excitation;
    id.hold_unexcited = e.hold_unexcited;
    id.min_eigenvalue = out.identification.min_eigenvalue;
    id.sd = out.identification.sd;
    id.excited = out.identification.excited;
    id.excited_fraction = excited_samples / static_cast<double>(std::max(samples, 1L));
  }
  const IntegratorKind method = resolved_integrator(sc.integrator, false).kind;
  s.integrator.name = std::string(sc.plant.kind == PlantKind::kMujoco ? "mujoco" : to_string(method));
  if constexpr (std::is_same_v<Plant, IdealPlant>) {
    if (plant.mode() == IdealPlant::Mode::kCoulomb) {
      if (sc.actuator.friction_solver == ActuatorSpec::FrictionSolver::kTimeStepping)
        s.integrator.name = "coulomb_time_stepping";
      else if (plant.coulomb().fallback_segments() > 0)  // (the guard of coulomb_plant.hpp)
        s.integrator.name = "coulomb_events_" + s.integrator.name + "+coulomb_time_stepping";
      else
        s.integrator.name = "coulomb_events_" + s.integrator.name;
    }
    // control.plant_integrator auto: the held periods by Gauss-Legendre, any others by `method`
    if (plant.held_periods() > 0)
      s.integrator.name = plant.integrator_periods() > 0
                              ? "gauss_legendre4_held+" + s.integrator.name
                              : std::string("gauss_legendre4_held");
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
