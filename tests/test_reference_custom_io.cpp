// The expression, samples and waypoints references through scenario files (issue 9): bad
// input with exact messages and locations, show round trips, type changes, tracking and the
// agreement of one curve given three ways; reference.csv.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "nhtrack/core/error.hpp"
#include "nhtrack/io/output.hpp"
#include "nhtrack/io/reference_output.hpp"
#include "nhtrack/io/scenario_io.hpp"
#include "nhtrack/sim/simulator.hpp"
#include "test_util.hpp"

using namespace nhtrack;
namespace fs = std::filesystem;

namespace {


const std::string kStart =
    "name: t\n"
    "duration_s: 10\n"
    "initial_state: {x_m: 0, y_m: 0, theta_rad: 0, v_m_per_s: 0, w_rad_per_s: 0}\n";

// loads kStart + text as the file tests/data/s.yaml (so relative CSV paths are in tests/data)
Scenario load(const std::string& text, std::vector<Override> ov = {}) {
  return load_scenario_text(kStart + text, test::test_data("s.yaml"), ov);
}

std::string error_of(const std::string& text, std::vector<Override> ov = {}) {
  return test::invalid_input_of([&] { load(text, ov); });
}

std::string samples_error(const std::string& file) {
  const std::string msg = error_of("reference: {type: samples, file: " + file + "}\n");
  const std::string dir = test::test_data("");
  return msg.rfind(dir, 0) == 0 ? msg.substr(dir.size()) : msg;  // FILE relative to tests/data
}

double final_position_error(const SimResult& r) {
  return std::hypot(r.summary.final_error.x_e, r.summary.final_error.y_e);
}

}  // namespace

TEST(CustomReferenceIo, ExpressionErrorsAreLocatedInTheFile) {
  EXPECT_EQ(error_of("reference: {type: expression, x: 2*sinn(t/2), y: sin(t)}\n"),
            test::test_data("s.yaml") +
                ":4:34: reference.x: 2*sinn(t/2): unknown function 'sinn' at "
                "column 3 (did you mean 'sin'?)");
  EXPECT_EQ(error_of("reference: {type: expression, x: 2*sin(t/2), y: sin(t}\n"),
            test::test_data("s.yaml") +
                ":4:49: reference.y: sin(t: syntax error at column 6: missing "
                "parenthesis");
  EXPECT_EQ(error_of("reference: {type: expression, x: cos(t), y: 0}\n"),
            test::test_data("s.yaml") +
                ":4:12: reference: x = cos(t), y = 0: the speed |dp/dt| is below "
                "1e-9 m/s at t = 0 s, so the heading is undefined there; a stop "
                "belongs in a piecewise reference, as a hold piece");
  EXPECT_EQ(error_of("reference: {type: expression, x: t}\n"),
            test::test_data("s.yaml") + ":4:12: reference.y: (missing): is required when type is expression");
  EXPECT_EQ(error_of("reference: {type: expression, x: a*t, y: t, parameters: {a: two}}\n"),
            test::test_data("s.yaml") +
                ":4:61: reference.parameters.a: two: must be a number (digits, or "
                "a product/quotient with pi)");
}

TEST(CustomReferenceIo, SamplesErrorsUseTheCsvsOwnLineAndColumn) {
  EXPECT_EQ(samples_error("bad_t.csv"),
            "bad_t.csv:5:1: t_s: 0.05: must be greater than the previous row's 0.1 (t strictly "
            "increasing)");
  EXPECT_EQ(samples_error("bad_nan.csv"), "bad_nan.csv:6:5: x_m: nan: must be finite");
  // a blank line between rows is refused at its own line; blank lines at the end are not
  EXPECT_EQ(samples_error("bad_blank_row.csv"), "bad_blank_row.csv:4:1: row: (empty line): rows must not be empty");
  EXPECT_EQ(samples_error("bad_missing.csv"),
            "bad_missing.csv:1:1: header: t_s,x_m: has no column y_m (required: t_s, x_m, y_m; "
            "optional: theta_rad, v_m_per_s, w_rad_per_s)");
  EXPECT_EQ(samples_error("bad_unknown.csv"),
            "bad_unknown.csv:1:13: header: theta: unknown column (did you mean 'theta_rad'?)");
  EXPECT_EQ(samples_error("bad_fields.csv"),
            "bad_fields.csv:4:45: row: 4 fields: must have 3 fields, like the header");
  EXPECT_EQ(samples_error("too_few.csv"),
            "too_few.csv:5:1: rows: 4: a quintic spline needs at least 6 rows");
  EXPECT_EQ(samples_error("zero_speed.csv"),
            "zero_speed.csv:2:1: t_s: 0: the spline's speed falls below 1e-9 m/s near t = 0 s, "
            "where the heading is undefined; mark a cusp with theta_rad or v_m_per_s, or hold in "
            "a piecewise reference");
  const std::string heading = samples_error("bad_heading.csv");
  EXPECT_EQ(heading.substr(0, 96),
            "bad_heading.csv:8:60: theta_rad: 0.8682019476806335: differs from the spline's "
            "heading 0.7682019")
      << heading;
  EXPECT_NE(heading.find("more than max_heading_mismatch_rad = 0.01: the samples are not a path "
                         "a differential drive can follow"),
            std::string::npos)
      << heading;
  // a missing file is reported at the file: key
  EXPECT_EQ(error_of("reference: {type: samples, file: nope.csv}\n"),
            test::test_data("s.yaml") + ":4:34: reference.file: " + test::test_data("nope.csv") +
                ": cannot read file (missing or not a regular file)");
}

