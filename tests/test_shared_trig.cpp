// The cheaper right-hand side and observation: sines and cosines computed once and shared
// between the layers (SharedTrig, ReferenceSample::has_trig, the disturbance's multiple-angle
// recurrence), and observations on the output grid computed once. Each shortcut is checked
// against the direct formula it replaces.
#include <gtest/gtest.h>

#include <cmath>

#include "nhtrack/sim/closed_loop.hpp"
#include "nhtrack/sim/simulator.hpp"
#include "test_util.hpp"

using namespace nhtrack;

TEST(SharedTrig, ReferenceSinAndCosAreThoseOfItsHeading) {
  const Primitive prims[] = {LinePrimitive{1, 2, 2.3, 3},
                             ArcPrimitive{1, -1, 2, 1.5, false, 0.4},
                             ArcPrimitive{0, 0, 5, 1, true, 0},
                             ParallelPrimitive{5, 4, 0.1},
                             ParallelPrimitive{2, 7, 0.3}};
  test::Rng rng(3);
  int checked = 0;
  for (const Primitive& p : prims) {
    const double span = std::holds_alternative<ParallelPrimitive>(p)
                            ? std::get<ParallelPrimitive>(p).duration_s()
                            : 50.0;
    for (int i = 0; i < 200; ++i) {
      const double tau = i == 0 ? 0.0 : i == 1 ? span : rng.uniform(0.0, span);
      const ReferenceSample r = sample_primitive(p, tau);
      ASSERT_TRUE(r.has_trig) << primitive_name(p);
      EXPECT_NEAR(r.sin_theta, std::sin(r.theta), 1e-15) << primitive_name(p) << " " << tau;
      EXPECT_NEAR(r.cos_theta, std::cos(r.theta), 1e-15) << primitive_name(p) << " " << tau;
      ++checked;
    }
  }
  EXPECT_EQ(checked, 1000);
  // turn and hold do not have them for free
  EXPECT_FALSE(sample_primitive(TurnPrimitive{0, 0, 1, 0.5}, 2.0).has_trig);
  EXPECT_FALSE(sample_primitive(HoldPrimitive{0, 0, 1}, 2.0).has_trig);
}

TEST(SharedTrig, ControllersGiveTheSameCommandWithSharedValues) {
  test::Rng rng(11);
  const Reference ref = Reference::parallel_parking(5, 4, 0.1);
  PaperControllerParams pp;
  pp.t0_s = 0.7;  // sin(t - t0) from sin t by the angle difference
  const VelocityController ctrl[] = {PaperVelocityController(pp),
                                     KanayamaVelocityController(KanayamaControllerParams{})};
  for (int i = 0; i < 300; ++i) {
    const double t = rng.uniform(0.1, 15.0);
    ReferenceSample r = ref.sample(t, 0);
    const Pose q{r.x + rng.uniform(-3, 3), r.y + rng.uniform(-3, 3), r.theta + rng.uniform(-9, 9)};
    const Velocity x2{rng.uniform(-2, 2), rng.uniform(-1, 1)};
    // the direct values: sin and cos of theta, theta_r and t, each by its own call
    SharedTrig direct{std::sin(q.theta), std::cos(q.theta), std::sin(r.theta),
                      std::cos(r.theta), std::sin(t),       std::cos(t)};
    const SharedTrig tr = shared_trig(t, q, r);
    EXPECT_NEAR(tr.sin_theta_r, direct.sin_theta_r, 1e-15);
    EXPECT_NEAR(tr.cos_theta_r, direct.cos_theta_r, 1e-15);
    const TrackingError a = tracking_error(q, r, tr);
    // (9) written out
    const double dx = r.x - q.x, dy = r.y - q.y;
    EXPECT_NEAR(a.x_e, std::cos(q.theta) * dx + std::sin(q.theta) * dy, 1e-13);
    EXPECT_NEAR(a.y_e, -std::sin(q.theta) * dx + std::cos(q.theta) * dy, 1e-13);
    EXPECT_DOUBLE_EQ(a.theta_e, r.theta - q.theta);
    for (const VelocityController& c : ctrl) {
      VelocityCommand shared, own;
      compute(c, t, q, x2, r, tr, shared);
      // the reference without its free sin/cos: the controller computes all of them itself
      ReferenceSample bare = r;
      bare.has_trig = false;
      compute(c, t, q, x2, bare, own);
      EXPECT_NEAR(shared.v, own.v, 1e-12 * (1 + std::abs(own.v)));
      EXPECT_NEAR(shared.w, own.w, 1e-12 * (1 + std::abs(own.w)));
      EXPECT_NEAR(shared.v_dot, own.v_dot, 1e-11 * (1 + std::abs(own.v_dot)));
      EXPECT_NEAR(shared.w_dot, own.w_dot, 1e-11 * (1 + std::abs(own.w_dot)));
      const Velocity k = command(c, t, q, r, tr);
      EXPECT_NEAR(k.v, own.v, 1e-12 * (1 + std::abs(own.v)));
      EXPECT_NEAR(k.w, own.w, 1e-12 * (1 + std::abs(own.w)));
    }
  }
}

TEST(SharedTrig, DisturbanceFromSharedSinCosMatchesItsFormula) {
  for (double om : {3.0, 1.0, 7.0, 2.5, 16.0, 17.0}) {
    DisturbanceParams p;
    p.frequency_rad_per_s = om;
    const Disturbance d{p};
    for (double t : {0.0, 0.3, 1.7, 12.0, 39.9, 400.0, 1000.0}) {
      // tau_bar_d = (10 + sin(om t) + 10 e^{-t} sin t, 10 + cos(om t) + 10 e^{-t^2})
      const Vec2 want(10 + std::sin(om * t) + 10 * std::exp(-t) * std::sin(t),
                      10 + std::cos(om * t) + 10 * std::exp(-t * t));
      const Vec2 got = d.tau_bar_d(t, std::sin(t), std::cos(t));
      EXPECT_NEAR(got(0), want(0), 1e-14 * (1 + t)) << om << " " << t;
      EXPECT_NEAR(got(1), want(1), 1e-14 * (1 + t)) << om << " " << t;
      EXPECT_EQ(d.tau_bar_d(t), got);
    }
  }
}

