// nhtrack.Controller: the library's nhtrack::Controller (include/nhtrack/controller.hpp), the
// object a robot's loop calls once per period and the one simulate()'s sampled-data loop runs.
#include <cmath>
#include <limits>
#include <mutex>

#include "bindings.hpp"
#include "casters.hpp"
#include "nhtrack/controller.hpp"
#include "nhtrack/core/error.hpp"
#include "nhtrack/sim/scenario.hpp"

namespace nhtrack::python {
namespace {

using namespace pybind11::literals;

// the controller with a lock: update() releases the GIL
struct PyController {
  PyController(const Scenario& sc, double limit) : c(sc, limit) {}
  Controller c;
  std::mutex mu;
};

double number_of(const py::handle& o, const char* field) {
  try {
    return o.cast<double>();
  } catch (const py::cast_error&) {
    throw InvalidInput(field, py::str(o).cast<std::string>(), "must be a number");
  }
}

// a Measurement (nhtrack.Plant's namedtuple) or any object with t_s, pose and velocity
ControllerMeasurement measurement_of(const py::handle& m) {
  for (const char* a : {"t_s", "pose", "velocity"})
    if (!py::hasattr(m, a))
      throw InvalidInput("measurement", py::repr(m).cast<std::string>(),
                         std::string("has no attribute ") + a +
                             " (a Measurement: t_s [s], pose (x, y, theta), velocity (v, w))");
  ControllerMeasurement out;
  out.t_s = number_of(m.attr("t_s"), "measurement.t_s");
  out.pose = m.attr("pose").cast<Pose>();
  out.velocity = m.attr("velocity").cast<Velocity>();
  return out;
}

py::dict state_dict(const ControllerState& s) {
  return py::dict("theta_hat"_a = to_array(s.theta_hat.data(), 4),
                  "tau_m_hat"_a = to_array(s.tau_m_hat.data(), 4),
                  "x2_filtered"_a = py::make_tuple(s.x2_filtered.v, s.x2_filtered.w),
                  "started"_a = s.started, "t_last_s"_a = s.t_last_s,
                  "x2_last"_a = py::make_tuple(s.x2_last.v, s.x2_last.w),
                  "theta_hat_dot"_a = to_array(s.theta_hat_dot.data(), 4),
                  "tau_m_hat_dot"_a = to_array(s.tau_m_hat_dot.data(), 4),
                  "last_command"_a = py::make_tuple(s.last_command.right_n_m, s.last_command.left_n_m));
}

Vec4 vec4_of(const py::dict& d, const char* key, const Vec4& dflt) {
  if (!d.contains(key)) return dflt;
  const auto v = d[key].cast<std::vector<double>>();
  if (v.size() > 4)
    throw InvalidInput(std::string("state.") + key, std::to_string(v.size()) + " entries",
                       "must have at most 4 entries");
  Vec4 out = Vec4::Zero();
  for (std::size_t i = 0; i < v.size(); ++i) out(static_cast<int>(i)) = v[i];
  return out;
}

ControllerState state_of(const py::dict& d, const ControllerState& base) {
  static const char* keys[] = {"theta_hat", "tau_m_hat", "x2_filtered", "started", "t_last_s",
                               "x2_last", "theta_hat_dot", "tau_m_hat_dot", "last_command"};
  for (auto item : d) {
    const std::string k = py::str(item.first).cast<std::string>();
    bool known = false;
    for (const char* key : keys) known = known || k == key;
    if (!known) throw InvalidInput("state." + k, k, "unknown key");
  }
  ControllerState s = base;
  s.theta_hat = vec4_of(d, "theta_hat", base.theta_hat);
  s.tau_m_hat = vec4_of(d, "tau_m_hat", base.tau_m_hat);
  s.theta_hat_dot = vec4_of(d, "theta_hat_dot", base.theta_hat_dot);
  s.tau_m_hat_dot = vec4_of(d, "tau_m_hat_dot", base.tau_m_hat_dot);
  if (d.contains("x2_filtered")) {
    const auto p = d["x2_filtered"].cast<std::pair<double, double>>();
    s.x2_filtered = {p.first, p.second};
  }
  if (d.contains("x2_last")) {
    const auto p = d["x2_last"].cast<std::pair<double, double>>();
    s.x2_last = {p.first, p.second};
  }
  if (d.contains("last_command")) {
    const auto p = d["last_command"].cast<std::pair<double, double>>();
    s.last_command = {p.first, p.second};
  }
  if (d.contains("started")) s.started = d["started"].cast<bool>();
  if (d.contains("t_last_s")) s.t_last_s = d["t_last_s"].cast<double>();
  return s;
}

}  // namespace

void bind_controller(py::module_& m) {
  py::class_<PyController>(
      m, "_Controller",
      "nhtrack::Controller: the object a robot's loop calls once per control period (the one "
      "simulate()'s sampled-data loop runs). Use nhtrack.Controller(scenario, set=None).")
      .def(py::init<const Scenario&, double>(), "scenario"_a,
           "plant_torque_limit_n_m"_a = std::numeric_limits<double>::infinity())
      .def(
          "update",
          [](PyController& p, const py::handle& meas) {
            const ControllerMeasurement cm = measurement_of(meas);
            ControllerOutput out;
            Status st;
            double t_last = 0.0;
            {
              py::gil_scoped_release release;
              std::lock_guard<std::mutex> lock(p.mu);
              st = p.c.update(cm, out);
              t_last = p.c.state().t_last_s;
            }
            if (st != Status::kOk)
              throw InvalidInput("measurement", "t_s = " + format_number(cm.t_s),
                                 "must be finite, with t_s after the last update's " +
                                     format_number(t_last) +
                                     " s (the command is zero torque; the state is unchanged)");
            return out.wheels;
          },
          "measurement"_a,
          "update(measurement) -> WheelTorques (right, left) [N m]\n\n"
          "One control period at measurement.t_s with its pose and velocity: the estimates "
          "advanced over the measured period, the velocity and torque laws, the limits, "
          "quantisation and frozen adaptation. The GIL is released. A non-finite measurement, "
          "or a t_s that does not increase, raises InvalidInput and leaves the state unchanged.")
      .def_property_readonly(
          "state",
          [](PyController& p) {
            ControllerState s;
            {
              std::lock_guard<std::mutex> lock(p.mu);  // an update may run in another thread
              s = p.c.state();
            }
            return state_dict(s);
          },
          "The estimates and filter states as a dict (theta_hat, tau_m_hat, ...): what a robot "
          "carries to its next run (set_state).")
      .def(
          "set_state",
          [](PyController& p, const py::dict& d) {
            std::lock_guard<std::mutex> lock(p.mu);
            p.c.set_state(state_of(d, p.c.state()));
          },
          "state"_a,
          "Sets the estimates and filter states from a dict of state's keys (those given; the "
          "others stay). InvalidInput for an unknown key or a non-finite entry.")
      .def_property_readonly(
          "state_text",
          [](PyController& p) {
            std::lock_guard<std::mutex> lock(p.mu);
            return format_controller_state(p.c.state());
          },
          "The state's small file form (nhtrack::format_controller_state).")
      .def(
          "set_state_text",
          [](PyController& p, const std::string& text, const std::string& source) {
            const ControllerState s = parse_controller_state(text, source);
            std::lock_guard<std::mutex> lock(p.mu);
            p.c.set_state(s);
          },
          "text"_a, "source"_a = "state", "Sets the state from its file form (state_text).")
      .def_property_readonly(
          "torque_limit_n_m",
          [](const PyController& p) { return p.c.params().wheel_torque_limit_n_m; },
          "The wheel torque limit it saturates at [N m].");
}

}  // namespace nhtrack::python
