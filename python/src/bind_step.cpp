// The step API: the library's controllers, references, robot model and disturbance, for a
// user's own simulator or robot loop.
#include <cmath>
#include <limits>
#include <optional>
#include <variant>

#include "bindings.hpp"
#include "casters.hpp"
#include "fast.hpp"
#include "nhtrack/control/adaptive_torque.hpp"
#include "nhtrack/control/velocity_controller.hpp"
#include "nhtrack/core/error.hpp"
#include "nhtrack/disturbance/disturbance.hpp"
#include "nhtrack/model/robot.hpp"
#include "nhtrack/reference/reference.hpp"

namespace nhtrack::python {
namespace {

using namespace pybind11::literals;

// A fixed-size matrix from a NumPy-like value. `diagonal_ok`: a vector of the matrix's size is
// its diagonal (as in scenario files).
template <class M>
M matrix(const py::handle& obj, const char* field, bool diagonal_ok) {
  const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(obj);
  if (!a)
    throw InvalidInput(field, py::str(obj).cast<std::string>(), "must be a matrix of numbers");
  M out = M::Zero();
  const auto rows = static_cast<py::ssize_t>(M::RowsAtCompileTime);
  const auto cols = static_cast<py::ssize_t>(M::ColsAtCompileTime);
  if (a.ndim() == 2 && a.shape(0) == rows && a.shape(1) == cols) {
    for (py::ssize_t i = 0; i < rows; ++i)
      for (py::ssize_t j = 0; j < cols; ++j) out(i, j) = a.at(i, j);
  } else if (diagonal_ok && rows == cols && a.ndim() == 1 && a.shape(0) == rows) {
    for (py::ssize_t i = 0; i < rows; ++i) out(i, i) = a.at(i);
  } else {
    throw InvalidInput(field, py::str(obj).cast<std::string>(),
                       "must be a " + std::to_string(rows) + "x" + std::to_string(cols) +
                           " matrix" + (diagonal_ok ? " or its diagonal" : ""));
  }
  return out;
}

// A rows x cols matrix (rows < 0: any from 1 to 4, square), or with diagonal_ok its diagonal.
Eigen::MatrixXd dyn_matrix(const py::handle& obj, const char* field, long rows, long cols,
                           bool diagonal_ok) {
  const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(obj);
  if (!a)
    throw InvalidInput(field, py::str(obj).cast<std::string>(), "must be a matrix of numbers");
  if (rows < 0 && a.ndim() == 2 && a.shape(0) == a.shape(1) && a.shape(0) >= 1 && a.shape(0) <= 4)
    rows = cols = static_cast<long>(a.shape(0));
  if (a.ndim() == 2 && a.shape(0) == rows && a.shape(1) == cols) {
    Eigen::MatrixXd out(rows, cols);
    for (long i = 0; i < rows; ++i)
      for (long j = 0; j < cols; ++j) out(i, j) = a.at(i, j);
    return out;
  }
  if (diagonal_ok && rows == cols && a.ndim() == 1 && a.shape(0) == rows) {
    Eigen::MatrixXd out = Eigen::MatrixXd::Zero(rows, cols);
    for (long i = 0; i < rows; ++i) out(i, i) = a.at(i);
    return out;
  }
  throw InvalidInput(field, py::str(obj).cast<std::string>(),
                     rows < 0 ? std::string("must be a q x q matrix, q from 1 to 4")
                              : "must be a " + std::to_string(rows) + "x" + std::to_string(cols) +
                                    " matrix" + (diagonal_ok ? " or its diagonal" : ""));
}

py::array_t<double> matrix_array(const double* colmajor, int rows, int cols) {
  py::array_t<double> a({rows, cols});
  auto w = a.mutable_unchecked<2>();
  for (int i = 0; i < rows; ++i)
    for (int j = 0; j < cols; ++j) w(i, j) = colmajor[j * rows + i];
  return a;
}
template <class M>
py::array_t<double> to_matrix(const M& m) {
  const Eigen::Matrix<double, M::RowsAtCompileTime, M::ColsAtCompileTime> c = m;
  return matrix_array(c.data(), static_cast<int>(c.rows()), static_cast<int>(c.cols()));
}

std::string num(double v) { return format_number(v); }

void bind_values(py::module_& m) {
  m.def("wrap_angle", &wrap_angle, "angle_rad"_a,
        "Wraps an angle to (-pi, pi] [rad] (display only).");
}

void bind_reference(py::module_& m) {
  py::class_<Reference>(
      m, "Reference",
      "A reference trajectory (8): pieces of line, arc, turn, hold and parallel-parking "
      "primitives, continuous in pose. Build one from a scenario (Scenario.reference()) for any "
      "reference type, or with the static constructors below.")
      .def_static(
          "line",
          [](double x0_m, double y0_m, double heading_rad, double speed_m_per_s) {
            return Reference::line({x0_m, y0_m, heading_rad, speed_m_per_s});
          },
          "x0_m"_a = 0.0, "y0_m"_a = 0.0, "heading_rad"_a = kPi / 4.0, "speed_m_per_s"_a = 10.0,
          "Straight line at constant speed (paper Case 1 by default).")
      .def_static(
          "circle",
          [](double cx, double cy, double radius_m, double speed_m_per_s, bool ccw,
             double theta0_rad) {
            return Reference::circle({cx, cy, radius_m, speed_m_per_s, ccw, theta0_rad});
          },
          "center_x_m"_a = 0.0, "center_y_m"_a = 0.0, "radius_m"_a = 5.0, "speed_m_per_s"_a = 1.0,
          "ccw"_a = true, "theta0_rad"_a = 0.0,
          "Circle travelled at constant speed (scenario `circle` by default).")
      .def_static("garage", &Reference::garage, "Back-into-garage parking (paper Case 2).")
      .def_static("parallel_parking", &Reference::parallel_parking, "a_m"_a = 5.0, "b_m"_a = 4.0,
                  "c_rad_per_s"_a = 0.1, "Parallel parking (paper Case 3), then a hold.")
      .def_static(
          "fixed_pose",
          [](double x_m, double y_m, double theta_rad) {
            return Reference::fixed_pose({x_m, y_m, theta_rad});
          },
          "x_m"_a = 0.0, "y_m"_a = 0.0, "theta_rad"_a = 0.0,
          "Regulation to a fixed pose (v_r = w_r = 0).")
      .def("sample_piece", py::overload_cast<double, std::size_t>(&Reference::sample, py::const_),
           "t_s"_a, "piece"_a,
           "Piece k's formula at absolute time t [s] (valid on its closed interval).")
      .def(
          "samples",
          [](const Reference& r, const py::array_t<double, py::array::forcecast>& t) {
            const auto tv = t.unchecked<1>();
            const py::ssize_t n = tv.shape(0);
            const char* names[] = {"x_r_m",
                                   "y_r_m",
                                   "theta_r_rad",
                                   "v_r_m_per_s",
                                   "w_r_rad_per_s",
                                   "v_r_dot_m_per_s2",
                                   "w_r_dot_rad_per_s2"};
            std::vector<py::array_t<double>> cols;
            for (int k = 0; k < 7; ++k) cols.emplace_back(n);
            for (py::ssize_t i = 0; i < n; ++i) {
              const ReferenceSample s = r.sample(tv(i));
              const double v[] = {s.x, s.y, s.theta, s.v, s.w, s.v_dot, s.w_dot};
              for (int k = 0; k < 7; ++k) cols[k].mutable_data()[i] = v[k];
            }
            py::dict d;
            for (int k = 0; k < 7; ++k) d[names[k]] = cols[k];
            return d;
          },
          "t_s"_a,
          "The reference at each time of a 1-D array [s], as a dict of arrays named like "
          "trace.csv's columns (x_r_m, y_r_m, theta_r_rad, v_r_m_per_s, w_r_rad_per_s) plus "
          "v_r_dot_m_per_s2 and w_r_dot_rad_per_s2.")
      .def("piece_at", &Reference::piece_at, "t_s"_a, "Index of the piece in use at time t [s].")
      .def_property_readonly("num_pieces", &Reference::num_pieces)
      .def_property_readonly(
          "breakpoints",
          [](const Reference& r) {
            const auto b = r.breakpoints();
            return std::vector<double>(b.begin(), b.end());
          },
          "Junction times [s] where v_r, w_r may jump.")
      .def_property_readonly("rest_time_s", &Reference::rest_time_s,
                             "When the reference comes to rest for good [s] (inf: never).")
      .def("__repr__", [](const Reference& r) {
        std::string s = "Reference(";
        for (std::size_t k = 0; k < r.num_pieces(); ++k)
          s += std::string(k ? ", " : "") + primitive_name(r.pieces()[k].shape);
        return s + ")";
      });
}

void bind_velocity_controllers(py::module_& m) {
  py::class_<PaperVelocityController>(
      m, "PaperVelocityController",
      "The paper's time-varying velocity law (14a)-(14b), with the corrections of "
      "docs/derivation.md. Gains k0 [1/s], k1 [1/s]; eps, gamma dimensionless; t0 [s]. Invalid "
      "gains (eps (1 + gamma) >= 8/9, ...) raise InvalidInput.")
      .def(py::init([](double k0, double k1, double eps, double gamma, double t0) {
             return PaperVelocityController({k0, k1, eps, gamma, t0});
           }),
           "k0_per_s"_a = 4.0, "k1_per_s"_a = 4.0, "epsilon"_a = 1.0 / 3.0, "gamma"_a = 0.5,
           "t0_s"_a = 0.0)
      .def("command",
           py::overload_cast<double, const Pose&, const ReferenceSample&>(
               &PaperVelocityController::command, py::const_),
           "t_s"_a, "pose"_a, "ref"_a, "x2* = (v*, w*) alone, as a Velocity.")
      .def(
          "internals",
          [](const PaperVelocityController& c, double t, const Pose& q, const ReferenceSample& r) {
            const PaperInternals i = c.internals(t, q, r);
            return py::dict("x0"_a = i.x0, "x1"_a = i.x1, "x2"_a = i.x2, "lambda"_a = i.lambda,
                            "h"_a = i.h, "xbar0"_a = i.xbar0, "alpha"_a = i.alpha,
                            "beta"_a = i.beta);
          },
          "t_s"_a, "pose"_a, "ref"_a, "The values inside (13)-(14) at one instant, as a dict.")
      .def_property_readonly("params", [](const PaperVelocityController& c) {
        const auto& p = c.params();
        return py::dict("k0_per_s"_a = p.k0_per_s, "k1_per_s"_a = p.k1_per_s,
                        "epsilon"_a = p.epsilon, "gamma"_a = p.gamma, "t0_s"_a = p.t0_s);
      });

  py::class_<KanayamaVelocityController>(
      m, "KanayamaVelocityController",
      "Kanayama et al. (1990): v* = v_r cos(theta_e) + k_x x_e, "
      "w* = w_r + v_r (k_y y_e + k_theta sin(theta_e)); k_x [1/s], k_y [1/m^2], k_theta [1/m].")
      .def(py::init([](double kx, double ky, double kth) {
             return KanayamaVelocityController({kx, ky, kth});
           }),
           "kx_per_s"_a = 10.0, "ky_per_m2"_a = 64.0, "ktheta_per_m"_a = 16.0)
      .def("command",
           py::overload_cast<double, const Pose&, const ReferenceSample&>(
               &KanayamaVelocityController::command, py::const_),
           "t_s"_a, "pose"_a, "ref"_a, "x2* = (v*, w*) alone, as a Velocity.")
      .def_property_readonly("params", [](const KanayamaVelocityController& c) {
        const auto& p = c.params();
        return py::dict("kx_per_s"_a = p.kx_per_s, "ky_per_m2"_a = p.ky_per_m2,
                        "ktheta_per_m"_a = p.ktheta_per_m);
      });
}

ApproachDirection direction_of(const std::string& d) {
  if (d == "forward") return ApproachDirection::kForward;
  if (d == "reverse") return ApproachDirection::kReverse;
  if (d == "auto") return ApproachDirection::kAuto;
  throw InvalidInput("velocity_controller.polar.direction", d, "must be forward, reverse or auto");
}

// a PaperVelocityController or KanayamaVelocityController object as the hand-over's primary law
PrimaryVelocityController primary_law(const py::object& o) {
  if (py::isinstance<PaperVelocityController>(o)) return o.cast<PaperVelocityController>();
  if (py::isinstance<KanayamaVelocityController>(o)) return o.cast<KanayamaVelocityController>();
  throw py::type_error(
      "primary must be a PaperVelocityController or KanayamaVelocityController, not " +
      std::string(Py_TYPE(o.ptr())->tp_name));
}

void bind_parking_controllers(py::module_& m) {
  py::class_<PolarVelocityController>(
      m, "PolarVelocityController",
      "The polar parking law (Aicardi et al. 1995) to the reference pose as the goal "
      "(docs/derivation.md): v* = k_rho x_e, w* = k_alpha alpha + k_rho sinc(2 alpha)(alpha + h "
      "theta_a). Gains k_rho [1/s], k_alpha [1/s], h, or one bandwidth_rad_per_s (> 0: k_rho = "
      "w, k_alpha = 4 w, h = 4); regularization_m rho0 [m] (0 = the plain law); direction "
      "forward, reverse or auto. max_heading_rad > 0: the heading-bounded shuffle law instead "
      "(docs/derivation.md section 17), with its stroke period shuffle_period_s [s] and its "
      "lateral band lateral_tolerance_m [m] (None: regularization_m). Defaults: the scenario "
      "file's.")
      .def(py::init([](double bandwidth, double k_rho, double k_alpha, double h, double rho0,
                       const std::string& direction, double max_heading, double period,
                       std::optional<double> band) {
             PolarControllerParams p;
             p.bandwidth_rad_per_s = bandwidth;
             p.k_rho_per_s = k_rho;
             p.k_alpha_per_s = k_alpha;
             p.h = h;
             p.regularization_m = rho0;
             p.direction = direction_of(direction);
             p.max_heading_rad = max_heading;
             p.shuffle_period_s = period;
             if (band) {  // the C++ marker -1 (= regularization_m) is not a user value
               if (!(std::isfinite(*band) && *band >= 0.0))
                 throw InvalidInput("lateral_tolerance_m", format_number(*band),
                                    "must be finite and >= 0");
               p.lateral_tolerance_m = *band;
             }
             return PolarVelocityController(p);
           }),
           "bandwidth_rad_per_s"_a = PolarControllerParams{}.bandwidth_rad_per_s,
           "k_rho_per_s"_a = PolarControllerParams{}.k_rho_per_s,
           "k_alpha_per_s"_a = PolarControllerParams{}.k_alpha_per_s,
           "h"_a = PolarControllerParams{}.h,
           "regularization_m"_a = PolarControllerParams{}.regularization_m,
           "direction"_a = std::string(to_string(PolarControllerParams{}.direction)),
           "max_heading_rad"_a = PolarControllerParams{}.max_heading_rad,
           "shuffle_period_s"_a = PolarControllerParams{}.shuffle_period_s,
           "lateral_tolerance_m"_a = py::none())
      .def("command",
           py::overload_cast<double, const Pose&, const ReferenceSample&>(
               &PolarVelocityController::command, py::const_),
           "t_s"_a, "pose"_a, "ref"_a, "x2* = (v*, w*) alone, as a Velocity.")
      .def(
          "internals",
          [](const PolarVelocityController& c, const Pose& q, const ReferenceSample& r) {
            const PolarInternals i = c.internals(q, r);
            return py::dict("rho"_a = i.rho, "alpha"_a = i.alpha, "theta_a"_a = i.theta_a,
                            "direction"_a = i.direction);
          },
          "pose"_a, "ref"_a,
          "rho [m], alpha [rad], theta_a [rad] and the direction (+1 forward, -1 reverse).")
      .def_property_readonly("params", [](const PolarVelocityController& c) {
        const auto& p = c.params();
        return py::dict(
            "bandwidth_rad_per_s"_a = p.bandwidth_rad_per_s, "k_rho_per_s"_a = p.gain_rho_per_s(),
            "k_alpha_per_s"_a = p.gain_alpha_per_s(), "h"_a = p.gain_h(),
            "regularization_m"_a = p.regularization_m, "direction"_a = to_string(p.direction),
            "max_heading_rad"_a = p.max_heading_rad, "shuffle_period_s"_a = p.shuffle_period_s,
            "lateral_tolerance_m"_a = p.band_m());
      });

  py::class_<HandoverVelocityController>(
      m, "HandoverVelocityController",
      "The primary law (a PaperVelocityController or KanayamaVelocityController) until "
      "t_s = rest_time_s + delay_s, the polar law after t_s + blend_s, and a C^2 blend of the "
      "two in between (final_approach: polar in a scenario).")
      .def(py::init([](const py::object& primary, const PolarVelocityController& polar,
                       double rest_time_s, double delay_s, double blend_s) {
             return HandoverVelocityController(primary_law(primary), polar, rest_time_s,
                                               {delay_s, blend_s});
           }),
           "primary"_a, "polar"_a, "rest_time_s"_a, "delay_s"_a = HandoverParams{}.delay_s,
           "blend_s"_a = HandoverParams{}.blend_s)
      .def("command",
           py::overload_cast<double, const Pose&, const ReferenceSample&>(
               &HandoverVelocityController::command, py::const_),
           "t_s"_a, "pose"_a, "ref"_a, "x2* = (v*, w*) alone, as a Velocity.")
      .def_property_readonly("primary", &HandoverVelocityController::primary)
      .def_property_readonly("polar", &HandoverVelocityController::polar)
      .def_property_readonly("start_s", &HandoverVelocityController::start_s,
                             "When the blend starts [s].")
      .def_property_readonly("end_s", &HandoverVelocityController::end_s,
                             "When the polar law takes over alone [s].");
}

void bind_torque_controller(py::module_& m) {
  py::class_<AdaptiveTorqueController>(
      m, "AdaptiveTorqueController",
      "Adaptive computed-torque controller (18)-(20). kp is 2x2 (or its diagonal) "
      "[N s/m, N m s], or K_p = bandwidth_rad_per_s diag(nominal_mass_kg, "
      "nominal_yaw_inertia_kg_m2); gamma is 4x4 or its diagonal (the leading p x p block is "
      "used, p = 2, or 4 with model_friction); e is q x q (q = 1 to 4, the paper's 3), p q x q "
      "(or its diagonal) and f 2 x q (the internal model of the disturbance); theta_hat0 has "
      "p entries (M [kg], I [kg m^2], b_v, b_w), tau_m_hat0 q. "
      "With projection, (19) keeps M_hat and I_hat in [min, max] boxes (projection_mass_kg, "
      "projection_yaw_inertia_kg_m2). The estimates are state owned by the caller: compute() "
      "returns their rates. Invalid gains raise InvalidInput; the rules are those of the "
      "scenario's torque_controller section (docs/scenarios.md).")
      .def(py::init([](const py::object& kp, const py::object& gamma, const py::object& p,
                       const py::object& e, const py::object& f, const py::object& theta_hat0,
                       const py::object& tau_m_hat0, bool adaptive, bool model_friction,
                       double bandwidth, const py::object& nominal_mass,
                       const py::object& nominal_inertia, bool projection,
                       const py::object& projection_mass, const py::object& projection_inertia) {
             AdaptiveTorqueParams tp;
             tp.adaptive = adaptive;
             tp.model_friction = model_friction;
             if (!kp.is_none() && bandwidth != 0.0)
               throw InvalidInput("torque_controller.bandwidth_rad_per_s", format_number(bandwidth),
                                  "cannot be given together with torque_controller.kp (K_p is "
                                  "either bandwidth_rad_per_s * diag(nominal_mass_kg, "
                                  "nominal_yaw_inertia_kg_m2) or kp)");
             if (!kp.is_none()) tp.kp = matrix<Mat2>(kp, "torque_controller.kp", true);
             tp.bandwidth_rad_per_s = bandwidth;
             if (!nominal_mass.is_none()) tp.nominal_mass_kg = nominal_mass.cast<double>();
             if (!nominal_inertia.is_none())
               tp.nominal_yaw_inertia_kg_m2 = nominal_inertia.cast<double>();
             if (!gamma.is_none()) {
               const auto a = py::array_t<double, py::array::forcecast>::ensure(gamma);
               const int np = tp.num_params();
               if (a && a.ndim() == 1 && a.shape(0) == np) {
                 tp.gamma = Mat4::Identity();
                 for (int i = 0; i < np; ++i) tp.gamma(i, i) = a.at(i);
               } else {
                 tp.gamma = matrix<Mat4>(gamma, "torque_controller.gamma", true);
               }
             }
             // the internal model: q from e (the paper's q = 3 when e is None)
             const Eigen::MatrixXd eq =
                 e.is_none() ? Eigen::MatrixXd(tp.e.topLeftCorner(3, 3))
                             : dyn_matrix(e, "torque_controller.e", -1, -1, false);
             const long q = eq.rows();
             if (f.is_none() && q != 3)
               throw InvalidInput("torque_controller.f", "None",
                                  "is required when e is not 3x3 (F is 2 x q, q = " +
                                      std::to_string(q) + ")");
             const Eigen::MatrixXd fq = f.is_none() ? Eigen::MatrixXd(tp.f.leftCols(3))
                                                    : dyn_matrix(f, "torque_controller.f", 2, q, false);
             const Eigen::MatrixXd pq = p.is_none() ? Eigen::MatrixXd::Identity(q, q)
                                                    : dyn_matrix(p, "torque_controller.p", q, q, true);
             Eigen::VectorXd tq = Eigen::VectorXd::Zero(q);
             if (!tau_m_hat0.is_none())
               read_vector(tau_m_hat0, "torque_controller.tau_m_hat0", static_cast<int>(q), tq.data());
             tp.set_internal_model(eq, fq, pq, tq);
             if (!theta_hat0.is_none())
               read_vector(theta_hat0, "torque_controller.theta_hat0", tp.num_params(),
                           tp.theta_hat0.data());
             tp.projection = projection;
             if (!projection_mass.is_none())
               tp.projection_mass_kg =
                   read_vector<2>(projection_mass, "torque_controller.projection.mass_kg");
             if (!projection_inertia.is_none())
               tp.projection_yaw_inertia_kg_m2 = read_vector<2>(
                   projection_inertia, "torque_controller.projection.yaw_inertia_kg_m2");
             return AdaptiveTorqueController(tp);
           }),
           "kp"_a = py::none(), "gamma"_a = py::none(), "p"_a = py::none(), "e"_a = py::none(),
           "f"_a = py::none(), "theta_hat0"_a = py::none(), "tau_m_hat0"_a = py::none(),
           "adaptive"_a = true, "model_friction"_a = false, "bandwidth_rad_per_s"_a = 0.0,
           "nominal_mass_kg"_a = py::none(), "nominal_yaw_inertia_kg_m2"_a = py::none(),
           "projection"_a = false, "projection_mass_kg"_a = py::none(),
           "projection_yaw_inertia_kg_m2"_a = py::none(),
           "Each matrix left None takes the paper's value: kp = diag(10, 8), gamma = I, P = I, "
           "E and F of the paper's disturbance, zero initial estimates. The projection boxes are "
           "[min, max] pairs.")
      .def(
          "regressor",
          [](const AdaptiveTorqueController& c, const Velocity& x2, const VelocityCommand& cmd) {
            return to_matrix(c.regressor(x2, cmd));
          },
          "velocity"_a, "cmd"_a, "The regressor Y(x2, dx2*/dt), 2x4 (zero columns beyond p).")
      .def(
          "rates",
          [](const AdaptiveTorqueController& c, const py::handle& y, const py::handle& e,
             const py::handle& theta_hat, const py::handle& tau_m_hat) {
            Vec4 th = Vec4::Zero(), th_dot;
            read_vector(theta_hat, "theta_hat", c.num_params(), th.data(), kMaxParams);
            const int q = c.params().q();
            Vec4 tm = Vec4::Zero(), tm_dot;
            read_vector(tau_m_hat, "tau_m_hat", q, tm.data());
            c.rates(matrix<Mat24>(y, "y", false), read_vector<2>(e, "e"), th, tm, th_dot, tm_dot);
            return py::make_tuple(to_array(th_dot.data(), 4), to_array(tm_dot.data(), q));
          },
          "y"_a, "e"_a, "theta_hat"_a, "tau_m_hat"_a,
          "rates(y, e, theta_hat, tau_m_hat) -> (theta_hat_dot, tau_m_hat_dot)\n\n"
          "The estimator rates (19) (projected when projection is on, which needs theta_hat) "
          "and (20) for a regressor Y (2x4), a velocity error e = x2 - x2* [m/s, rad/s] and the "
          "estimates, as a sampled-data loop uses them.")
      .def(
          "clamp_to_box",
          [](const AdaptiveTorqueController& c, const py::handle& theta_hat) {
            Vec4 th = Vec4::Zero();
            const int n =
                read_vector(theta_hat, "theta_hat", c.num_params(), th.data(), kMaxParams);
            c.clamp_to_box(th);
            return to_array(th.data(), n);
          },
          "theta_hat"_a,
          "With projection, theta_hat with M_hat and I_hat clamped into their boxes (after a "
          "discrete update such as an Euler step); without, theta_hat unchanged. A new array.")
      .def_property_readonly("num_params", &AdaptiveTorqueController::num_params,
                             "p: 2 (M, I), or 4 with friction (M, I, b_v, b_w).")
      .def_property_readonly("theta_hat0",
                             [](const AdaptiveTorqueController& c) {
                               return to_array(c.params().theta_hat0.data(), c.num_params());
                             })
      .def_property_readonly("tau_m_hat0",
                             [](const AdaptiveTorqueController& c) {
                               return to_array(c.params().tau_m_hat0.data(), c.params().q());
                             })
      .def_property_readonly(
          "kp", [](const AdaptiveTorqueController& c) { return to_matrix(c.kp()); },
          "K_p in use [N s/m, N m s] (from the bandwidth and nominals when given)")
      .def_property_readonly(
          "projection", [](const AdaptiveTorqueController& c) { return c.params().projection; })
      .def_property_readonly("adaptive",
                             [](const AdaptiveTorqueController& c) { return c.params().adaptive; });
}

void bind_robot(py::module_& m) {
  py::class_<RobotParams>(
      m, "Robot",
      "The differential-drive robot: reduced dynamics (6) and the wheel map (22). M [kg], I "
      "[kg m^2], wheel radius r [m], half track R [m] (centre to wheel), viscous friction b_v "
      "[N s/m], b_w [N m s]. Invalid values raise InvalidInput.")
      .def(py::init(
               [](double mass, double inertia, double r, double half_track, double bv, double bw) {
                 RobotParams p{mass, inertia, r, half_track, bv, bw};
                 p.validate("robot");
                 return p;
               }),
           "mass_kg"_a = 10.0, "yaw_inertia_kg_m2"_a = 5.0, "wheel_radius_m"_a = 0.1,
           "half_track_m"_a = 0.25, "friction_v_n_s_per_m"_a = 0.0, "friction_w_n_m_s"_a = 0.0)
      .def_readonly("mass_kg", &RobotParams::mass_kg)
      .def_readonly("yaw_inertia_kg_m2", &RobotParams::yaw_inertia_kg_m2)
      .def_readonly("wheel_radius_m", &RobotParams::wheel_radius_m)
      .def_readonly("half_track_m", &RobotParams::half_track_m)
      .def_readonly("friction_v_n_s_per_m", &RobotParams::friction_v_n_s_per_m)
      .def_readonly("friction_w_n_m_s", &RobotParams::friction_w_n_m_s)
      .def(
          "generalized",
          [](const RobotParams& p, const WheelTorques& w) {
            const Vec2 t = generalized_from_wheel_torques(p, w);
            return to_array(t.data(), 2);
          },
          "wheels"_a, "(22) inverse: WheelTorques [N m] -> (force [N], yaw torque [N m]).")
      .def(
          "saturate",
          [](const RobotParams& p, const py::handle& tau_bar, double limit_n_m) {
            // a negative limit flipped the torques' sign and NaN let them through
            if (!(limit_n_m >= 0.0))
              throw InvalidInput("limit_n_m", num(limit_n_m), "must be >= 0 (inf: unlimited)");
            Vec2 tb = read_vector<2>(tau_bar, "tau_bar");
            WheelTorques w;
            const bool sat = saturate_wheels(p, limit_n_m, tb, w);
            return py::make_tuple(sat, to_array(tb.data(), 2), w);
          },
          "tau_bar"_a, "limit_n_m"_a,
          "saturate(tau_bar, limit_n_m) -> (saturated, tau_bar, wheels): clamps each wheel "
          "torque to [-limit, limit] [N m]; when clamped, tau_bar is that of the clamped torques. "
          "A negative or NaN limit raises InvalidInput.")
      .def("__repr__", [](const RobotParams& p) {
        return "Robot(mass_kg=" + num(p.mass_kg) +
               ", yaw_inertia_kg_m2=" + num(p.yaw_inertia_kg_m2) +
               ", wheel_radius_m=" + num(p.wheel_radius_m) +
               ", half_track_m=" + num(p.half_track_m) + ")";
      });
}

void bind_disturbance(py::module_& m) {
  py::class_<Disturbance>(
      m, "Disturbance",
      "External disturbance (Assumption 2): tau_bar_d = tau_l + F tau_m [N, N m], "
      "tau_m = (A sin(omega t), A cos(omega t), c), tau_l = (g e^-t sin t, g e^-t^2). "
      "The paper's example by default; enabled=False gives zero.")
      .def(py::init([](bool enabled, double a, double omega, double c, double g) {
             DisturbanceParams p{enabled, a, omega, c, g};
             p.validate("disturbance");
             return Disturbance{p};
           }),
           "enabled"_a = true, "amplitude"_a = 1.0, "frequency_rad_per_s"_a = 3.0,
           "offset"_a = 10.0, "transient_gain"_a = 10.0)
      .def(
          "tau_m",
          [](const Disturbance& d, double t) {
            const Vec3 v = d.tau_m(t);
            return to_array(v.data(), 3);
          },
          "t_s"_a, "The internal-model state tau_m(t) (d tau_m/dt = E tau_m).")
      .def(
          "tau_l",
          [](const Disturbance& d, double t) {
            const Vec2 v = d.tau_l(t);
            return to_array(v.data(), 2);
          },
          "t_s"_a, "The square-integrable part tau_l(t).")
      .def_property_readonly("internal_model_e",
                             [](const Disturbance& d) { return to_matrix(d.p.internal_model_e()); })
      .def_property_readonly("internal_model_f", [](const Disturbance&) {
        return to_matrix(DisturbanceParams::internal_model_f());
      });
}

}  // namespace

void bind_step(py::module_& m) {
  bind_values(m);
  bind_reference(m);
  bind_velocity_controllers(m);
  bind_parking_controllers(m);
  bind_torque_controller(m);
  bind_robot(m);
  bind_disturbance(m);
}

}  // namespace nhtrack::python
