// One-hour soaks of the sampled-data loop at ros2_control's default 100 Hz and at 250 Hz, on a
// coarse output grid (1 s) so that each stays cheap (docs/robustness.md).
#include <gtest/gtest.h>

#include "nhtrack/sim/simulator.hpp"
#include "test_util.hpp"

using namespace nhtrack;

namespace {
Summary hour(const char* name, double rate, EstimatorUpdate u) {
  Scenario sc = test::builtin(name);
  sc.control.rate_hz = rate;
  sc.duration_s = 3600.0;
  sc.output_dt_s = 1.0;
  sc.control.estimator_update = u;
  Summary s = simulate(sc, {false}).summary;
  judge_outcome(sc, s);
  return s;
}
bool has(const Summary& s, const char* code) {
  for (const auto& w : s.warnings)
    if (w.code == code) return true;
  return false;
}
}  // namespace

// with the defaults (issue 30): exact_hold is the default estimator update
TEST(LongRun, ExactHoldStaysBoundedForAnHourAt100And250Hz) {
  ASSERT_EQ(test::builtin("circle").control.estimator_update, EstimatorUpdate::kExactHold);
  ASSERT_EQ(ControlOptions{}.estimator_update, EstimatorUpdate::kExactHold);
  for (const char* name : {"circle", "figure_eight"}) {
    for (double rate : {100.0, 250.0}) {
      const Summary s = hour(name, rate, test::builtin(name).control.estimator_update);
      ASSERT_EQ(s.status, Status::kOk) << name << " " << rate << ": " << s.message;
      EXPECT_EQ(s.outcome, Outcome::kConverged) << name << " " << rate;
      // bounded: under 5 % of the true value per hour over the last 10 minutes
      EXPECT_LT(std::abs(s.estimate_drift_per_h(0)), 0.5) << name << " " << rate;
      EXPECT_LT(std::abs(s.estimate_drift_per_h(1)), 0.25) << name << " " << rate;
      EXPECT_FALSE(has(s, "estimate_drift")) << name << " " << rate;
      EXPECT_FALSE(has(s, "implausible_torque")) << name << " " << rate;
    }
  }
}

TEST(LongRun, ForwardEulerOfTheInternalModelDivergesAt100Hz) {
  // the failure exact_hold removes: |1 + j 3 h| > 1 grows the oscillator by ~0.045 /s
  const Summary s = hour("circle", 100.0, EstimatorUpdate::kEuler);
  EXPECT_NE(s.status, Status::kOk);
  EXPECT_LT(s.t_end, 400.0);
  // and a run that asks for it is warned
  Scenario sc = test::builtin("circle");
  sc.control.rate_hz = 100.0;
  sc.control.estimator_update = EstimatorUpdate::kEuler;
  sc.duration_s = 5.0;
  Summary w = simulate(sc, {false}).summary;
  judge_outcome(sc, w);
  EXPECT_TRUE(has(w, "euler_estimator"));
  sc.control.rate_hz = 1000.0;
  w = simulate(sc, {false}).summary;
  judge_outcome(sc, w);
  EXPECT_FALSE(has(w, "euler_estimator"));
  sc.control.rate_hz = 100.0;
  sc.control.estimator_update = EstimatorUpdate::kExactHold;
  w = simulate(sc, {false}).summary;
  judge_outcome(sc, w);
  EXPECT_FALSE(has(w, "euler_estimator"));
}

// field_circle (issue 17) for an hour at each recommended rate, 1 kHz and 100 Hz: bounded (no
// estimate moves faster than 5 % of its true value per hour over the last 10 minutes, the peak
// wheel torque there at most 1.5x that of the same run without sensor noise), an RMS true
// position error there of at most 5 mm, and no estimate_drift warning. About 40 s each in a
// Release build; skipped under the sanitizers (the same code runs there in the shorter
// FieldScenarios tests).
TEST(LongRun, FieldCircleStaysBoundedForAnHourAt1kHzAnd100Hz) {
#ifdef NHTRACK_SANITIZED_BUILD
  GTEST_SKIP() << "an hour at 1 kHz with Coulomb time stepping: Release only";
#endif
  for (double rate : {1000.0, 100.0}) {
    Scenario sc = test::builtin("field_circle");
    sc.control.rate_hz = rate;
    sc.duration_s = 3600.0;
    sc.output_dt_s = 1.0;
    Summary s = simulate(sc, {false}).summary;
    judge_outcome(sc, s);
    ASSERT_EQ(s.status, Status::kOk) << rate << ": " << s.message;
    EXPECT_EQ(s.outcome, Outcome::kConverged) << rate;
    EXPECT_LT(std::abs(s.estimate_drift_per_h(0)), 0.5) << rate;
    EXPECT_LT(std::abs(s.estimate_drift_per_h(1)), 0.25) << rate;
    EXPECT_LE(s.drift_window_rms_position_error_m, 0.005) << rate;
    EXPECT_FALSE(has(s, "estimate_drift")) << rate;
    Scenario quiet = sc;  // the same run without sensor noise (true pose and velocity)
    quiet.sensing = SensingSpec{};
    const Summary q = simulate(quiet, {false}).summary;
    ASSERT_EQ(q.status, Status::kOk) << rate << ": " << q.message;
    EXPECT_LE(s.drift_window_peak_wheel_torque_n_m, 1.5 * q.drift_window_peak_wheel_torque_n_m) << rate;
  }
}
