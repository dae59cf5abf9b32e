// Module entry point and the InvalidInput exception.
#include "bindings.hpp"
#include "casters.hpp"
#include "fast.hpp"
#include "nhtrack/core/error.hpp"

namespace nhtrack::python {
namespace {
PyObject* g_invalid_input = nullptr;  // the exception class, alive as long as the module
}  // namespace

namespace {
// A message's text as str: bytes that are not UTF-8 (a scenario file's, echoed in the message)
// become \xNN escapes, not a UnicodeDecodeError in place of the InvalidInput
py::str text(const std::string& s) {
  PyObject* o = PyUnicode_DecodeUTF8(s.data(), static_cast<Py_ssize_t>(s.size()), "backslashreplace");
  if (!o) throw py::error_already_set();
  return py::reinterpret_steal<py::str>(o);
}
}  // namespace

void set_invalid_input(const InvalidInput& e) {
  py::object err = py::reinterpret_borrow<py::object>(g_invalid_input)(text(e.what()));
  err.attr("field") = text(e.field());
  err.attr("value") = text(e.value());
  err.attr("rule") = text(e.rule());
  err.attr("file") = text(e.where().file);
  err.attr("line") = e.where().line;
  err.attr("column") = e.where().column;
  PyErr_SetObject(g_invalid_input, err.ptr());
}

namespace {

void bind_errors(py::module_& m) {
  static py::exception<InvalidInput> exc(m, "InvalidInput", PyExc_ValueError);
  g_invalid_input = exc.ptr();
  exc.attr("__doc__") =
      "Bad input: a scenario, an override, a parameter or an argument.\n\n"
      "str(e) is exactly the message the nhtrack command prints, "
      "'FILE:LINE:COL: FIELD: VALUE: RULE' (without the location when there is none).\n"
      "Attributes: field (dotted name), value (as text), rule (what is wrong), file, line and "
      "column (empty or 0 when unknown).";
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InvalidInput& e) {
      set_invalid_input(e);
    }
  });
}

}  // namespace
}  // namespace nhtrack::python

PYBIND11_MODULE(_nhtrack, m) {
  m.doc() =
      "Compiled core of the nhtrack package (import nhtrack, not this module). Bindings of "
      "the C++ library: scenarios, simulation, sweeps and the step API.";
  nhtrack::python::bind_errors(m);
  nhtrack::python::make_value_types(m);
  nhtrack::python::bind_step(m);
  nhtrack::python::bind_run(m);
  nhtrack::python::bind_plant(m);
  nhtrack::python::bind_controller(m);
  nhtrack::python::bind_fast_methods(m);
}
