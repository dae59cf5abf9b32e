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

TEST(LongRun, ExactHoldStaysBoundedForAnHourAt100And250Hz) {
  for (const char* name : {"circle", "figure_eight"}) {
    for (double rate : {100.0, 250.0}) {
      const Summary s = hour(name, rate, EstimatorUpdate::kExactHold);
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
}
