// SampledPlant: the sampled-data loop's plant side (sampled_plants.hpp, Sensors) for a loop
// written elsewhere; and the run directory of such a loop (include/nhtrack/sim/plant.hpp).
#include "nhtrack/sim/plant.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "nhtrack/core/error.hpp"
#include "nhtrack/io/output.hpp"
#include "sampled_plants.hpp"
#include "summary_accumulator.hpp"

namespace nhtrack {

struct SampledPlant::Impl {
  explicit Impl(const Scenario& s)
      : sc(s),
        sensors(sc.sensing, sc.robot, 1.0 / sc.control.rate_hz),
        delay(sc.control.latency_s, sc.control.rate_hz) {}
  Scenario sc;  // owned: the plants keep a reference to it
  Sensors sensors;
  detail::CommandDelay delay;
  std::optional<detail::IdealPlant> ideal;
#ifdef NHTRACK_HAVE_MUJOCO
  std::optional<detail::MujocoAdapter> mujoco;
#endif
  // f(plant) on whichever plant this is
  template <class F>
  decltype(auto) visit(F&& f) {
#ifdef NHTRACK_HAVE_MUJOCO
    if (mujoco) return f(*mujoco);
#endif
    return f(*ideal);
  }
  template <class F>
  decltype(auto) visit(F&& f) const {
#ifdef NHTRACK_HAVE_MUJOCO
    if (mujoco) return f(*mujoco);
#endif
    return f(*ideal);
  }
};

SampledPlant::SampledPlant(const Scenario& sc) {
  if (!(sc.control.rate_hz > 0.0))
    throw InvalidInput("control.rate_hz", format_number(sc.control.rate_hz),
                       "a Plant runs the sampled-data loop: set control.rate_hz (10 to 10000 Hz)");
  sc.validate();
  impl_ = std::make_unique<Impl>(sc);
  double plant_limit = std::numeric_limits<double>::infinity();
  if (sc.plant.kind == PlantKind::kMujoco) {
#ifdef NHTRACK_HAVE_MUJOCO
    impl_->mujoco.emplace(impl_->sc);
    plant_limit = impl_->mujoco->torque_limit();
#else
    throw InvalidInput("plant.type", "mujoco", "this build of nhtrack has no MuJoCo support "
                                               "(configure with -DNHTRACK_WITH_MUJOCO=ON)");
#endif
  } else {
    impl_->ideal.emplace(impl_->sc);
  }
  limit_ = std::min(sc.actuator_limits.wheel_torque_n_m, plant_limit);
  period_ = 1.0 / sc.control.rate_hz;
  n_ = static_cast<long>(std::ceil(sc.duration_s * sc.control.rate_hz - 1e-9));
  // the first sample, as the loop's k = 0
  const Pose q = true_pose();
  const Velocity x2 = true_velocity();
  if (sc.sensing.is_truth()) meas_ = {q, x2};
  else impl_->sensors.start(q, x2, true_wheel_angles(), meas_);
}

SampledPlant::~SampledPlant() = default;

Status SampledPlant::step(const WheelTorques& u, std::string& err) {
  const Scenario& sc = impl_->sc;
  if (k_ >= n_)
    throw InvalidInput("step", format_number(t_),
                       "the run has ended at duration_s = " + format_number(sc.duration_s) +
                           " s (load the scenario with a longer duration_s)");
  if (!std::isfinite(u.right_n_m))
    throw InvalidInput("wheels.right_n_m", format_number(u.right_n_m), "must be finite");
  if (!std::isfinite(u.left_n_m))
    throw InvalidInput("wheels.left_n_m", format_number(u.left_n_m), "must be finite");
  // the motors: clamp to the limit (what saturate_wheels does to a command beyond it), quantise
  cmd_ = {std::clamp(u.right_n_m, -limit_, limit_), std::clamp(u.left_n_m, -limit_, limit_)};
  Vec2 tau_bar = generalized_from_wheel_torques(sc.robot, cmd_);
  const double resolution = sc.actuator.torque_resolution_n_m;
  if (resolution > 0.0) quantise_command(sc.robot, resolution, limit_, cmd_, tau_bar);
  // one period, as the loop's k -> k + 1
  const double t1 = std::min(static_cast<double>(k_ + 1) / sc.control.rate_hz, sc.duration_s);
  const Status st =
      impl_->visit([&](auto& p) { return impl_->delay.advance(p, t_, t1, tau_bar, cmd_, err); });
  if (st != Status::kOk) return st;
  ++k_;
  t_ = t1;
  const Pose q = true_pose();
  const Velocity x2 = true_velocity();
  if (sc.sensing.is_truth()) meas_ = {q, x2};
  else impl_->sensors.sample(t_, q, x2, true_wheel_angles(), meas_);
  return Status::kOk;
}

Pose SampledPlant::true_pose() const {
  return impl_->visit([](const auto& p) { return p.pose(); });
}
Velocity SampledPlant::true_velocity() const {
  return impl_->visit([](const auto& p) { return p.velocity(); });
}
WheelAngles SampledPlant::true_wheel_angles() const {
  return impl_->visit([](const auto& p) { return p.wheel_angles(); });
}
bool SampledPlant::has_wheel_angles() const {
  return !impl_->ideal || impl_->ideal->mode() != detail::IdealPlant::Mode::kExact;
}
WheelAngles SampledPlant::encoder_angles() const {
  const WheelAngles a = true_wheel_angles();
  const long cpr = impl_->sc.sensing.encoders.counts_per_rev;
  return {Sensors::quantise(a.right_rad, cpr), Sensors::quantise(a.left_rad, cpr)};
}
std::int64_t SampledPlant::encoder_count_right() const {
  return Sensors::count(true_wheel_angles().right_rad, impl_->sc.sensing.encoders.counts_per_rev);
}
std::int64_t SampledPlant::encoder_count_left() const {
  return Sensors::count(true_wheel_angles().left_rad, impl_->sc.sensing.encoders.counts_per_rev);
}
const Sensors& SampledPlant::sensors() const { return impl_->sensors; }
double SampledPlant::max_tilt_rad() const {
  return impl_->visit([](const auto& p) { return p.max_tilt_rad(); });
}
PlantInfo SampledPlant::info() const {
  PlantInfo p = impl_->visit([](const auto& x) { return x.info(); });
  p.torque_limit_n_m = limit_;
  p.wheel_radius_m = impl_->sc.robot.wheel_radius_m;
  p.half_track_m = impl_->sc.robot.half_track_m;
  return p;
}
const Scenario& SampledPlant::scenario() const { return impl_->sc; }

Summary summarize_own_loop(const Scenario& sc, const Trace& rows, int num_params, bool believed,
                           const PlantInfo& plant, double rate_hz) {
  const Reference ref = sc.build_reference();
  SummaryAccumulator acc(sc, num_params, ref);
  Summary s;
  Observation o, last;
  State last_state{};
  double t_last = 0.0;
  // each row is a control sample and an output-grid point of the loop
  for (const TraceRow& r : rows) {
    o.ref = r.ref;
    o.error = r.error;
    o.x2 = r.x2;
    o.cmd = r.cmd;
    o.torque.tau_bar = r.tau_bar;
    o.wheels = r.wheels;
    o.tau_d = r.tau_d;
    o.saturated = r.saturated;
    const State st = {r.pose.x,       r.pose.y,       r.pose.theta,   r.x2.v,
                      r.x2.w,         r.theta_hat(0), r.theta_hat(1), r.theta_hat(2),
                      r.theta_hat(3), r.tau_m_hat(0), r.tau_m_hat(1), r.tau_m_hat(2),
                      r.tau_m_hat(3)};
    if (const char* bad = non_finite(st, o)) {
      s.status = Status::kDiverged;
      s.message = std::string("non-finite ") + bad + " at t = " + format_number(r.t) + " s";
      break;
    }
    acc.add_sample(r.t, o);
    acc.add_grid(r.t, o, st);
    if (believed) acc.add_believed(r.t, tracking_error(r.believed, r.ref));
    last = o;
    last_state = st;
    t_last = r.t;
  }
  acc.finish(s, last_state, t_last, last);
  s.integrator.name = "own_loop";
  s.control_rate_hz = rate_hz;
  s.plant = plant;
  judge_outcome(sc, s);
  return s;
}

void write_run_dir(const std::string& dir, const Summary& s, const Trace& rows, bool believed) {
  AtomicFileSet files(dir);
  files.write("summary.json", summary_json(s));
  files.write("trace.csv",
              trace_csv(rows, s.num_params, believed, false, s.internal_model_size));
  // what an earlier `nhtrack run` left there would describe another run
  for (const char* stale :
       {"replay.html", "figure.png", "figure.svg", "trace_ideal.csv", "summary_ideal.json"})
    files.remove_on_commit(stale);
  files.commit();
}

}  // namespace nhtrack