TEST(CustomReferenceIo, WaypointsErrors) {
  EXPECT_EQ(error_of("reference: {type: waypoints, points: [[0, 0]]}\n"),
            test::test_data("s.yaml") + ":4:38: reference.points: 1 points: must list at least 2 waypoints");
  EXPECT_EQ(error_of("reference: {type: waypoints, points: [[0, 0], [1, 1], [1, 1]]}\n"),
            test::test_data("s.yaml") +
                ":4:55: reference.points[2]: [1, 1]: repeats the previous waypoint; "
                "consecutive waypoints must be more than 1e-9 m apart");
  EXPECT_EQ(
      error_of("reference: {type: waypoints, points: [[0, 0], [1, 1]], max_accel_m_per_s2: 0}\n"),
      test::test_data("s.yaml") + ":4:76: reference.max_accel_m_per_s2: 0: must be finite, from 1e-06 to 1e+06");
  EXPECT_EQ(error_of("reference: {type: waypoints, points: [[0, 0], [1, 1]], direction: back}\n"),
            test::test_data("s.yaml") + ":4:67: reference.direction: back: must be one of forward, reverse");
}

TEST(CustomReferenceIo, ChangingTheTypeDoesNotDropKeysSilently) {
  const std::string circle =
      "reference: {type: circle, center_x_m: 1, radius_m: 3, speed_m_per_s: 2}\n";
  EXPECT_EQ(error_of(circle, {{"reference.type", "line"}}),
            "--set reference.type=line: reference.type: line: changes the type from circle, but "
            "center_x_m, radius_m were set for circle and do not belong to line; write the whole "
            "reference anew in the file, or leave them out");
  // keys the new type also has carry over
  const Scenario sc =
      load("reference: {type: line, speed_m_per_s: 2}\n", {{"reference.type", "circle"}});
  EXPECT_EQ(sc.reference.kind, ReferenceKind::kCircle);
  EXPECT_DOUBLE_EQ(sc.reference.circle.speed_m_per_s, 2.0);
  // a type with only its type key can change freely, and the new keys can follow
  const Scenario g =
      load("reference: {type: garage}\n",
           {{"reference.type", "expression"}, {"reference.x", "t"}, {"reference.y", "0.5*t"}});
  EXPECT_EQ(g.reference.kind, ReferenceKind::kExpression);
  EXPECT_NEAR(g.reference.build().sample(2.0).y, 1.0, 1e-15);
}

TEST(CustomReferenceIo, ShowOutputLoadsBackIdentically) {
  std::vector<std::string> texts;
  texts.push_back(scenario_to_yaml(
      load("reference: {type: expression, x: a*cos(t/2), y: -a*sin(t/2), parameters: {a: 3}, "
           "reverse: true}\n")));
  texts.push_back(
      scenario_to_yaml(load("reference: {type: samples, file: cusp_v.csv, columns: robot, "
                            "max_speed_mismatch_m_per_s: 0.02}\n",
                            {{"duration_s", "2"}})));  // it ends at -3.7 m/s: not past its end
  texts.push_back(
      scenario_to_yaml(load("reference: {type: waypoints, points: [[0, 0, 3.5], [3, 1], [4, 4, "
                            "4.4]], direction: reverse, "
                            "max_speed_m_per_s: 0.7}\n")));
  // one of each inside piecewise: a line, an expression, samples with a cusp, waypoints
  const Scenario pw = load(
      "reference:\n"
      "  type: piecewise\n"
      "  pieces:\n"
      "    - {type: line, duration_s: 1, x0_m: 1, y0_m: -1, heading_rad: 2.158798930342464, "
      "speed_m_per_s: 0}\n"
      "    - {type: samples, file: cusp_on_row.csv}\n"
      "    - {type: expression, duration_s: 2, x: 1 + 2*t, y: 1 + 3*t + t^2, reverse: true}\n"
      "    - {type: waypoints, points: [[5, 11, 4.434089321379578], [7, 18]], direction: "
      "reverse}\n");
  ASSERT_EQ(pw.reference.pieces.size(), 6u);  // line, 2 stretches, expression, waypoints, hold
  texts.push_back(scenario_to_yaml(pw));
  for (const auto& t : texts) {
    const Scenario back = load_scenario_text(t, "show.yaml");
    EXPECT_EQ(scenario_to_yaml(back), t);
  }
}