TEST(SharedTrig, RhsEqualsTheLawsWrittenOut) {
  // the right-hand side from the shared values against pose_rate, the controller and the
  // disturbance each called on its own
  for (const char* name : {"parallel", "garage", "line", "circle", "regulation"}) {
    const Scenario sc = test::builtin(name);
    ClosedLoop loop(sc);
    test::Rng rng(5);
    for (std::size_t k = 0; k < loop.reference().num_pieces(); ++k) {
      loop.set_piece(k);
      for (int i = 0; i < 20; ++i) {
        const double t = loop.reference().piece_start(k) + rng.uniform(0.0, 0.9);
        State s = loop.initial_state();
        for (std::size_t j = 0; j < 5; ++j) s[j] += rng.uniform(-1, 1);
        s[5] = rng.uniform(1, 10);
        s[6] = rng.uniform(1, 5);
        State ds{};
        loop.rhs(s, ds, t);
        const Pose q{s[0], s[1], s[2]};
        ReferenceSample r = loop.reference().sample(t, k);
        r.has_trig = false;
        VelocityCommand cmd;
        compute(loop.velocity_controller(), t, q, {s[3], s[4]}, r, cmd);
        TorqueOutput out;
        loop.torque_controller().compute({s[3], s[4]}, cmd, Vec4(s[5], s[6], s[7], s[8]),
                                         Vec4(s[9], s[10], s[11], s[12]), out);
        const Vec2 dx2 = velocity_rate(sc.robot, {s[3], s[4]}, out.tau_bar, loop.disturbance().tau_bar_d(t));
        const Pose dq = pose_rate(q, {s[3], s[4]});
        const double want[kStateSize] = {
            dq.x, dq.y, dq.theta, dx2(0), dx2(1), out.theta_hat_dot(0), out.theta_hat_dot(1),
            out.theta_hat_dot(2), out.theta_hat_dot(3), out.tau_m_hat_dot(0), out.tau_m_hat_dot(1),
            out.tau_m_hat_dot(2), out.tau_m_hat_dot(3)};
        for (std::size_t j = 0; j < kStateSize; ++j)
          EXPECT_NEAR(ds[j], want[j], 1e-11 * (1 + std::abs(want[j]))) << name << " " << state_name(j);
      }
    }
  }
}

TEST(Observation, TraceRowsAreTheObservationsOfTheirStates) {
  // every row, whether it came from the dense output, a step end's cached evaluation, or a
  // segment start, equals a fresh observation of the row's own state and time
  for (const char* name : {"garage", "parallel"}) {
    const Scenario sc = test::builtin(name);
    const SimResult res = simulate(sc);
    ClosedLoop loop(sc);
    for (std::size_t i = 0; i < res.trace.size(); i += 7) {
      const TraceRow& row = res.trace[i];
      // the piece in use: right-continuous, so a row at a breakpoint uses the later piece
      loop.set_piece(loop.reference().piece_at(row.t));
      const State s = {row.pose.x,      row.pose.y,      row.pose.theta,  row.x2.v,
                       row.x2.w,        row.theta_hat(0), row.theta_hat(1), row.theta_hat(2),
                       row.theta_hat(3), row.tau_m_hat(0), row.tau_m_hat(1), row.tau_m_hat(2),
                       row.tau_m_hat(3)};
      const Observation o = loop.observe(s, row.t);
      EXPECT_NEAR(o.error.x_e, row.error.x_e, 1e-9) << name << " " << row.t;
      EXPECT_NEAR(o.error.y_e, row.error.y_e, 1e-9) << name << " " << row.t;
      EXPECT_NEAR(o.cmd.w_dot, row.cmd.w_dot, 1e-7 * (1 + std::abs(o.cmd.w_dot))) << name << " " << row.t;
      EXPECT_NEAR(o.torque.tau_bar(0), row.tau_bar(0), 1e-7 * (1 + std::abs(o.torque.tau_bar(0))))
          << name << " " << row.t;
      EXPECT_NEAR(o.tau_d(0), row.tau_d(0), 1e-9) << name << " " << row.t;
      EXPECT_NE(row.tau_d(0), 0.0);  // the trace carries the disturbance
    }
  }
}

TEST(Observation, SummaryIsTheSameWithAndWithoutATrace) {
  // without a trace the grid observations skip the disturbance; nothing else may change
  for (const char* name : {"line", "garage", "parallel", "circle", "regulation"}) {
    const Scenario sc = test::builtin(name);
    const Summary a = simulate(sc, {true}).summary, b = simulate(sc, {false}).summary;
    EXPECT_EQ(a.final_state, b.final_state) << name;
    EXPECT_EQ(a.peak_abs_tau_bar, b.peak_abs_tau_bar) << name;
    EXPECT_EQ(a.rms_error.x_e, b.rms_error.x_e) << name;
    EXPECT_EQ(a.max_abs_error_last_5s.y_e, b.max_abs_error_last_5s.y_e) << name;
    EXPECT_EQ(a.saturated_fraction, b.saturated_fraction) << name;
    EXPECT_EQ(a.integrator.rhs_evals, b.integrator.rhs_evals) << name;
  }
}
