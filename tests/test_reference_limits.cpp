// Resource bounds and crash-free references (issue 19): expression size, depth, poles and the
// heading table; waypoint and manoeuvre limits checked before the work (and before OMPL);
// out-of-range pieces; NUL bytes; NaN tolerances. Every rejection is InvalidInput, in time.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <string>

#include "nhtrack/core/error.hpp"
#include "nhtrack/io/scenario_io.hpp"
#include "nhtrack/reference/expression.hpp"
#include "nhtrack/reference/maneuver.hpp"
#include "nhtrack/reference/samples.hpp"
#include "nhtrack/reference/waypoints.hpp"
#include "test_util.hpp"

using namespace nhtrack;

namespace {

using nhtrack::test::kInf;

// the message of the InvalidInput f throws, and how long it took [s]
template <class F>
std::string rejection(F f, double* seconds = nullptr) {
  const auto t0 = std::chrono::steady_clock::now();
  std::string m = "(accepted)";
  try {
    f();
  } catch (const InvalidInput& e) {
    m = e.what();
  }
  if (seconds)
    *seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return m;
}

std::string compile_error(const std::string& x, const std::string& y, double* s = nullptr) {
  return rejection([&] { (void)ExpressionCurve::compile({x, y, {}, false}, kInf, "reference"); },
                   s);
}

bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

}  // namespace

TEST(ExpressionLimits, DeepNestingIsRejectedBeforeGinac) {
  std::string nest = "t";
  for (int i = 0; i < 200; ++i) nest = "sin(" + nest + ")";
  double s = 0.0;
  const std::string m = compile_error(nest, "t", &s);
  EXPECT_TRUE(contains(m, "nests parentheses 200 deep; at most 64 levels are supported")) << m;
  EXPECT_LT(s, 1.0);
  // operators nest without parentheses too: rejected as bad input, at once
  std::string chain = "t";
  for (int i = 0; i < 100; ++i) chain += "^t";
  const std::string c = compile_error(chain, "t", &s);
  EXPECT_TRUE(contains(c, "reference.x: t^t^t")) << c;
  EXPECT_LT(s, 1.0);
}

TEST(ExpressionLimits, LargeProductsAreRejectedBeforeTheirDerivatives) {
  // 100 factors took 53 s to be accepted; the tree is bounded before each derivative
  std::string prod = "t";
  for (int i = 1; i <= 100; ++i) prod += "*sin(t+" + std::to_string(i) + ")";
  double s = 0.0;
  const std::string m = compile_error(prod, "t", &s);
  EXPECT_TRUE(contains(m, "derivative has more than 20000 terms")) << m;
  EXPECT_LT(s, 10.0);
  const std::string longer(2001, 't');
  EXPECT_TRUE(contains(compile_error(longer, "t"), "is 2001 characters long; at most 2000"));
}

TEST(ExpressionLimits, PolesInsideTheRunAreFoundWithTheirTime) {
  const std::string m = compile_error("1/(t-1.1)", "t");
  EXPECT_TRUE(contains(m, "reference.x: 1/(t-1.1): has a pole or a jump near t = 1.09999")) << m;
  const std::string n = compile_error("t", "tan(t)");
  EXPECT_TRUE(contains(n, "reference.y: tan(t): has a pole or a jump near t = 1.570796")) << n;
  // a smooth curve with a fast wiggle is not one
  EXPECT_EQ(compile_error("t + 0.01*sin(40*t)", "0.5*t"), "(accepted)");
}

