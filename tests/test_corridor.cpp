// Corridor and swing (issue 18): the distance to the planned path while the reference moves
// and the heading excursion after the stop, against closed forms and an independent
// computation from the trace.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "../src/sim/path_corridor.hpp"
#include "nhtrack/io/output.hpp"
#include "nhtrack/io/scenario_io.hpp"
#include "nhtrack/sim/simulator.hpp"
#include "test_util.hpp"

namespace nhtrack {
namespace {

using nhtrack::test::kInf;

// straight 2 m along x in 4 s, then a hold at (2, 0, 0)
Reference line_then_hold() {
  return Reference({Piece{LinePrimitive{0, 0, 0, 0.5}, 4.0}, Piece{HoldPrimitive{2, 0, 0}, kInf}});
}

// distance from (x, y) to the segment [(0, 0), (2, 0)]
double segment_distance(double x, double y) {
  const double u = std::clamp(x, 0.0, 2.0);
  return std::hypot(x - u, y);
}

TEST(PathCorridor, DistanceToAStraightPathIsTheClosedForm) {
  detail::PathCorridor c(line_then_hold());
  ASSERT_TRUE(c.stops());
  EXPECT_NEAR(c.distance(1.0, 0.3), 0.3, 1e-12);
  EXPECT_NEAR(c.distance(1.0, -0.7), 0.7, 1e-12);
  EXPECT_NEAR(c.distance(3.0, 0.4), std::hypot(1.0, 0.4), 1e-12);  // beyond the end
  EXPECT_NEAR(c.distance(-1.0, 0.0), 1.0, 1e-12);                 // before the start
  EXPECT_NEAR(c.distance(0.37, 0.0), 0.0, 1e-12);                 // on the path
}

TEST(PathCorridor, ArcChordsAreWithinTheStatedBound) {
  // a half circle of radius 1 at 0.5 m/s (2 pi s), then a hold at its end pose: from the
  // centre every vertex is at 1 m and the nearest points are chord midpoints, at
  // cos(A / (2 N)) with A = pi the angle spanned and N = ceil(2 pi / 1 ms) segments
  const ArcPrimitive arc{0, 0, 1.0, 0.5, true, 0.0};
  const double t_arc = kPi / 0.5;
  const ReferenceSample end = sample_primitive(arc, t_arc);
  const Reference ref({Piece{arc, t_arc}, Piece{HoldPrimitive{end.x, end.y, end.theta}, kInf}});
  detail::PathCorridor c(ref);
  const double n = std::ceil(t_arc / 1e-3);
  const double d = c.distance(0.0, 0.0);
  EXPECT_NEAR(d, std::cos(kPi / (2.0 * n)), 1e-12);
  // the header's bound: 1 - kappa (v h)^2 / 8 <= d <= 1
  EXPECT_LE(d, 1.0);
  EXPECT_GE(d, 1.0 - std::pow(0.5 * 1e-3, 2) / 8.0 - 1e-12);
  // a point outside, 2 m from the centre at the middle of the arc: 1 m from the path
  const ReferenceSample mid = sample_primitive(arc, 0.5 * t_arc);
  EXPECT_NEAR(c.distance(2 * mid.x, 2 * mid.y), 1.0, 1e-9);
}

TEST(PathCorridor, NeverStoppingReferenceHasNoCorridor) {
  detail::PathCorridor c(Reference::line(LinePrimitive{0, 0, 0, 1.0}));
  EXPECT_FALSE(c.stops());
  c.add(0.0, 1.0, 1.0, 1.0);
  EXPECT_TRUE(std::isnan(c.max_path_distance_m()));
  EXPECT_TRUE(std::isnan(c.max_heading_excursion_rad()));
}

Scenario offset_run(double rate_hz) {
  Scenario sc;
  sc.name = "corridor";
  sc.reference.kind = ReferenceKind::kPiecewise;
  sc.reference.pieces = {Piece{LinePrimitive{0, 0, 0, 0.5}, 4.0}, Piece{HoldPrimitive{2, 0, 0}, 0}};
  sc.duration_s = 12.0;
  sc.initial_state = {-0.1, 0.25, 0.4, 0.0, 0.0};
  sc.control.rate_hz = rate_hz;
  return sc;
}

// the corridor and swing recomputed from the trace, with the segment's closed-form distance
void expect_matches_trace(const Scenario& sc) {
  const SimResult r = simulate(sc);
  double corridor = 0.0, swing = 0.0;
  for (const TraceRow& row : r.trace) {
    if (row.t <= 4.0 + 1e-12) corridor = std::max(corridor, segment_distance(row.pose.x, row.pose.y));
    if (row.t >= 4.0 - 1e-12) swing = std::max(swing, std::abs(wrap_angle(row.pose.theta)));
  }
  EXPECT_GT(corridor, 0.25);  // the start is 0.25 m off the path
  EXPECT_GT(swing, 0.0);
  EXPECT_NEAR(r.summary.corridor_max_path_distance_m, corridor, 1e-12);
  EXPECT_NEAR(r.summary.swing_max_heading_excursion_rad, swing, 1e-12);
  // off by default: no warning
  for (const RunWarning& w : r.summary.warnings) {
    EXPECT_NE(w.code, "left_corridor");
    EXPECT_NE(w.code, "swing");
  }
}

TEST(Corridor, ContinuousRunMatchesTheTrace) { expect_matches_trace(offset_run(0.0)); }
TEST(Corridor, SampledRunMatchesTheTrace) { expect_matches_trace(offset_run(200.0)); }

bool has_warning(const Summary& s, const std::string& code) {
  for (const RunWarning& w : s.warnings)
    if (w.code == code) return true;
  return false;
}

TEST(Corridor, WarningsAboveTheGoalsTolerances) {
  Scenario sc = offset_run(0.0);
  const Summary base = simulate(sc, {false}).summary;
  const double c = base.corridor_max_path_distance_m, w = base.swing_max_heading_excursion_rad;
  sc.goal.corridor_m = 0.99 * c;
  sc.goal.max_swing_rad = 1.01 * w;
  Summary s = simulate(sc, {false}).summary;
  EXPECT_TRUE(has_warning(s, "left_corridor"));
  EXPECT_FALSE(has_warning(s, "swing"));
  sc.goal.corridor_m = 1.01 * c;
  sc.goal.max_swing_rad = 0.99 * w;
  s = simulate(sc, {false}).summary;
  EXPECT_FALSE(has_warning(s, "left_corridor"));
  EXPECT_TRUE(has_warning(s, "swing"));
  const std::string j = summary_json(s);
  EXPECT_NE(j.find("\"max_path_distance_m\": "), std::string::npos);
  EXPECT_EQ(j.find("\"max_path_distance_m\": null"), std::string::npos);
}

TEST(Corridor, NullWhenTheReferenceNeverStops) {
  Scenario sc = test::builtin("line");
  sc.duration_s = 2.0;
  sc.goal.corridor_m = 1e-9;  // set, but not judged: the line never stops
  sc.goal.max_swing_rad = 1e-9;
  const Summary s = simulate(sc, {false}).summary;
  EXPECT_FALSE(has_warning(s, "left_corridor"));
  EXPECT_FALSE(has_warning(s, "swing"));
  const std::string j = summary_json(s);
  EXPECT_NE(j.find("\"max_path_distance_m\": null"), std::string::npos);
  EXPECT_NE(j.find("\"max_heading_excursion_rad\": null"), std::string::npos);
}

const char* kMinimal =
    "duration_s: 5\n"
    "reference: {type: circle}\n"
    "initial_state: {x_m: 0, y_m: 0, theta_rad: 0, v_m_per_s: 0, w_rad_per_s: 0}\n";

TEST(Corridor, GoalKeysReadShowAndRoundTrip) {
  const Scenario off = load_scenario_text(kMinimal, "s.yaml");
  EXPECT_TRUE(std::isnan(off.goal.corridor_m));
  const std::string y = scenario_to_yaml(off);
  EXPECT_NE(y.find("corridor_m: ~"), std::string::npos);
  EXPECT_NE(y.find("max_swing_rad: ~"), std::string::npos);
  EXPECT_TRUE(std::isnan(load_scenario_text(y, "shown.yaml").goal.max_swing_rad));
  const std::vector<Override> ov = {parse_override("goal.corridor_m=0.05"),
                                    parse_override("goal.max_swing_rad=0.2")};
  const Scenario on = load_scenario_text(kMinimal, "s.yaml", ov);
  EXPECT_DOUBLE_EQ(on.goal.corridor_m, 0.05);
  const Scenario back = load_scenario_text(scenario_to_yaml(on), "shown.yaml");
  EXPECT_DOUBLE_EQ(back.goal.corridor_m, 0.05);
  EXPECT_DOUBLE_EQ(back.goal.max_swing_rad, 0.2);
  try {
    load_scenario_text(std::string(kMinimal) + "goal: {corridor_m: -1}\n", "s.yaml");
    ADD_FAILURE() << "accepted";
  } catch (const InvalidInput& e) {
    EXPECT_STREQ(e.what(), "s.yaml:4:20: goal.corridor_m: -1: must be > 0 (or off)");
  }
}

const char* kStopping =
    "duration_s: auto\n"
    "reference:\n"
    "  type: piecewise\n"
    "  pieces:\n"
    "    - {type: line, duration_s: 4, x0_m: 0, y0_m: 0, heading_rad: 0, speed_m_per_s: 0.5}\n"
    "    - {type: hold, x_m: 2, y_m: 0, theta_rad: 0}\n"
    "initial_state: {x_m: 0, y_m: 0, theta_rad: 0, v_m_per_s: 0, w_rad_per_s: 0}\n"
    "goal: {window_s: 5}\n";

TEST(AutoDuration, RestTimePlusSettlePlusWindow) {
  // the hold starts at 4 s: 4 + 18 + 5
  const Scenario sc = load_scenario_text(kStopping, "s.yaml");
  EXPECT_TRUE(sc.duration_auto);
  EXPECT_DOUBLE_EQ(sc.duration_s, 27.0);
  const Summary s = simulate(sc, {false}).summary;
  EXPECT_DOUBLE_EQ(s.t_end, 27.0);
  EXPECT_DOUBLE_EQ(s.duration_s_resolved, 27.0);
  EXPECT_NE(summary_json(s).find("\"duration_s_resolved\": 27"), std::string::npos);
  // a number given later replaces auto; the window follows a later goal.window_s
  const std::vector<Override> num = {parse_override("duration_s=30")};
  const Scenario fixed = load_scenario_text(kStopping, "s.yaml", num);
  EXPECT_FALSE(fixed.duration_auto);
  EXPECT_DOUBLE_EQ(fixed.duration_s, 30.0);
  EXPECT_TRUE(std::isnan(simulate(fixed, {false}).summary.duration_s_resolved));
  EXPECT_EQ(summary_json(simulate(fixed, {false}).summary).find("duration_s_resolved"), std::string::npos);
  const std::vector<Override> win = {parse_override("goal.window_s=2")};
  EXPECT_DOUBLE_EQ(load_scenario_text(kStopping, "s.yaml", win).duration_s, 24.0);
}

TEST(AutoDuration, ShowRoundTripsAndAScenarioBuiltInCodeIsResolved) {
  const Scenario sc = load_scenario_text(kStopping, "s.yaml");
  const std::string y = scenario_to_yaml(sc);
  EXPECT_NE(y.find("duration_s: auto"), std::string::npos);
  const Scenario back = load_scenario_text(y, "shown.yaml");
  EXPECT_TRUE(back.duration_auto);
  EXPECT_DOUBLE_EQ(back.duration_s, 27.0);
  Scenario code = sc;
  code.duration_s = 3.0;  // stale: simulate resolves auto again
  EXPECT_DOUBLE_EQ(simulate(code, {false}).summary.t_end, 27.0);
}

TEST(AutoDuration, ParkingBuiltInsEndTwentySecondsAfterTheStop) {
  for (const char* name : {"park_parallel", "park_garage", "dock", "field_park"}) {
    const Scenario sc = test::builtin(name);
    EXPECT_TRUE(sc.duration_auto) << name;
    EXPECT_EQ(sc.goal.window_s, 2.0) << name;
    const double rest = sc.build_reference().rest_time_s();
    EXPECT_GT(rest, 10.0) << name;
    EXPECT_NEAR(sc.duration_s, rest + 20.0, 1e-12) << name;
    // another goal moves the stop, and the end with it
    const std::vector<Override> ov = {parse_override("reference.goal=[-3, 3, pi]")};
    const Scenario moved = with_overrides(sc, ov);
    EXPECT_NEAR(moved.duration_s, moved.build_reference().rest_time_s() + 20.0, 1e-12) << name;
    EXPECT_GT(std::abs(moved.duration_s - sc.duration_s), 0.1) << name;
  }
}

TEST(AutoDuration, ReferenceThatNeverStopsIsRejected) {
  try {
    load_scenario_text(kMinimal, "s.yaml", std::vector<Override>{parse_override("duration_s=auto")});
    ADD_FAILURE() << "accepted";
  } catch (const InvalidInput& e) {
    EXPECT_EQ(e.field(), "duration_s");
    EXPECT_EQ(e.value(), "auto");
    EXPECT_NE(std::string(e.what()).find("circle reference never stops"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace nhtrack
