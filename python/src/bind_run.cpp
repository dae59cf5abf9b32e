// Scenarios, simulation and sweeps: the library's loaders, simulate() and run_sweep_streamed(), with the
// GIL released while they compute.
#include <yaml-cpp/yaml.h>

#include <cerrno>
#include <cstdlib>
#include <optional>
#include <regex>

#include "bindings.hpp"
#include "nhtrack/core/error.hpp"
#include "nhtrack/io/output.hpp"
#include "nhtrack/io/scenario_io.hpp"
#include "nhtrack/sim/simulator.hpp"
#include "nhtrack/sim/sweep.hpp"

namespace nhtrack::python {
namespace {

using namespace pybind11::literals;

// A scalar of scenario_to_yaml() as Python would read it: bool, int, float or str.
py::object scalar(const std::string& s) {
  if (s == "true") return py::bool_(true);
  if (s == "false") return py::bool_(false);
  static const std::regex integer("-?[0-9]+");
  if (std::regex_match(s, integer)) return py::int_(std::stoll(s));
  if (!s.empty()) {
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(s.c_str(), &end);
    if (end && *end == '\0' && errno == 0 && (std::isfinite(v) || s == "inf" || s == "-inf"))
      return py::float_(v);
  }
  return py::str(s);
}

py::object to_python(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Map: {
      py::dict d;
      for (auto it = n.begin(); it != n.end(); ++it)
        d[py::str(it->first.Scalar())] = to_python(it->second);
      return d;
    }
    case YAML::NodeType::Sequence: {
      py::list l;
      for (const auto& x : n) l.append(to_python(x));
      return l;
    }
    case YAML::NodeType::Scalar:
      return scalar(n.Scalar());
    default:
      return py::none();
  }
}

std::vector<Override> overrides(const std::vector<std::string>& sets) {
  std::vector<Override> ov;
  for (const auto& s : sets) ov.push_back(parse_override(s));
  return ov;
}

// trace.csv's column names
std::vector<std::string> column_names(int np, int q = 3) {
  std::string h = trace_csv_header(np, false, q);
  if (!h.empty() && h.back() == '\n') h.pop_back();
  std::vector<std::string> names;
  for (std::size_t a = 0, b; a <= h.size(); a = b + 1) {
    b = h.find(',', a);
    if (b == std::string::npos) b = h.size();
    names.push_back(h.substr(a, b - a));
  }
  return names;
}

// The trace as NumPy columns named like trace.csv's, straight from the rows.
py::dict trace_columns(const Trace& rows, int np, int q) {
  const std::vector<std::string> names = column_names(np, q);
  const int nc = trace_column_count(np, q);
  if (static_cast<int>(names.size()) != nc)
    throw std::logic_error("trace_csv_header and trace_column_count disagree");
  const auto n = static_cast<py::ssize_t>(rows.size());
  std::vector<py::array_t<double>> cols;
  std::vector<double*> data;
  for (int c = 0; c < nc; ++c) {
    cols.emplace_back(n);
    data.push_back(cols.back().mutable_data());
  }
  double v[trace_column_count(kMaxParams, 4)];
  for (py::ssize_t i = 0; i < n; ++i) {
    trace_row_values(rows[static_cast<std::size_t>(i)], np, v, q);
    for (int c = 0; c < nc; ++c) data[static_cast<std::size_t>(c)][i] = v[c];
  }
  py::dict d;
  for (int c = 0; c < nc; ++c)
    d[py::str(names[static_cast<std::size_t>(c)])] = cols[static_cast<std::size_t>(c)];
  return d;
}

py::tuple sweep(const Scenario& base, const std::vector<std::string>& vary, long runs,
                std::optional<std::uint64_t> seed, int threads) {
  const SweepPlan plan = plan_sweep(base, vary, runs, seed, threads);
  const std::size_t n = sweep_shard_runs(plan.options);
  const auto metric_names = sweep_metric_names();
  // the columns, filled as the rows stream in (no row is kept)
  std::vector<std::int64_t> run;
  std::vector<std::uint64_t> seeds;
  std::vector<std::vector<double>> values(plan.specs.size()), metrics(metric_names.size());
  std::vector<std::string> status, outcome, warnings, message;
  run.reserve(n), seeds.reserve(n);
  for (auto& v : values) v.reserve(n);
  for (auto& v : metrics) v.reserve(n);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  SweepTiming t;
  {
    py::gil_scoped_release release;
    t = run_sweep_streamed(base, plan.specs, plan.options, [&](SweepRow&& row) {
      run.push_back(row.run);
      seeds.push_back(row.seed);
      for (std::size_t j = 0; j < values.size(); ++j) values[j].push_back(row.values[j]);
      // runs.csv leaves the metrics of a run rejected as bad input empty
      const bool invalid = row.status == "invalid_input";
      const std::vector<double> mv =
          invalid ? std::vector<double>() : sweep_metric_values(row.summary);
      for (std::size_t j = 0; j < metrics.size(); ++j) metrics[j].push_back(invalid ? nan : mv[j]);
      status.push_back(std::move(row.status));
      outcome.push_back(std::move(row.outcome));
      warnings.push_back(std::move(row.warnings));
      message.push_back(std::move(row.message));
    });
  }
  auto array = [](const auto& v) {
    using T = typename std::decay_t<decltype(v)>::value_type;
    py::array_t<T> a(static_cast<py::ssize_t>(v.size()));
    std::copy(v.begin(), v.end(), a.mutable_data());
    return a;
  };
  auto list = [](const std::vector<std::string>& v) {
    py::list l;
    for (const auto& x : v) l.append(x);
    return l;
  };
  py::dict cols;
  cols["run"] = array(run);
  cols["seed"] = array(seeds);
  for (std::size_t j = 0; j < plan.specs.size(); ++j) cols[py::str(plan.specs[j].key)] = array(values[j]);
  cols["status"] = list(status);
  cols["outcome"] = list(outcome);
  cols["warnings"] = list(warnings);
  for (std::size_t j = 0; j < metrics.size(); ++j) cols[py::str(metric_names[j])] = array(metrics[j]);
  cols["message"] = list(message);
  py::list notes;
  for (const auto& w : plan.warnings) notes.append(w);
  return py::make_tuple(cols, notes, t.wall_time_s, t.threads);
}

}  // namespace