TEST(ExpressionLimits, TheTableCoversTheRunAndIsBounded) {
  const auto c = ExpressionCurve::compile({"t", "0.1*t", {}, false}, kInf, "reference");
  EXPECT_EQ(c->table_horizon_s(), ExpressionCurve::kDefaultHorizon);
  const Reference r = Reference::expression(c).covering(7200.0);
  EXPECT_NEAR(r.sample(7199.0).x, 7199.0, 1e-9);
  // far past the table is an error, not an endless walk (Reference.sample(1e17) hung)
  const Reference short_one = Reference::expression(c);
  EXPECT_EQ(rejection([&] { (void)short_one.sample(1e17); }),
            "t_s: 1e+17: is past the expression's heading table, which ends at t = 60 s (at "
            "most 60 s further are followed); a run's duration_s extends the table");
  double s = 0.0;
  const std::string m = rejection([&] { (void)Reference::expression(c).covering(1e9); }, &s);
  EXPECT_TRUE(contains(m, "duration_s: 1e+09: needs more than 1e+07 heading-table entries")) << m;
  EXPECT_LT(s, 30.0);
}

TEST(ExpressionLimits, AFastChirpCostsBoundedTime) {
  // found by fuzz/fuzz_expression: the heading of cos(2024 t^2) turns ever faster, and the
  // table took 50 s; refused steps now count against the 2e8-operation budget
  double s = 0.0;
  const std::string m = rejection(
      [&] {
        const auto c = ExpressionCurve::compile(
            {"a*cos(02024.0527*t*t)", "t", {{"a", 1.5}}, false}, kInf, "reference");
        (void)Reference::expression(c).covering(60.0);
      },
      &s);
  EXPECT_TRUE(contains(m, "duration_s: 60: needs more than 2e+08 program operations")) << m;
  EXPECT_LT(s, 30.0);
}

TEST(ExpressionLimits, GinacErrorsWhileDifferentiatingAreBadInput) {
  // found by fuzz/fuzz_expression: GiNaC threw out of diff() and the process aborted
  const std::string x =
      "7--27-75+444-57^-2-44-27-75^-2+7-75^-2+45+444-5744-57^-2-444-57^8888888-5244*log(t/t)^-2-"
      "444-57^8888888-5244";
  const std::string m = compile_error(x, "t");
  EXPECT_TRUE(contains(m, "reference.x: " + x + ": ")) << m;
}

TEST(ExpressionLimits, NulBytesAreShownAndTheRuleKept) {
  const std::string x = std::string("sin(t)") + '\0' + "abc";
  EXPECT_EQ(compile_error(x, "t"),
            "reference.x: sin(t)\\x00abc: contains a NUL byte; remove it");
  EXPECT_EQ(rejection([&] { (void)parse_override(std::string("reference.x=t") + '\0' + "1"); }),
            "--set: reference.x=t\\x001: contains a NUL byte at character 14; remove it");
}

TEST(ReferenceLimits, OutOfRangePieceIsBadInput) {
  const Reference r = Reference::garage();
  EXPECT_EQ(rejection([&] { (void)r.sample(1.0, 4); }),
            "piece: 4: must be < 4 (the number of pieces)");
  EXPECT_EQ(rejection([&] { (void)r.sample(1.0, static_cast<std::size_t>(-1)); }),
            "piece: 18446744073709551615: must be < 4 (the number of pieces)");
}

TEST(WaypointsLimits, LongLinesAreRejectedBeforeTheCells) {
  WaypointsSpec w;
  w.points = {{0.0, 0.0, std::nullopt}, {1e6, 0.0, std::nullopt}};
  double s = 0.0;
  const std::string m = rejection([&] { (void)WaypointPath::build(w, "reference"); }, &s);
  // the length's last digit is the spline solve's rounding (1000000.0000000001 or ...02 m)
  EXPECT_TRUE(contains(m, "reference.points: 2 points: make a path 1000000.00000000")) << m;
  EXPECT_TRUE(contains(m, " m long, 2000000")) << m;
  EXPECT_TRUE(contains(m, " arc-length cells of 0.05 m; at most 1e+06 cells")) << m;
  EXPECT_LT(s, 1.0);
  // 1e9 m overflowed the cell count and gave 8e-7 m/s where 1 m/s was allowed
  w.points[1].x_m = 1e9;
  EXPECT_TRUE(contains(rejection([&] { (void)WaypointPath::build(w, "reference"); }),
                       "at most 1e+06 cells"));
  w.points[1].x_m = 20.0;
  w.max_jerk_m_per_s3 = 1e12;
  EXPECT_EQ(rejection([&] { (void)WaypointPath::build(w, "reference"); }),
            "reference.max_jerk_m_per_s3: 1e+12: must be <= 2 max_accel_m_per_s2 / 0.01 s = 100 "
            "(the speed profile's smoothing window 2a/j must be at least 10 ms)");
}

