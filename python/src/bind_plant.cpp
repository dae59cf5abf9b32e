// nhtrack.Plant (the library's SampledPlant: plant, actuators and sensors of the sampled-data
// loop, include/nhtrack/sim/plant.hpp) and write_run (a run directory of one's own loop).
#include <cmath>
#include <mutex>
#include <set>

#include "bindings.hpp"
#include "casters.hpp"
#include "nhtrack/core/error.hpp"
#include "nhtrack/disturbance/disturbance.hpp"
#include "nhtrack/reference/reference.hpp"
#include "nhtrack/sim/plant.hpp"

namespace nhtrack::python {
namespace {

using namespace pybind11::literals;

// A SampledPlant with a lock: step() releases the GIL, so that plants in several Python threads
// run in parallel; the lock serialises calls on one plant from several threads.
struct PyPlant {
  explicit PyPlant(const Scenario& sc) : plant(sc) {}
  SampledPlant plant;
  std::mutex mu;
};

// collections.namedtuple classes, made once (module nhtrack) and kept alive for good (a static
// py::object would be released after the interpreter is gone)
struct ReadingTypes {
  PyObject* measurement = nullptr;
  PyObject* truth = nullptr;
};
ReadingTypes& reading_types() {
  static ReadingTypes t;
  return t;
}
py::object make(PyObject* cls) { return py::reinterpret_borrow<py::object>(cls); }

py::object pair_or_none(bool have, double a, double b) {
  return have ? py::object(py::make_tuple(a, b)) : py::object(py::none());
}

py::object measurement(const SampledPlant& p) {
  const Measurement& m = p.measurement();
  const long cpr = p.scenario().sensing.encoders.counts_per_rev;
  const bool enc = p.scenario().sensing.uses_encoders() && p.has_wheel_angles();
  py::object angles = py::none(), counts = py::none();
  if (enc) {
    const WheelAngles a = p.encoder_angles();
    angles = py::make_tuple(a.right_rad, a.left_rad);
    if (cpr > 0) {
      const double q = 2.0 * kPi / static_cast<double>(cpr);
      counts = py::make_tuple(std::lround(a.right_rad / q), std::lround(a.left_rad / q));
    }
  }
  return make(reading_types().measurement)(p.time_s(), m.pose, m.x2, angles, counts);
}

py::object truth(const SampledPlant& p) {
  const WheelAngles a = p.true_wheel_angles();
  return make(reading_types().truth)(p.time_s(), p.true_pose(), p.true_velocity(),
                               pair_or_none(p.has_wheel_angles(), a.right_rad, a.left_rad));
}

py::dict info_dict(const PlantInfo& i) {
  return py::dict("type"_a = i.type, "model"_a = i.model,
                  "effective_mass_kg"_a = i.effective_mass_kg,
                  "effective_yaw_inertia_kg_m2"_a = i.effective_yaw_inertia_kg_m2,
                  "total_mass_kg"_a = i.total_mass_kg, "torque_limit_n_m"_a = i.torque_limit_n_m,
                  "timestep_s"_a = i.timestep_s, "wheel_radius_m"_a = i.wheel_radius_m,
                  "half_track_m"_a = i.half_track_m);
}

// ---- write_run: trace columns -> TraceRow ----

using Column = py::array_t<double, py::array::c_style | py::array::forcecast>;

// A 1-D float64 column of the trace dict, or an empty array when absent.
Column column(const py::dict& cols, const std::string& name, py::ssize_t n,
                           bool required) {
  if (!cols.contains(name)) {
    if (required)
      throw InvalidInput("trace." + name, "(missing)", "a run directory's trace needs this column");
    return Column(0);
  }
  const py::object obj = cols[py::str(name)];
  const Column a = Column::ensure(obj);
  if (!a || a.ndim() != 1)
    throw InvalidInput("trace." + name, py::str(obj).cast<std::string>().substr(0, 60),
                       "must be a 1-D array of numbers");
  if (n >= 0 && a.shape(0) != n)
    throw InvalidInput("trace." + name, std::to_string(a.shape(0)) + " rows",
                       "must have as many rows as t_s (" + std::to_string(n) + ")");
  return a;
}

void write_run(const std::string& dir, const Scenario& sc, const py::dict& cols,
               const PyPlant* plant) {
  sc.validate();
  const int np = sc.torque_controller.num_params();
  std::vector<std::string> names = {"t_s", "x_m", "y_m", "theta_rad", "v_m_per_s", "w_rad_per_s",
                                    "tau_right_n_m", "tau_left_n_m"};
  const std::size_t n_required = names.size();
  for (const char* s : {"x_r_m", "y_r_m", "theta_r_rad", "v_r_m_per_s", "w_r_rad_per_s", "x_e_m",
                        "y_e_m", "theta_e_rad", "v_star_m_per_s", "w_star_rad_per_s",
                        "tau_bar_1_n", "tau_bar_2_n_m", "M_hat_kg", "I_hat_kg_m2"})
    names.emplace_back(s);
  if (np == 4) {
    names.emplace_back("b_v_hat_n_s_per_m");
    names.emplace_back("b_w_hat_n_m_s");
  }
  const int q = sc.torque_controller.q();
  for (const char* s : {"tau_m_hat_0", "tau_m_hat_1", "tau_m_hat_2"}) names.emplace_back(s);
  if (q > 3) names.emplace_back("tau_m_hat_3");
  for (const char* s : {"tau_d_1_n", "tau_d_2_n_m",
                        "saturated", "x_believed_m", "y_believed_m", "theta_believed_rad"})
    names.emplace_back(s);
  // a misspelt column would be silently replaced by its default
  const std::set<std::string> known(names.begin(), names.end());
  for (const auto& kv : cols) {
    const std::string k = py::str(kv.first).cast<std::string>();
    if (!known.count(k))
      throw InvalidInput("trace." + k, "(column)",
                         "is not a trace.csv column of this scenario (nhtrack.trace_columns(" +
                             std::to_string(np) + "), or x_believed_m, y_believed_m, "
                             "theta_believed_rad)");
  }
  const auto t = column(cols, "t_s", -1, true);
  const py::ssize_t n = t.shape(0);
  if (n == 0) throw InvalidInput("trace.t_s", "(0 rows)", "must have at least one row");
  std::vector<Column> c;
  for (std::size_t i = 0; i < names.size(); ++i) c.push_back(column(cols, names[i], n, i < n_required));
  auto col = [&](const char* name) -> const Column& {
    for (std::size_t i = 0; i < names.size(); ++i)
      if (names[i] == name) return c[i];
    throw std::logic_error(name);
  };
  const int believed_cols = (col("x_believed_m").size() > 0) + (col("y_believed_m").size() > 0) +
                            (col("theta_believed_rad").size() > 0);
  if (believed_cols != 0 && believed_cols != 3)
    throw InvalidInput("trace.x_believed_m", "(some of three)",
                       "give all of x_believed_m, y_believed_m, theta_believed_rad, or none");
  const bool believed = believed_cols == 3;
  // value of column `name` at row i, or `dflt` when the column is absent
  auto at = [&](const char* name, py::ssize_t i, double dflt) {
    const auto& a = col(name);
    return a.size() > 0 ? a.data()[i] : dflt;
  };
  const Reference ref = sc.build_reference();
  const Disturbance dist{sc.disturbance};
  Trace rows;
  rows.reserve(static_cast<std::size_t>(n));
  for (py::ssize_t i = 0; i < n; ++i) {
    TraceRow r;
    r.t = t.data()[i];
    if (!std::isfinite(r.t) || (i > 0 && !(r.t > rows.back().t)))
      throw InvalidInput("trace.t_s", format_number(r.t),
                         "must be finite and increase from row to row (row " +
                             std::to_string(i + 1) + ")");
    r.pose = {at("x_m", i, 0), at("y_m", i, 0), at("theta_rad", i, 0)};
    r.x2 = {at("v_m_per_s", i, 0), at("w_rad_per_s", i, 0)};
    r.wheels = {at("tau_right_n_m", i, 0), at("tau_left_n_m", i, 0)};
    // the reference, error, tau_bar and disturbance from the scenario unless given
    const ReferenceSample rs = ref.sample(r.t);
    r.ref = {at("x_r_m", i, rs.x), at("y_r_m", i, rs.y), at("theta_r_rad", i, rs.theta),
             at("v_r_m_per_s", i, rs.v), at("w_r_rad_per_s", i, rs.w), rs.v_dot, rs.w_dot};
    const TrackingError e = tracking_error(r.pose, r.ref);
    r.error = {at("x_e_m", i, e.x_e), at("y_e_m", i, e.y_e), at("theta_e_rad", i, e.theta_e)};
    r.cmd = {at("v_star_m_per_s", i, 0), at("w_star_rad_per_s", i, 0), 0.0, 0.0};
    const Vec2 tb = generalized_from_wheel_torques(sc.robot, r.wheels);
    r.tau_bar = {at("tau_bar_1_n", i, tb(0)), at("tau_bar_2_n_m", i, tb(1))};
    r.theta_hat = Vec4(at("M_hat_kg", i, 0), at("I_hat_kg_m2", i, 0),
                       np == 4 ? at("b_v_hat_n_s_per_m", i, 0) : 0.0,
                       np == 4 ? at("b_w_hat_n_m_s", i, 0) : 0.0);
    r.tau_m_hat = Vec4(at("tau_m_hat_0", i, 0), at("tau_m_hat_1", i, 0), at("tau_m_hat_2", i, 0),
                       q > 3 ? at("tau_m_hat_3", i, 0) : 0.0);
    const Vec2 td = dist.tau_bar_d(r.t);
    r.tau_d = {at("tau_d_1_n", i, td(0)), at("tau_d_2_n_m", i, td(1))};
    r.saturated = at("saturated", i, 0.0) != 0.0;
    r.believed = believed ? Pose{at("x_believed_m", i, 0), at("y_believed_m", i, 0),
                                 at("theta_believed_rad", i, 0)}
                          : r.pose;
    rows.push_back(r);
  }
  PlantInfo info;
  if (plant) {
    info = plant->plant.info();
  } else {
    info.type = sc.plant.kind == PlantKind::kMujoco ? "mujoco" : "ideal";
    info.effective_mass_kg = info.total_mass_kg = sc.robot.mass_kg;
    info.effective_yaw_inertia_kg_m2 = sc.robot.yaw_inertia_kg_m2;
    info.torque_limit_n_m = sc.actuator_limits.wheel_torque_n_m;
    info.wheel_radius_m = sc.robot.wheel_radius_m;
    info.half_track_m = sc.robot.half_track_m;
  }
  py::gil_scoped_release release;
  const Summary s = summarize_own_loop(sc, rows, np, believed, info, sc.control.rate_hz);
  write_run_dir(dir, s, rows, believed);
}

}  // namespace

void bind_plant(py::module_& m) {
  py::object nt = py::module_::import("collections").attr("namedtuple");
  py::object meas_cls = nt("Measurement", py::make_tuple("t_s", "pose", "velocity",
                                                         "encoder_angles_rad", "encoder_counts"),
                           "module"_a = "nhtrack");
  meas_cls.attr("__doc__") =
      "What the controller reads at a sample: t_s [s]; pose (Pose: the measured x, y [m], theta "
      "[rad]) and velocity (Velocity: measured v [m/s], w [rad/s]) as the scenario's sensing "
      "gives them; encoder_angles_rad (right, left) [rad], quantised, and encoder_counts "
      "(right, left) (counts_per_rev > 0), or None when the sensing reads no encoders.";
  py::object truth_cls =
      nt("PlantTruth", py::make_tuple("t_s", "pose", "velocity", "wheel_angles_rad"),
         "module"_a = "nhtrack");
  truth_cls.attr("__doc__") =
      "The plant's true state at a sample (for judging, never for control): t_s [s], pose, "
      "velocity, wheel_angles_rad (right, left) [rad] of the hinges (None on the ideal plant "
      "when nothing integrates them).";
  m.attr("Measurement") = meas_cls;
  m.attr("PlantTruth") = truth_cls;
  reading_types().measurement = meas_cls.release().ptr();
  reading_types().truth = truth_cls.release().ptr();

  py::class_<PyPlant>(
      m, "Plant",
      "The plant of the sampled-data loop (ideal model or MuJoCo) with the scenario's actuators "
      "(quantisation, control.latency_s, motor lag, friction) and sensing, stepped one control "
      "period at a time with wheel torques by a controller of one's own. The same code as "
      "simulate()'s loop. Plant(scenario) copies the scenario; control.rate_hz must be > 0.")
      .def(py::init<const Scenario&>(), "scenario"_a)
      .def(
          "step",
          [](PyPlant& p, const WheelTorques& u) {
            Status st;
            std::string err;
            {
              py::gil_scoped_release release;
              std::lock_guard<std::mutex> lock(p.mu);
              st = p.plant.step(u, err);
            }
            if (st != Status::kOk)
              throw std::runtime_error("nhtrack.Plant.step: " + std::string(to_string(st)) + ": " +
                                       err);
            return measurement(p.plant);
          },
          "wheels"_a,
          "step(wheels) -> Measurement\n\n"
          "Applies the wheel torques (right, left) [N m] commanded from the current measurement "
          "for one control period and returns the next measurement. Torques beyond the limit are "
          "clamped to it. Bad input raises InvalidInput; a plant failure raises RuntimeError. The "
          "GIL is released while the plant steps.")
      .def_property_readonly(
          "measurement", [](const PyPlant& p) { return measurement(p.plant); },
          "The Measurement at the current sample (what the controller reads).")
      .def_property_readonly(
          "truth", [](const PyPlant& p) { return truth(p.plant); },
          "The PlantTruth at the current sample (for judging only).")
      .def_property_readonly(
          "t_s", [](const PyPlant& p) { return p.plant.time_s(); }, "Current sample time [s].")
      .def_property_readonly(
          "k", [](const PyPlant& p) { return p.plant.step_index(); }, "Current sample index.")
      .def_property_readonly(
          "num_steps", [](const PyPlant& p) { return p.plant.steps_total(); },
          "Steps to the scenario's end: ceil(duration_s * control.rate_hz).")
      .def_property_readonly(
          "done", [](const PyPlant& p) { return p.plant.step_index() >= p.plant.steps_total(); },
          "Whether the scenario's end is reached (step() then raises InvalidInput).")
      .def_property_readonly(
          "period_s", [](const PyPlant& p) { return p.plant.period_s(); },
          "The control period 1 / control.rate_hz [s].")
      .def_property_readonly(
          "torque_limit_n_m", [](const PyPlant& p) { return p.plant.torque_limit_n_m(); },
          "Wheel torque limit [N m]: min(actuator_limits.wheel_torque_n_m, the MuJoCo model's "
          "ctrlrange); saturate the controller's output at it (Robot.saturate).")
      .def_property_readonly(
          "commanded", [](const PyPlant& p) { return p.plant.commanded(); },
          "The last step's WheelTorques after clamping and quantisation [N m].")
      .def_property_readonly(
          "max_tilt_rad", [](const PyPlant& p) { return p.plant.max_tilt_rad(); },
          "MuJoCo: max |roll|, |pitch| of the chassis so far [rad] (0 on the ideal plant).")
      .def_property_readonly(
          "info", [](const PyPlant& p) { return info_dict(p.plant.info()); },
          "summary.json's plant entries for this plant, as a dict.")
      .def_property_readonly(
          "scenario", [](const PyPlant& p) -> Scenario { return p.plant.scenario(); },
          "A copy of the Scenario it runs.")
      .def("__repr__", [](const PyPlant& p) {
        return "<nhtrack.Plant " + p.plant.info().type + " at t = " +
               format_number(p.plant.time_s()) + " s, step " +
               std::to_string(p.plant.step_index()) + " of " +
               std::to_string(p.plant.steps_total()) + ">";
      });

  m.def(
      "_write_run",
      [](const std::string& dir, const Scenario& sc, const py::dict& cols,
         const PyPlant* plant) { write_run(dir, sc, cols, plant); },
      "dir"_a, "scenario"_a, "trace"_a, "plant"_a = py::none());
}

}  // namespace nhtrack::python
