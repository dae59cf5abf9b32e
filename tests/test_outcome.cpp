// The outcome of a run (converged / not_converged / diverged), its judgement window and its
// warnings. Thresholds are checked on both sides, so that a flipped comparison fails.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "nhtrack/io/output.hpp"
#include "nhtrack/sim/simulator.hpp"
#include "test_util.hpp"

using namespace nhtrack;

namespace {

bool has(const Summary& s, const std::string& code) {
  for (const auto& w : s.warnings)
    if (w.code == code) return true;
  return false;
}

// a summary that converged cleanly, to be perturbed one number at a time
Summary clean() {
  Summary s;
  s.scenario = "t";
  s.t_end = 10.0;
  s.convergence.window_reached = true;
  s.convergence.max_position_error_m = 0.01;
  s.convergence.max_heading_error_rad = 0.01;
  s.min_theta_hat = Vec2(1.0, 1.0);
  s.plant.torque_limit_n_m = std::numeric_limits<double>::infinity();
  return s;
}

Scenario at_rest(double x, double y, double th) {
  Scenario sc;
  sc.name = "rest";
  sc.reference.kind = ReferenceKind::kFixedPose;
  sc.reference.hold = {x, y, th};
  sc.initial_state = {x, y, th, 0.0, 0.0};
  sc.duration_s = 3.0;
  sc.disturbance.enabled = false;
  return sc;
}

}  // namespace

TEST(Outcome, ThresholdsOnBothSides) {
  const Scenario sc;  // default goal: 0.05 m, 0.05 rad
  Summary s = clean();
  judge_outcome(sc, s);
  EXPECT_EQ(s.outcome, Outcome::kConverged);
  EXPECT_TRUE(s.warnings.empty());

  s = clean();
  s.convergence.max_position_error_m = 0.0501;
  judge_outcome(sc, s);
  EXPECT_EQ(s.outcome, Outcome::kNotConverged);
  s = clean();
  s.convergence.max_position_error_m = 0.0499;
  judge_outcome(sc, s);
  EXPECT_EQ(s.outcome, Outcome::kConverged);
  s = clean();
  s.convergence.max_heading_error_rad = 0.0501;
  judge_outcome(sc, s);
  EXPECT_EQ(s.outcome, Outcome::kNotConverged);
  s = clean();
  s.convergence.window_reached = false;
  judge_outcome(sc, s);
  EXPECT_EQ(s.outcome, Outcome::kNotConverged);
  s = clean();
  s.status = Status::kDiverged;
  judge_outcome(sc, s);
  EXPECT_EQ(s.outcome, Outcome::kDiverged);
  s = clean();
  s.status = Status::kStepLimit;
  judge_outcome(sc, s);
  EXPECT_EQ(s.outcome, Outcome::kDiverged);
}