TEST(ManeuverLimits, RadiusAndGoalAreCheckedBeforeOmpl) {
  ManeuverSpec m;
  m.goal = {0.0, -1.5, 0.0};
  m.turning_radius_m = 1e-12;  // aborted inside OMPL's Reeds-Shepp code
  EXPECT_EQ(rejection([&] { (void)ManeuverPlan::plan(m, {0.0, 0.0, 0.0}, "reference"); }),
            "reference.turning_radius_m: 1e-12: must be >= 0.01 m");
  m.turning_radius_m = 0.1;
  m.goal = {1000.0, 0.0, 0.0};
  EXPECT_EQ(rejection([&] { (void)ManeuverPlan::plan(m, {0.0, 0.0, 0.0}, "reference"); }),
            "reference.turning_radius_m: 0.1: must be >= 1/1000 of the distance from start to "
            "goal (1000 m), i.e. >= 1 m, or the goal must be closer");
  m.turning_radius_m = 1e3;
  m.goal = {1e6, 0.0, 0.0};
  EXPECT_TRUE(contains(rejection([&] { (void)ManeuverPlan::plan(m, {0.0, 0.0, 0.0}, "reference"); }),
                       "reference.goal: [1e+06, 0, 0]: is 1e+06 m from the start"));
  // a plan the pieces cannot join is blamed on the keys, not on an internal piece
  m = ManeuverSpec{};
  m.goal = {0.0, -1.5, 0.0};
  m.turning_radius_m = 1e-2;
  const std::string e = rejection([&] {
    (void)Reference::maneuver(ManeuverPlan::plan(m, {0.0, 0.0, 0.0}, "reference"));
  });
  EXPECT_FALSE(contains(e, "pieces[")) << e;
}

TEST(SamplesLimits, NanTolerancesAreRejected) {
  SampleTable t;
  for (int i = 0; i < 8; ++i) {
    t.t_s.push_back(0.1 * i);
    t.x_m.push_back(0.1 * i);
    t.y_m.push_back(0.0);
    t.line.push_back(i + 2);
    t.column.push_back({1, 1, 1, 1, 1, 1});
  }
  SamplesSpec s;
  s.max_heading_mismatch_rad = std::nan("");
  EXPECT_EQ(rejection([&] { (void)SampledCurve::fit(t, s); }),
            "max_heading_mismatch_rad: nan: must be >= 0 (.inf switches the check off)");
  s.max_heading_mismatch_rad = 0.01;
  s.max_speed_mismatch_m_per_s = -1.0;
  EXPECT_EQ(rejection([&] { (void)SampledCurve::fit(t, s); }),
            "max_speed_mismatch_m_per_s: -1: must be >= 0 (.inf switches the check off)");
}

TEST(SamplesLimits, AFileStartingLaterIsNotShifted) {
  SampleTable t;
  t.source = "late.csv";
  for (int i = 0; i < 8; ++i) {
    t.t_s.push_back(5.0 + 0.1 * i);
    t.x_m.push_back(0.1 * i);
    t.y_m.push_back(0.0);
    t.line.push_back(i + 2);
    t.column.push_back({1, 5, 9, 1, 1, 1});
  }
  EXPECT_EQ(rejection([&] { (void)SampledCurve::fit(t, SamplesSpec{}); }),
            "late.csv:2:1: t_s: 5: the first row must be t = 0, where the reference starts "
            "(nothing is shifted: subtract 5 s from every t, or start the reference with a hold "
            "piece of that duration)");
}
