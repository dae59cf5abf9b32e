#include <gtest/gtest.h>

#include <cmath>

#include "nhtrack/core/error.hpp"
#include "nhtrack/sim/simulator.hpp"
#include "test_util.hpp"

using namespace nhtrack;

namespace {
double pose_gap(const Summary& a, const Summary& b) {
  return std::max({std::abs(a.final_state[0] - b.final_state[0]),
                   std::abs(a.final_state[1] - b.final_state[1]),
                   std::abs(a.final_state[2] - b.final_state[2])});
}
}  // namespace

TEST(SampledData, ApproachesTheContinuousLoopAsTheRateGrows) {
  for (const char* name : {"circle", "parallel"}) {
    Scenario sc = test::builtin(name);
    const Summary cont = simulate(sc, {false}).summary;
    double prev = 1e9;
    for (double rate : {50.0, 200.0, 1000.0, 5000.0}) {
      sc.control.rate_hz = rate;
      const Summary s = simulate(sc, {false}).summary;
      ASSERT_EQ(s.status, Status::kOk) << name << " " << rate;
      EXPECT_EQ(s.control_rate_hz, rate);
      const double gap = pose_gap(s, cont);
      EXPECT_LT(gap, prev) << name << " at " << rate << " Hz";
      prev = gap;
    }
    EXPECT_LT(prev, 5e-3) << name;  // 5 kHz is within 5 mm / 5 mrad of continuous
  }
}

TEST(SampledData, RecordsOneRowPerSample) {
  Scenario sc = test::builtin("circle");
  sc.control.rate_hz = 50.0;  // 20 ms, coarser than the 10 ms grid
  const SimResult r = simulate(sc);
  ASSERT_EQ(r.summary.status, Status::kOk);
  ASSERT_GT(r.trace.size(), 10u);
  for (std::size_t i = 1; i < 10; ++i) EXPECT_NEAR(r.trace[i].t - r.trace[i - 1].t, 0.02, 1e-12);
  EXPECT_EQ(r.trace.back().t, 30.0);
}

// zero-order hold: with no disturbance or friction, v changes over one period by exactly
// T tau_bar_1 / M and the estimates by T times their rates at the sample
TEST(SampledData, HoldsTheTorqueOverEachPeriod) {
  Scenario sc = test::builtin("circle");
  sc.control.rate_hz = 100.0;
  sc.output_dt_s = 0.01;
  sc.disturbance.enabled = false;
  sc.integrator.rtol = sc.integrator.atol = 1e-12;
  const SimResult r = simulate(sc);
  ASSERT_EQ(r.summary.status, Status::kOk);
  const AdaptiveTorqueController ctl(sc.torque_controller);
  for (std::size_t i = 0; i + 1 < 200; ++i) {
    const TraceRow& a = r.trace[i];
    const TraceRow& b = r.trace[i + 1];
    EXPECT_NEAR(b.x2.v - a.x2.v, 0.01 * a.tau_bar(0) / sc.robot.mass_kg, 1e-9) << a.t;
    EXPECT_NEAR(b.x2.w - a.x2.w, 0.01 * a.tau_bar(1) / sc.robot.yaw_inertia_kg_m2, 1e-9) << a.t;
    TorqueOutput out;
    ctl.compute(a.x2, a.cmd, a.theta_hat, a.tau_m_hat, out);
    EXPECT_NEAR((b.theta_hat - a.theta_hat - 0.01 * out.theta_hat_dot).norm(), 0.0, 1e-12) << a.t;
  }
}

TEST(ActuatorLimits, ClampTheTorquesAndFreezeTheEstimates) {
  Scenario sc = test::builtin("parallel");
  sc.control.rate_hz = 1000.0;
  sc.actuator_limits.wheel_torque_n_m = 2.0;
  const SimResult r = simulate(sc);
  ASSERT_EQ(r.summary.status, Status::kOk);
  EXPECT_LE(r.summary.peak_abs_wheel_torque.right_n_m, 2.0 + 1e-12);
  EXPECT_LE(r.summary.peak_abs_wheel_torque.left_n_m, 2.0 + 1e-12);
  EXPECT_GT(r.summary.saturated_fraction, 0.01);
  EXPECT_LT(r.summary.saturated_fraction, 1.0);
  // while saturated the estimates do not move from one sample to the next (rows every sample)
  int frozen = 0;
  sc.output_dt_s = 0.001;
  const SimResult fine = simulate(sc);
  for (std::size_t i = 0; i + 1 < fine.trace.size(); ++i) {
    if (!fine.trace[i].saturated) continue;
    EXPECT_EQ(fine.trace[i + 1].theta_hat, fine.trace[i].theta_hat) << fine.trace[i].t;
    EXPECT_EQ(fine.trace[i + 1].tau_m_hat, fine.trace[i].tau_m_hat) << fine.trace[i].t;
    ++frozen;
  }
  EXPECT_GT(frozen, 10);
  // without the freeze the estimates keep moving while saturated
  sc.actuator_limits.freeze_adaptation_when_saturated = false;
  const SimResult wind = simulate(sc);
  int moved = 0;
  for (std::size_t i = 0; i + 1 < wind.trace.size(); ++i)
    if (wind.trace[i].saturated && wind.trace[i + 1].theta_hat != wind.trace[i].theta_hat) ++moved;
  EXPECT_GT(moved, 10);
}

TEST(ActuatorLimits, ContinuousModeClampsToo) {
  Scenario sc = test::builtin("parallel");
  sc.actuator_limits.wheel_torque_n_m = 2.5;
  const SimResult r = simulate(sc);
  ASSERT_EQ(r.summary.status, Status::kOk);
  EXPECT_LE(r.summary.peak_abs_wheel_torque.right_n_m, 2.5 + 1e-12);
  EXPECT_GT(r.summary.saturated_fraction, 0.0);
}

TEST(SampledData, RejectsBadRatesWithExactMessages) {
  Scenario sc = test::builtin("circle");
  sc.control.rate_hz = 5.0;
  try {
    simulate(sc);
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_STREQ(e.what(), "control.rate_hz: 5: must be continuous or between 10 and 10000 Hz");
  }
  sc.control.rate_hz = 0.0;
  sc.plant.kind = PlantKind::kMujoco;
  try {
    simulate(sc);
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_STREQ(e.what(),
                 "control.rate_hz: continuous: plant.type mujoco runs a sampled-data loop: set "
                 "control.rate_hz (10 to 10000 Hz)");
  }
}
