// The nhtrack Python module (_nhtrack): a thin pybind11 layer over the C++ library. Every
// computation is the library's; this code only converts arguments and results.
#pragma once

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <string>

namespace nhtrack::python {

namespace py = pybind11;

// The step API: poses, references, controllers, the robot model and the disturbance.
void bind_step(py::module_& m);
// Scenarios, simulate(), sweep() and the built-ins.
void bind_run(py::module_& m);
// nhtrack.Plant (one's own loop around the library's plant, actuators and sensors), write_run.
void bind_plant(py::module_& m);
// nhtrack.Controller: the object a robot's loop calls (include/nhtrack/controller.hpp).
void bind_controller(py::module_& m);

// A new 1-D NumPy float64 array of n doubles copied from v, made with NumPy's C API directly
// (py::array_t's constructor costs several times more, which a step call would notice).
inline py::array_t<double> to_array(const double* v, py::ssize_t n) {
  auto& api = py::detail::npy_api::get();
  Py_intptr_t dims[1] = {n};
  PyObject* a = api.PyArray_NewFromDescr_(
      api.PyArray_Type_, api.PyArray_DescrFromType_(py::detail::npy_api::NPY_DOUBLE_), 1, dims,
      nullptr, nullptr, 0, nullptr);
  if (!a) throw py::error_already_set();
  std::copy(v, v + n, reinterpret_cast<double*>(py::detail::array_proxy(a)->data));
  return py::reinterpret_steal<py::array_t<double>>(a);
}

}  // namespace nhtrack::python