TEST(CustomReferenceIo, PiecesRunInTheirLocalTime) {
  // a line for 2 s, then an expression that continues from its end pose
  const Scenario sc = load(
      "reference:\n"
      "  type: piecewise\n"
      "  pieces:\n"
      "    - {type: line, duration_s: 2, x0_m: 0, y0_m: 0, heading_rad: 0, speed_m_per_s: 1}\n"
      "    - {type: expression, x: 2 + t, y: 0.25*t^2}\n");
  const Reference r = sc.reference.build();
  ASSERT_EQ(r.num_pieces(), 2u);
  const ReferenceSample s = r.sample(3.0);
  EXPECT_NEAR(s.x, 3.0, 1e-15);
  EXPECT_NEAR(s.y, 0.25, 1e-15);
  EXPECT_NEAR(s.theta, std::atan(0.5), 1e-15);
  EXPECT_TRUE(std::isinf(r.rest_time_s()));
  // waypoints and samples end at rest: a hold follows, so the reference rests
  const Scenario w = test::builtin("waypoints_loop");
  const Reference rw = w.reference.build();
  EXPECT_DOUBLE_EQ(rw.rest_time_s(), rw.piece_start(1));
  EXPECT_NEAR(rw.sample(rw.rest_time_s() + 5).x, 0.0, 1e-9);
}

TEST(CustomReferenceIo, FigureEightTracking) {
  // kinematic loop: exponential convergence from 0.5 m and 0.3 rad off
  const SimResult k =
      simulate(load_scenario_file(test::scenario_path("figure_eight"),
                                  std::vector<Override>{{"plant_mode", "kinematic"}}),
               {false});
  ASSERT_EQ(k.summary.status, Status::kOk) << k.summary.message;
  std::printf("figure_eight kinematic: final position error %.3e m, heading %.3e rad\n",
              final_position_error(k), k.summary.final_error.theta_e);
  EXPECT_LE(final_position_error(k), 1e-5);
  // the full adaptive loop, default gains, the paper's disturbance
  const SimResult d = simulate(test::builtin("figure_eight"), {false});
  ASSERT_EQ(d.summary.status, Status::kOk) << d.summary.message;
  std::printf(
      "figure_eight dynamic: final position error %.3e m, max |x_e|, |y_e| last 5 s "
      "%.3e, %.3e m\n",
      final_position_error(d), d.summary.max_abs_error_last_5s.x_e,
      d.summary.max_abs_error_last_5s.y_e);
  // the adaptive loop converges slowly (as on the circle): 0.5 m at the start, a few cm at 60 s
  EXPECT_LE(final_position_error(d), 0.05);
  EXPECT_LE(std::abs(d.summary.final_error.theta_e), 0.05);
  // the waypoints loop converges onto its rest pose
  const SimResult w = simulate(test::builtin("waypoints_loop"), {false});
  ASSERT_EQ(w.summary.status, Status::kOk) << w.summary.message;
  std::printf("waypoints_loop dynamic: final position error %.3e m\n", final_position_error(w));
  EXPECT_LE(final_position_error(w), 0.05);
}

