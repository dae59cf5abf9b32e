// The named-tuple classes of the value types (casters.hpp), with their units as field docs.
#include "bindings.hpp"
#include "casters.hpp"

namespace nhtrack::python {

ValueTypes& value_types() {
  static ValueTypes t;
  return t;
}

namespace {

using namespace pybind11::literals;

struct Field {
  const char* name;
  const char* doc;
};

// collections.namedtuple(name, fields) in module nhtrack, with docs; kept alive for good
PyTypeObject* named_tuple(py::module_& m, const char* name, const char* doc,
                          std::initializer_list<Field> fields, bool zero_defaults) {
  py::list names, defaults;
  for (const Field& f : fields) {
    names.append(f.name);
    defaults.append(0.0);
  }
  py::object cls =
      py::module_::import("collections")
          .attr("namedtuple")(name, names, "module"_a = "nhtrack",
                              "defaults"_a = zero_defaults ? py::object(defaults) : py::none());
  cls.attr("__doc__") = doc;
  for (const Field& f : fields) cls.attr(f.name).attr("__doc__") = f.doc;
  m.attr(name) = cls;
  return reinterpret_cast<PyTypeObject*>(cls.release().ptr());
}

}  // namespace

void make_value_types(py::module_& m) {
  ValueTypes& t = value_types();
  t.pose = named_tuple(
      m, "Pose",
      "Planar pose q = (x [m], y [m], theta [rad]); theta is continuous "
      "(never wrapped). Any tuple (x, y, theta) is accepted where a Pose is expected.",
      {{"x", "x [m]"}, {"y", "y [m]"}, {"theta", "heading theta [rad], continuous"}}, true);
  t.velocity =
      named_tuple(m, "Velocity",
                  "Robot velocities x2 = (v [m/s], w [rad/s]); w > 0 is "
                  "counter-clockwise. Any tuple (v, w) is accepted where a Velocity is expected.",
                  {{"v", "forward speed v [m/s]"}, {"w", "yaw rate w [rad/s]"}}, true);
  t.reference_sample = named_tuple(
      m, "ReferenceSample",
      "One instant of a reference (8): pose (x [m], y [m], theta [rad]), velocities (v [m/s], "
      "w [rad/s]) and their rates (v_dot [m/s^2], w_dot [rad/s^2]).",
      {{"x", "x_r [m]"},
       {"y", "y_r [m]"},
       {"theta", "theta_r [rad]"},
       {"v", "v_r [m/s]"},
       {"w", "w_r [rad/s]"},
       {"v_dot", "dv_r/dt [m/s^2]"},
       {"w_dot", "dw_r/dt [rad/s^2]"}},
      true);
  t.velocity_command = named_tuple(
      m, "VelocityCommand",
      "The virtual control x2* = (v [m/s], w [rad/s]) and its exact time derivative along the "
      "true motion (v_dot [m/s^2], w_dot [rad/s^2]): v, w, v_dot, w_dot = cmd.",
      {{"v", "v* [m/s]"},
       {"w", "w* [rad/s]"},
       {"v_dot", "dv*/dt [m/s^2]"},
       {"w_dot", "dw*/dt [rad/s^2]"}},
      true);
  t.tracking_error = named_tuple(
      m, "TrackingError",
      "Robot-frame tracking error (9): x_e [m], y_e [m], theta_e = theta_r - theta [rad] "
      "(continuous; wrap_angle() it for display).",
      {{"x_e", "x_e [m]"}, {"y_e", "y_e [m]"}, {"theta_e", "theta_e [rad], not wrapped"}}, false);
  t.wheel_torques = named_tuple(m, "WheelTorques", "Right and left wheel torques [N m] (22).",
                                {{"right_n_m", "tau_r [N m]"}, {"left_n_m", "tau_l [N m]"}}, true);
  t.torque_output = named_tuple(
      m, "TorqueOutput",
      "AdaptiveTorqueController.compute(): tau_bar = (force [N], yaw torque [N m]) of (18) and "
      "the estimator rates theta_hat_dot (19) (4 entries, zero beyond p; [kg/s, kg m^2/s, ...]) "
      "and tau_m_hat_dot (20) (q entries, the paper's 3), as float64 arrays.",
      {{"tau_bar", "(force [N], yaw torque [N m]) (18)"},
       {"theta_hat_dot", "dTheta_hat/dt (19), 4 entries"},
       {"tau_m_hat_dot", "dtau_m_hat/dt (20), q entries"}},
      false);
}

}  // namespace nhtrack::python