TEST(Outcome, Warnings) {
  const Scenario sc;  // M = 10 kg, r = 0.1 m: auto torque bound 100 * 10 * 9.80665 * 0.1 / 2
  EXPECT_NEAR(sc.goal.plausible_torque_bound_n_m(10.0, 0.1), 490.3325, 1e-9);
  Summary s = clean();
  s.saturated_fraction = 0.11;
  judge_outcome(sc, s);
  EXPECT_TRUE(has(s, "saturated"));
  s = clean();
  s.saturated_fraction = 0.09;
  judge_outcome(sc, s);
  EXPECT_FALSE(has(s, "saturated"));

  s = clean();
  s.plant.tipped_at_s = 12.5;
  s.plant.max_tilt_rad = 3.1;
  judge_outcome(sc, s);
  ASSERT_TRUE(has(s, "tipped"));
  EXPECT_EQ(s.warnings[0].message,
            "the chassis tipped: roll or pitch above 0.5 rad first at t = 12.5 s (max 3.1 rad)");

  // unlimited actuators: the bound
  s = clean();
  s.peak_abs_wheel_torque.left_n_m = 491.0;
  judge_outcome(sc, s);
  EXPECT_TRUE(has(s, "implausible_torque"));
  s = clean();
  s.peak_abs_wheel_torque.right_n_m = 489.0;
  judge_outcome(sc, s);
  EXPECT_FALSE(has(s, "implausible_torque"));
  // limited actuators: 10 x the limit
  s = clean();
  s.plant.torque_limit_n_m = 3.0;
  s.peak_abs_wheel_torque.right_n_m = 31.0;
  judge_outcome(sc, s);
  EXPECT_TRUE(has(s, "implausible_torque"));
  s.peak_abs_wheel_torque.right_n_m = 29.0;
  judge_outcome(sc, s);
  EXPECT_FALSE(has(s, "implausible_torque"));

  s = clean();
  s.min_theta_hat = Vec2(1.0, -0.001);
  judge_outcome(sc, s);
  ASSERT_TRUE(has(s, "estimate_negative"));
  EXPECT_EQ(s.warnings[0].message, "the estimates went negative: min I_hat = -0.001 kg m^2");
  s = clean();
  s.min_theta_hat = Vec2(0.0, 0.0);
  judge_outcome(sc, s);
  EXPECT_FALSE(has(s, "estimate_negative"));
  // rounding: an unexcited line's estimates (-1.44e-19 kg, -3.21e-19 kg m^2) are within 1e-9
  // of the plant's M = 10 kg and I = 5 kg m^2; 2e-8 kg below 0 is not
  s = clean();
  s.min_theta_hat = Vec2(-1.44e-19, -3.21e-19);
  judge_outcome(sc, s);
  EXPECT_FALSE(has(s, "estimate_negative"));
  s = clean();
  s.min_theta_hat = Vec2(-2e-8, -3.21e-19);
  judge_outcome(sc, s);
  ASSERT_TRUE(has(s, "estimate_negative"));
  EXPECT_EQ(s.warnings[0].message, "the estimates went negative: min M_hat = -2e-08 kg");
  // with projection onto [0, 30] kg: the integrator's overshoot past 0 (park_parallel's
  // -1.34e-6 kg) is on the box; a real negative estimate, or any without projection, is not
  {
    Scenario pc = sc;
    pc.torque_controller.projection = true;
    pc.torque_controller.projection_mass_kg = Vec2(0.0, 30.0);
    pc.torque_controller.projection_yaw_inertia_kg_m2 = Vec2(0.0, 15.0);
    s = clean();
    s.min_theta_hat = Vec2(-1.34e-6, 1.0);
    judge_outcome(pc, s);
    EXPECT_FALSE(has(s, "estimate_negative"));
    s = clean();
    s.min_theta_hat = Vec2(-0.01, 1.0);
    judge_outcome(pc, s);
    ASSERT_TRUE(has(s, "estimate_negative"));
    EXPECT_EQ(s.warnings[0].message, "the estimates went negative: min M_hat = -0.01 kg");
    s = clean();
    s.min_theta_hat = Vec2(-1.34e-6, 1.0);
    judge_outcome(sc, s);
    EXPECT_TRUE(has(s, "estimate_negative"));
  }
  // a warning does not change the outcome
  s = clean();
  s.saturated_fraction = 0.5;
  judge_outcome(sc, s);
  EXPECT_EQ(s.outcome, Outcome::kConverged);
}

TEST(Outcome, RobotOnItsRestingReferenceConverges) {
  // starts exactly on a fixed pose: every error is 0
  const SimResult r = simulate(at_rest(1.0, -2.0, 0.5));
  EXPECT_EQ(r.summary.outcome, Outcome::kConverged);
  EXPECT_EQ(r.summary.convergence.rest_time_s, 0.0);
  EXPECT_DOUBLE_EQ(r.summary.convergence.window_start_s, 0.0);  // max(3 - 5, 0)
  EXPECT_EQ(r.summary.convergence.max_position_error_m, 0.0);
}

TEST(Outcome, WindowMeasuresDistanceAndWrappedHeading) {
  // 3 cm and 0.04 rad off a fixed pose, no torque layer dynamics to speak of in 1 ms
  Scenario sc = at_rest(0.0, 0.0, 0.0);
  sc.initial_state = {0.0, 0.03, 2.0 * kPi + 0.04, 0.0, 0.0};  // heading off by 2 pi + 0.04
  sc.duration_s = 0.001;
  sc.output_dt_s = 0.001;
  const SimResult r = simulate(sc);
  EXPECT_NEAR(r.summary.convergence.max_position_error_m, 0.03, 1e-6);
  EXPECT_NEAR(r.summary.convergence.max_heading_error_rad, 0.04, 1e-6);  // wrapped, not 2 pi
  EXPECT_EQ(r.summary.outcome, Outcome::kConverged);
  sc.goal.position_tolerance_m = 0.029;
  EXPECT_EQ(simulate(sc).summary.outcome, Outcome::kNotConverged);
  sc.goal.position_tolerance_m = 0.05;
  sc.goal.heading_tolerance_rad = 0.039;
  EXPECT_EQ(simulate(sc).summary.outcome, Outcome::kNotConverged);
}