void bind_run(py::module_& m) {
  py::class_<Scenario>(
      m, "Scenario",
      "Every setting of one simulation (docs/scenarios.md). Made by nhtrack.load(); its parts "
      "give the step API's objects with the same parameters: reference(), "
      "velocity_controller(), torque_controller(), robot(), disturbance().")
      .def_readonly("name", &Scenario::name)
      .def_readonly("duration_s", &Scenario::duration_s)
      .def_readonly("output_dt_s", &Scenario::output_dt_s)
      .def("to_yaml", &scenario_to_yaml,
           "The effective scenario as YAML (what `nhtrack show` prints); loading it gives the "
           "same scenario.")
      .def(
          "to_dict", [](const Scenario& sc) { return to_python(YAML::Load(scenario_to_yaml(sc))); },
          "The effective scenario as nested dicts, the keys of to_yaml().")
      .def("number", &scenario_number, "key"_a,
           "The value of a numeric field by dotted key, e.g. 'robot.mass_kg'.")
      .def(
          "reference", [](const Scenario& sc) { return sc.build_reference(); },
          "The scenario's reference, of any type (line, circle, garage, parallel_parking, "
          "fixed_pose, piecewise, expression, samples, waypoints, maneuver), for "
          "Reference.sample(t).")
      .def(
          "velocity_controller",
          [](const Scenario& sc) { return sc.velocity_controller.build(sc.build_reference()); },
          "The scenario's velocity controller: a PaperVelocityController, "
          "KanayamaVelocityController, PolarVelocityController, or a HandoverVelocityController "
          "with final_approach: polar.")
      .def(
          "torque_controller",
          [](const Scenario& sc) {
            // with the robot's geometry, which wheel friction and the robust options need
            return AdaptiveTorqueController(sc.effective_torque_controller());
          },
          "The scenario's AdaptiveTorqueController, with the robot's wheel radius and half "
          "track and its `auto` settings derived (its theta_hat0, tau_m_hat0 are the initial "
          "estimates).")
      .def(
          "robot", [](const Scenario& sc) { return sc.robot; },
          "The plant's true Robot parameters.")
      .def(
          "disturbance", [](const Scenario& sc) { return Disturbance{sc.disturbance}; },
          "The scenario's Disturbance.")
      .def("__repr__", [](const Scenario& sc) {
        return "<nhtrack.Scenario '" + sc.name + "': reference " + to_string(sc.reference.kind) +
               ", controller " + to_string(sc.velocity_controller.kind) + ", " +
               format_number(sc.duration_s) + " s>";
      });

  m.def(
      "_load",
      [](const std::string& name_or_path, const std::vector<std::string>& sets,
         const std::string& plant) {
        std::vector<std::string> notes;
        const Scenario sc = load_scenario(name_or_path, overrides(sets), plant,
                                          [&](const std::string& n) { notes.push_back(n); });
        return py::make_tuple(sc, notes);
      },
      "name_or_path"_a, "sets"_a, "plant"_a);
  m.def(
      "_with_overrides",
      [](const Scenario& base, const std::vector<std::string>& sets, const std::string& plant) {
        std::vector<std::string> notes;
        const Scenario sc = with_overrides(base, overrides(sets), plant,
                                           [&](const std::string& n) { notes.push_back(n); });
        return py::make_tuple(sc, notes);
      },
      "scenario"_a, "sets"_a, "plant"_a);
  m.def(
      "_load_text",
      [](const std::string& text, const std::string& source) {
        return load_scenario_text(text, source);
      },
      "text"_a, "source"_a);
  m.def(
      "_simulate",
      [](const Scenario& sc, bool trace) {
        SimResult r;
        {
          py::gil_scoped_release release;
          r = simulate(sc, SimOptions{trace});
        }
        py::object tr =
            trace ? py::object(trace_columns(r.trace, r.summary.num_params, r.summary.internal_model_size)) : py::none();
        return py::make_tuple(summary_json(r.summary), tr, outcome_line(r.summary));
      },
      "scenario"_a, "trace"_a);
  m.def("_sweep", &sweep, "scenario"_a, "vary"_a, "runs"_a, "seed"_a, "threads"_a);
  m.def("scenarios", &builtin_scenario_names, "The names of the built-in scenarios.");
  m.def("scenario_dir", &builtin_scenario_dir,
        "The directory the built-in scenarios are read from ('' if none was found).");
  m.def("have_mujoco", &have_mujoco, "Whether this build includes the MuJoCo plant.");
  m.def("_set_program_prefix", &set_program_prefix, "prefix"_a);
  m.def("trace_columns", &column_names, "num_params"_a = 2, "internal_model_size"_a = 3,
        "The names of trace.csv's columns (units in the names), as Result.trace's keys; "
        "num_params is 2, or 4 with friction estimates; internal_model_size q (the size of "
        "torque_controller.e, the paper's 3) adds tau_m_hat_3 when it is 4.");
}

}  // namespace nhtrack::python
