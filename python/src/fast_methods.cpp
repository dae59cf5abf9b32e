// The per-step calls of the step API (fast.hpp): the velocity controllers' and the torque
// controller's compute(), Reference.sample(), Robot.wheel_torques() and velocity_rate(),
// Disturbance.tau_bar_d(), pose_rate() and tracking_error().
#include "fast.hpp"
#include "nhtrack/control/adaptive_torque.hpp"
#include "nhtrack/control/velocity_controller.hpp"
#include "nhtrack/disturbance/disturbance.hpp"
#include "nhtrack/model/robot.hpp"
#include "nhtrack/reference/reference.hpp"

namespace nhtrack::python {
namespace {

constexpr const char* kPose = "a Pose or a tuple (x [m], y [m], theta [rad])";
constexpr const char* kVelocity = "a Velocity or a tuple (v [m/s], w [rad/s])";
constexpr const char* kRef = "a ReferenceSample (from Reference.sample) or a tuple of 7 numbers";
constexpr const char* kCmd =
    "a VelocityCommand (from a velocity controller) or a tuple of 4 numbers";

py::object cast_out(const auto& v) { return py::cast(v); }

// a TorqueOutput named tuple of three new arrays
py::object torque_output(const TorqueOutput& o, int q) {
  PyTypeObject* type = value_types().torque_output;
  py::object r = py::reinterpret_steal<py::object>(type->tp_alloc(type, 3));
  if (!r) throw py::error_already_set();
  PyTuple_SET_ITEM(r.ptr(), 0, to_array(o.tau_bar.data(), 2).release().ptr());
  PyTuple_SET_ITEM(r.ptr(), 1, to_array(o.theta_hat_dot.data(), 4).release().ptr());
  PyTuple_SET_ITEM(r.ptr(), 2, to_array(o.tau_m_hat_dot.data(), q).release().ptr());
  return r;
}

template <class Controller>
PyObject* velocity_compute(PyObject* self, PyObject* const* args, Py_ssize_t nargs, PyObject* kw) {
  return guarded([&] {
    const auto a = arguments<4>("compute", {"t_s", "pose", "velocity", "ref"}, args, nargs, kw);
    const Controller& c = self_of<Controller>(self);
    VelocityCommand out;
    c.compute(number(a[0], "compute", "t_s"), arg<Pose>(a[1], "compute", "pose", kPose),
              arg<Velocity>(a[2], "compute", "velocity", kVelocity),
              arg<ReferenceSample>(a[3], "compute", "ref", kRef), out);
    return cast_out(out);
  });
}

PyObject* torque_compute(PyObject* self, PyObject* const* args, Py_ssize_t nargs, PyObject* kw) {
  return guarded([&] {
    const auto a =
        arguments<4>("compute", {"velocity", "cmd", "theta_hat", "tau_m_hat"}, args, nargs, kw);
    const auto& c = self_of<AdaptiveTorqueController>(self);
    const Velocity x2 = arg<Velocity>(a[0], "compute", "velocity", kVelocity);
    const VelocityCommand cmd = arg<VelocityCommand>(a[1], "compute", "cmd", kCmd);
    Vec4 th = Vec4::Zero();
    read_vector(a[2], "theta_hat", c.num_params(), th.data(), kMaxParams);
    const int q = c.params().q();
    Vec4 tm = Vec4::Zero();
    read_vector(a[3], "tau_m_hat", q, tm.data());
    TorqueOutput out;
    c.compute(x2, cmd, th, tm, out);
    return torque_output(out, q);
  });
}

PyObject* reference_sample(PyObject* self, PyObject* const* args, Py_ssize_t nargs, PyObject* kw) {
  return guarded([&] {
    const auto a = arguments<1>("sample", {"t_s"}, args, nargs, kw);
    return cast_out(self_of<Reference>(self).sample(number(a[0], "sample", "t_s")));
  });
}

PyObject* robot_wheel_torques(PyObject* self, PyObject* const* args, Py_ssize_t nargs,
                              PyObject* kw) {
  return guarded([&] {
    const auto a = arguments<1>("wheel_torques", {"tau_bar"}, args, nargs, kw);
    return cast_out(wheel_torques_from_generalized(self_of<RobotParams>(self),
                                                   read_vector<2>(a[0], "tau_bar")));
  });
}

PyObject* robot_velocity_rate(PyObject* self, PyObject* const* args, Py_ssize_t nargs,
                              PyObject* kw) {
  return guarded([&] {
    const auto a =
        arguments<3>("velocity_rate", {"velocity", "tau_bar", "tau_bar_d"}, args, nargs, kw);
    const Vec2 r = velocity_rate(
        self_of<RobotParams>(self), arg<Velocity>(a[0], "velocity_rate", "velocity", kVelocity),
        read_vector<2>(a[1], "tau_bar"), read_vector<2>(a[2], "tau_bar_d"));
    return py::object(to_array(r.data(), 2));
  });
}

PyObject* disturbance_tau_bar_d(PyObject* self, PyObject* const* args, Py_ssize_t nargs,
                                PyObject* kw) {
  return guarded([&] {
    const auto a = arguments<1>("tau_bar_d", {"t_s"}, args, nargs, kw);
    const Vec2 d = self_of<Disturbance>(self).tau_bar_d(number(a[0], "tau_bar_d", "t_s"));
    return py::object(to_array(d.data(), 2));
  });
}

PyObject* fn_pose_rate(PyObject*, PyObject* const* args, Py_ssize_t nargs, PyObject* kw) {
  return guarded([&] {
    const auto a = arguments<2>("pose_rate", {"pose", "velocity"}, args, nargs, kw);
    return cast_out(pose_rate(arg<Pose>(a[0], "pose_rate", "pose", kPose),
                              arg<Velocity>(a[1], "pose_rate", "velocity", kVelocity)));
  });
}

PyObject* fn_tracking_error(PyObject*, PyObject* const* args, Py_ssize_t nargs, PyObject* kw) {
  return guarded([&] {
    const auto a = arguments<2>("tracking_error", {"pose", "ref"}, args, nargs, kw);
    return cast_out(tracking_error(arg<Pose>(a[0], "tracking_error", "pose", kPose),
                                   arg<ReferenceSample>(a[1], "tracking_error", "ref", kRef)));
  });
}

constexpr const char* kVelocityComputeDoc =
    "compute($self, t_s, pose, velocity, ref)\n--\n\n"
    "The virtual control x2* = (v*, w*) for the true pose and velocity at time t [s] and a "
    "reference sample, with its exact time derivative along the true motion (dual numbers): a "
    "VelocityCommand(v [m/s], w [rad/s], v_dot [m/s^2], w_dot [rad/s^2]).";

}  // namespace

void bind_fast_methods(py::module_& m) {
  add_fast_method(m.attr("PaperVelocityController"), "compute",
                  velocity_compute<PaperVelocityController>, kVelocityComputeDoc);
  add_fast_method(m.attr("KanayamaVelocityController"), "compute",
                  velocity_compute<KanayamaVelocityController>, kVelocityComputeDoc);
  add_fast_method(m.attr("PolarVelocityController"), "compute",
                  velocity_compute<PolarVelocityController>, kVelocityComputeDoc);
  add_fast_method(m.attr("HandoverVelocityController"), "compute",
                  velocity_compute<HandoverVelocityController>, kVelocityComputeDoc);
  add_fast_method(m.attr("AdaptiveTorqueController"), "compute", torque_compute,
                  "compute($self, velocity, cmd, theta_hat, tau_m_hat)\n--\n\n"
                  "tau_bar (18) for the true velocity x2, the velocity command (x2* and its rate), "
                  "the estimates theta_hat (p or 4 entries: M [kg], I [kg m^2], ...) and tau_m_hat "
                  "(3), with the estimator rates (19), (20): a TorqueOutput(tau_bar, "
                  "theta_hat_dot, tau_m_hat_dot) of float64 arrays.");
  add_fast_method(m.attr("Reference"), "sample", reference_sample,
                  "sample($self, t_s)\n--\n\n"
                  "The reference at time t [s] (right-continuous at breakpoints): a "
                  "ReferenceSample(x, y, theta, v, w, v_dot, w_dot).");
  add_fast_method(
      m.attr("Robot"), "wheel_torques", robot_wheel_torques,
      "wheel_torques($self, tau_bar)\n--\n\n"
      "(22): generalized input (force [N], yaw torque [N m]) -> WheelTorques [N m]: "
      "tau_r = (r/2)(tau_bar_1 + tau_bar_2/R), tau_l = (r/2)(tau_bar_1 - tau_bar_2/R).");
  add_fast_method(m.attr("Robot"), "velocity_rate", robot_velocity_rate,
                  "velocity_rate($self, velocity, tau_bar, tau_bar_d)\n--\n\n"
                  "(6): dx2/dt = Mbar^-1 (tau_bar + tau_bar_d - G(x2)) = (dv/dt [m/s^2], dw/dt "
                  "[rad/s^2]) for the input tau_bar and the disturbance tau_bar_d [N, N m].");
  add_fast_method(m.attr("Disturbance"), "tau_bar_d", disturbance_tau_bar_d,
                  "tau_bar_d($self, t_s)\n--\n\n"
                  "The disturbance at time t [s]: (force [N], yaw torque [N m]).");
  add_fast_function(m, "pose_rate", fn_pose_rate,
                    "pose_rate(pose, velocity)\n--\n\n"
                    "Kinematics (7a): (dx/dt [m/s], dy/dt [m/s], dtheta/dt [rad/s]) as a Pose of "
                    "rates.");
  add_fast_function(m, "tracking_error", fn_tracking_error,
                    "tracking_error(pose, ref)\n--\n\n"
                    "Robot-frame tracking error (9) of a pose against a reference sample: a "
                    "TrackingError(x_e [m], y_e [m], theta_e [rad]).");
}

}  // namespace nhtrack::python