TEST(Outcome, WindowStartsWhenTheReferenceStopsInsideTheLastSeconds) {
  Scenario sc;
  sc.name = "stop";
  sc.reference.kind = ReferenceKind::kPiecewise;
  sc.reference.pieces = {Piece{LinePrimitive{0, 0, 0, 1.0}, 8.0}, Piece{HoldPrimitive{8, 0, 0}, 0}};
  sc.duration_s = 10.0;
  sc.initial_state = {0, 0, 0, 1.0, 0};
  const SimResult r = simulate(sc, {false});
  EXPECT_DOUBLE_EQ(r.summary.convergence.rest_time_s, 8.0);
  EXPECT_DOUBLE_EQ(r.summary.convergence.window_start_s, 8.0);  // not 10 - 5
  sc.duration_s = 20.0;
  EXPECT_DOUBLE_EQ(simulate(sc, {false}).summary.convergence.window_start_s, 15.0);
}

TEST(Outcome, PaperScenarios) {
  EXPECT_EQ(simulate(test::builtin("line"), {false}).summary.outcome, Outcome::kConverged);
  const Summary p = simulate(test::builtin("parallel"), {false}).summary;
  EXPECT_EQ(p.outcome, Outcome::kNotConverged);
  EXPECT_EQ(outcome_line(p), "parallel: not converged: 1.61 m and 0.114 rad from the reference at t = 40 s");
}

TEST(Outcome, DivergedRunHasNoLastWindow) {
  Scenario sc = test::builtin("line");
  sc.integrator.kind = IntegratorKind::kRk4;
  sc.integrator.step_s = 0.1;
  sc.torque_controller.kp = Vec2(1e4, 1e4).asDiagonal();
  const Summary s = simulate(sc, {false}).summary;
  ASSERT_EQ(s.outcome, Outcome::kDiverged);
  EXPECT_FALSE(s.last_5s_reached);
  const std::string j = summary_json(s);
  EXPECT_NE(j.find("\"max_abs_error_last_5s\": null"), std::string::npos);
  EXPECT_NE(j.find("\"outcome\": \"diverged\""), std::string::npos);
}

// estimate_drift (issue 29): judged over the last min(drift_window_s, t_end / 2) of any run of
// at least 120 s, so that a 10-minute run that drifts is warned (it was judged only from 20
// minutes on); below 120 s it is not judged; the threshold is checked on both sides.
TEST(Outcome, EstimateDriftIsJudgedOverAWindowScaledToTheRun) {
  Scenario sc;
  sc.robot.mass_kg = 10.0;
  sc.robot.yaw_inertia_kg_m2 = 5.0;
  auto drifting = [](double t_end, double m_per_h) {
    Summary s = clean();
    s.t_end = t_end;
    s.estimate_drift_per_h = Vec2(m_per_h, 0.0);
    return s;
  };
  // limit: 5 % of 10 kg per hour = 0.5 kg/h
  Summary s = drifting(600.0, 0.51);
  judge_outcome(sc, s);
  ASSERT_TRUE(has(s, "estimate_drift"));
  for (const auto& w : s.warnings)
    if (w.code == "estimate_drift")
      EXPECT_EQ(w.message.substr(0, 44), "over the last 300 s the estimates moved 0.51") << w.message;
  s = drifting(600.0, 0.49);
  judge_outcome(sc, s);
  EXPECT_FALSE(has(s, "estimate_drift"));
  s = drifting(3600.0, -0.51);  // an hour: the whole drift_window_s
  judge_outcome(sc, s);
  ASSERT_TRUE(has(s, "estimate_drift"));
  for (const auto& w : s.warnings)
    if (w.code == "estimate_drift") EXPECT_EQ(w.message.substr(0, 19), "over the last 600 s");
  s = drifting(119.0, 5.0);  // too short to tell drift from the start-up transient
  judge_outcome(sc, s);
  EXPECT_FALSE(has(s, "estimate_drift"));
  s = drifting(120.0, 5.0);
  judge_outcome(sc, s);
  EXPECT_TRUE(has(s, "estimate_drift"));
}

// and the slope is taken over the same window: the summary says where it starts
TEST(Outcome, DriftWindowOfASimulatedRunIsItsLastHalf) {
  Scenario sc = test::builtin("circle");
  sc.duration_s = 130.0;
  sc.output_dt_s = 0.5;
  const SimResult r = simulate(sc);
  EXPECT_DOUBLE_EQ(r.summary.drift_window_start_s, 65.0);
}