TEST(CustomReferenceIo, OneCurveThreeWaysGivesTheSameRun) {
  for (const char* mode : {"kinematic", "dynamic"}) {
    const std::vector<Override> ov = {{"plant_mode", mode}};
    const Scenario e = load_scenario_file(test::scenario_path("figure_eight"), ov);
    // the same curve as samples at 20 Hz
    Scenario s = e;
    apply_overrides(
        s, std::vector<Override>{
               {"reference", "{type: samples, file: " + test::test_data("figure_eight_20hz.csv") + "}"}});
    // and as the reference columns of the expression run's trace.csv
    const SimResult re = simulate(e);
    const fs::path trace =
        fs::temp_directory_path() / ("nhtrack_fig8_trace_" + std::string(mode) + ".csv");
    {
      std::ofstream out(trace);
      out << trace_csv(re.trace, 2);
    }
    Scenario t = e;
    apply_overrides(
        t, std::vector<Override>{
               {"reference", "{type: samples, file: " + trace.string() + ", columns: reference}"}});
    const SimResult rs = simulate(s, {false}), rt = simulate(t, {false});
    fs::remove(trace);
    const double a = final_position_error(re), b = final_position_error(rs),
                 c = final_position_error(rt);
    std::printf(
        "figure_eight %s: final position error expression %.3e, samples %.3e, trace "
        "%.3e m\n",
        mode, a, b, c);
    EXPECT_LE(std::abs(a - b), 1e-4);
    EXPECT_LE(std::abs(a - c), 1e-4);
    for (std::size_t i = 0; i < 3; ++i) {
      EXPECT_NEAR(re.summary.final_state[i], rs.summary.final_state[i], 1e-4) << mode << i;
      EXPECT_NEAR(re.summary.final_state[i], rt.summary.final_state[i], 1e-4) << mode << i;
    }
  }
}

TEST(CustomReferenceIo, ARobotTraceLoadsAsSamples) {
  // the robot columns of a dynamic run: it starts at rest (v = 0 on the first row)
  const SimResult r = simulate(test::builtin("figure_eight"));
  const fs::path trace = fs::temp_directory_path() / "nhtrack_fig8_robot_trace.csv";
  {
    std::ofstream out(trace);
    out << trace_csv(r.trace, 2);
  }
  SamplesSpec spec;
  spec.file = trace.string();
  const auto c = SampledCurve::load(spec);
  fs::remove(trace);
  std::printf(
      "robot trace: %zu rows, %zu stretches, max mismatch heading %.2e rad, v %.2e m/s, "
      "w %.2e rad/s\n",
      c->fit_report().rows, c->num_parts(), c->fit_report().max_heading_mismatch_rad,
      c->fit_report().max_speed_mismatch_m_per_s, c->fit_report().max_turn_rate_mismatch_rad_per_s);
  const Reference ref = Reference::samples(c);
  EXPECT_EQ(ref.sample(0.0).v, 0.0);  // at rest on the first row
  EXPECT_NEAR(ref.sample(30.0, ref.piece_at(30.0)).x, r.trace[3000].pose.x, 1e-9);
}

TEST(CustomReferenceIo, ReferenceCsv) {
  const Reference r = test::builtin("waypoints_loop").reference.build();
  const std::string csv = reference_csv(r, 40.0, 0.5);
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line,
            "t_s,x_m,y_m,theta_rad,v_m_per_s,w_rad_per_s,v_dot_m_per_s2,w_dot_rad_per_s2,"
            "curvature_per_m");
  int rows = 0;
  while (std::getline(in, line)) {
    ++rows;
    EXPECT_EQ(line.find("nan"), std::string::npos) << line;
    EXPECT_EQ(line.find("inf"), std::string::npos) << line;
  }
  EXPECT_EQ(rows, 81);
  // the first row is at rest: curvature written as 0; a moving row: w/v
  std::istringstream again(csv);
  std::getline(again, line);
  std::getline(again, line);
  EXPECT_EQ(line.substr(line.rfind(',') + 1), "0");
  const ReferenceSample s = r.sample(10.0);
  const std::string row10 = csv.substr(
      csv.find("\n10,") + 1, csv.find('\n', csv.find("\n10,") + 1) - csv.find("\n10,") - 1);
  EXPECT_EQ(row10.substr(row10.rfind(',') + 1), format_number(s.w / s.v));
  EXPECT_EQ(row10.substr(0, row10.find(',', 3)), "10," + format_number(s.x));
  EXPECT_THROW(reference_csv(r, 0.0, 0.5), InvalidInput);
}

TEST(CustomReferenceIo, ParametersCanBeVariedLikeAnyNumber) {
  // as a sweep does: read the number, override it, and the curve is compiled afresh
  Scenario sc =
      load("reference: {type: expression, x: a*sin(t/a), y: sin(t), parameters: {a: 2}}\n");
  EXPECT_DOUBLE_EQ(scenario_number(sc, "reference.parameters.a"), 2.0);
  apply_overrides(sc, std::vector<Override>{{"reference.parameters.a", "4"}});
  EXPECT_DOUBLE_EQ(scenario_number(sc, "reference.parameters.a"), 4.0);
  EXPECT_NEAR(sc.reference.build().sample(1.0).x, 4 * std::sin(0.25), 1e-15);
  // a programmatic change of the fields is seen by build() too
  sc.reference.expression.parameters[0].second = 8.0;
  EXPECT_NEAR(sc.reference.build().sample(1.0).x, 8 * std::sin(0.125), 1e-15);
}
