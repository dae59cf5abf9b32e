// Issue 17: the internal model (20) of size q (docs/derivation.md section 18): a constant load
// per channel (q = 4) against the paper's shared constant (q = 3), in the continuous and the
// sampled-data loop, against the closed-form steady state; and the YAML rules for q.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "nhtrack/control/adaptive_torque.hpp"
#include "nhtrack/core/error.hpp"
#include "nhtrack/io/scenario_io.hpp"
#include "nhtrack/sim/simulator.hpp"
#include "test_util.hpp"

using namespace nhtrack;

namespace {

// the paper's oscillator and one constant per channel (force, then torque)
void split_constants(AdaptiveTorqueParams& p) {
  Eigen::MatrixXd e = Eigen::MatrixXd::Zero(4, 4), f(2, 4);
  e(0, 1) = 3.0;
  e(1, 0) = -3.0;
  f << 1, 0, 1, 0, 0, 1, 0, 1;
  p.set_internal_model(e, f, Eigen::MatrixXd::Identity(4, 4), Eigen::VectorXd::Zero(4));
}

// circle (radius 5 m at 1 m/s, so w = 0.2 rad/s) on a plant with viscous friction b_v, b_w that
// the controller does not model: a constant load (b_v v, b_w w) that differs between channels
Scenario loaded_circle(double bv, double bw) {
  Scenario sc = test::builtin("circle");
  sc.duration_s = 600;  // the paper's kinematic law converges slowly on the circle
  sc.robot.friction_v_n_s_per_m = bv;
  sc.robot.friction_w_n_m_s = bw;
  return sc;
}

double final_position_error(const SimResult& r) {
  return std::hypot(r.summary.final_error.x_e, r.summary.final_error.y_e);
}

}  // namespace

// At steady state on the circle (dv*/dt = dw*/dt = 0, e = 0) the plant's
// M_bar dx2/dt = tau_bar + tau_d - G = 0 with tau_bar = -F tau_m_hat, so
// F tau_m_hat = tau_d - G: the oscillator states carry (sin 3t, cos 3t) and the constants
// tau_m_hat[2] -> 10 - b_v v, tau_m_hat[3] -> 10 - b_w w (the paper's offset is 10 in both).
TEST(InternalModel, SplitConstantsConvergeToEachChannelsLoad) {
  const double bv = 2.0, bw = 0.5, v = 1.0, w = 0.2;
#ifdef NHTRACK_SANITIZED_BUILD
  const double rates[] = {0.0, 100.0};  // 600 s at 1 kHz is a Release-only cost
#else
  const double rates[] = {0.0, 1000.0, 100.0};
#endif
  for (double rate : rates) {
    Scenario sc = loaded_circle(bv, bw);
    split_constants(sc.torque_controller);
    sc.control.rate_hz = rate;
    if (rate > 0) sc.control.estimator_update = EstimatorUpdate::kExactHold;
    const SimResult r = simulate(sc, {false});
    ASSERT_EQ(r.summary.status, Status::kOk) << rate << " " << r.summary.message;
    EXPECT_NEAR(r.summary.final_tau_m_hat(2), 10.0 - bv * v, 1e-3) << rate;
    EXPECT_NEAR(r.summary.final_tau_m_hat(3), 10.0 - bw * w, 1e-3) << rate;
    EXPECT_LT(final_position_error(r), 1e-4) << rate;
  }
}

// the paper's q = 3 cannot: one constant for both channels leaves a steady error, which q = 4
// removes (both runs otherwise identical)
TEST(InternalModel, SharedConstantLeavesASteadyErrorThatSplitConstantsRemove) {
  Scenario shared = loaded_circle(2.0, 0.5);
  Scenario split = shared;
  split_constants(split.torque_controller);
  const SimResult a = simulate(shared, {false}), b = simulate(split, {false});
  ASSERT_EQ(a.summary.status, Status::kOk);
  ASSERT_EQ(b.summary.status, Status::kOk);
  EXPECT_GT(final_position_error(a), 0.01);
  EXPECT_LT(final_position_error(b), 0.01 * final_position_error(a));
  // the shared constant settles between the two channels' loads (8 and 9.9)
  EXPECT_GT(a.summary.final_tau_m_hat(2), 8.0);
  EXPECT_LT(a.summary.final_tau_m_hat(2), 9.9);
  EXPECT_EQ(a.summary.final_tau_m_hat(3), 0.0);  // the unused slot
}

// The paper's load (the same offset 10 in both channels, no friction) is in both models: q = 4
// finds it in each channel's constant, q = 3 in the shared one.
TEST(InternalModel, SplitConstantsFindASharedLoadInEachChannel) {
  Scenario shared = loaded_circle(0.0, 0.0);
  Scenario split = shared;
  split_constants(split.torque_controller);
  const SimResult a = simulate(shared, {false}), b = simulate(split, {false});
  EXPECT_NEAR(a.summary.final_tau_m_hat(2), 10.0, 1e-3);
  EXPECT_NEAR(b.summary.final_tau_m_hat(2), 10.0, 1e-3);
  EXPECT_NEAR(b.summary.final_tau_m_hat(3), 10.0, 1e-3);
  EXPECT_LT(final_position_error(a), 1e-4);
  EXPECT_LT(final_position_error(b), 1e-4);
}

const char* kSplit =
    "torque_controller={e: [[0, 3, 0, 0], [-3, 0, 0, 0], [0, 0, 0, 0], [0, 0, 0, 0]], "
    "f: [[1, 0, 1, 0], [0, 1, 0, 1]], p: [1, 1, 2, 3], tau_m_hat0: [0, 0, 1, 2]}";

TEST(InternalModel, YamlReadsAFourStateModelAndRoundTrips) {
  const std::vector<Override> ov = {parse_override(kSplit)};
  const Scenario sc = load_scenario_file(test::scenario_path("circle"), ov);
  EXPECT_EQ(sc.torque_controller.q(), 4);
  EXPECT_EQ(sc.torque_controller.p(3, 3), 3.0);
  EXPECT_EQ(sc.torque_controller.f(1, 3), 1.0);
  EXPECT_EQ(sc.torque_controller.e(1, 0), -3.0);
  EXPECT_EQ(sc.torque_controller.tau_m_hat0(3), 2.0);
  const Scenario back = load_scenario_text(scenario_to_yaml(sc), "back.yaml");
  EXPECT_EQ(back.torque_controller.q(), 4);
  EXPECT_EQ(back.torque_controller.e, sc.torque_controller.e);
  EXPECT_EQ(back.torque_controller.f, sc.torque_controller.f);
  EXPECT_EQ(back.torque_controller.p, sc.torque_controller.p);
  EXPECT_EQ(back.torque_controller.tau_m_hat0, sc.torque_controller.tau_m_hat0);
  // and back to the paper's size in a later layer
  const std::vector<Override> ov3 = {
      parse_override(kSplit),
      parse_override("torque_controller={e: [[0, 3, 0], [-3, 0, 0], [0, 0, 0]], "
                     "f: [[1, 0, 1], [0, 1, 1]], p: [1, 1, 1], tau_m_hat0: [0, 0, 0]}")};
  const Scenario sc3 = load_scenario_file(test::scenario_path("circle"), ov3);
  const Scenario paper = test::builtin("circle");
  EXPECT_EQ(sc3.torque_controller.q(), 3);
  EXPECT_EQ(sc3.torque_controller.e, paper.torque_controller.e);
  EXPECT_EQ(sc3.torque_controller.f, paper.torque_controller.f);
  EXPECT_EQ(sc3.torque_controller.p, paper.torque_controller.p);
}

TEST(InternalModel, ChangingTheSizeNeedsEveryMatrixOfTheNewSize) {
  auto error = [](const std::string& set) -> std::string {
    try {
      const std::vector<Override> ov = {parse_override(set)};
      load_scenario_file(test::scenario_path("circle"), ov);
    } catch (const InvalidInput& e) {
      return e.what();
    }
    return "";
  };
  const std::string e4 = "torque_controller.e=[[0, 3, 0, 0], [-3, 0, 0, 0], [0, 0, 0, 0], [0, 0, 0, 0]]";
  EXPECT_EQ(error(e4),
            "--set " + e4 + ": torque_controller.f: (missing): is required when "
            "torque_controller.e changes the internal model's size to q = 4 (E q x q, F 2 x q, "
            "P q x q, tau_m_hat0 q entries)");
  const std::string short_f =
      "torque_controller={e: [[0, 3, 0, 0], [-3, 0, 0, 0], [0, 0, 0, 0], [0, 0, 0, 0]], "
      "f: [[1, 0, 1], [0, 1, 1]], p: [1, 1, 1, 1], tau_m_hat0: [0, 0, 0, 0]}";
  EXPECT_EQ(error(short_f), "--set " + short_f +
                                ": torque_controller.f[0]: [1, 0, 1]: must have 4 entries (has 3)");
  const std::string e5 = "torque_controller.e=[[0], [0], [0], [0], [0]]";
  EXPECT_EQ(error(e5), "--set " + e5 + ": torque_controller.e: [[0], [0], [0], [0], [0]]: must be "
                       "q lists of q numbers, q from 1 to 4 (the internal model's size)");
}

// the rules of validate() for q: P E + E^T P <= 0 on the q x q block, padding inert
TEST(InternalModel, ValidateChecksTheFourStateBlock) {
  AdaptiveTorqueParams p;
  split_constants(p);
  EXPECT_NO_THROW(p.validate());
  AdaptiveTorqueParams unstable = p;
  unstable.e(3, 3) = 0.5;  // an unstable constant state
  try {
    unstable.validate();
    ADD_FAILURE() << "accepted";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("torque_controller.e: [[0, 3, 0, 0], [-3, 0, 0, 0], "
                                         "[0, 0, 0, 0], [0, 0, 0, 0.5]]: P E + E^T P must be "
                                         "negative semidefinite (largest eigenvalue 1)"),
              std::string::npos)
        << e.what();
  }
  AdaptiveTorqueParams padded;  // q = 3 with a nonzero 4th column of F
  padded.f(0, 3) = 1.0;
  EXPECT_THROW(padded.validate(), InvalidInput);
}

namespace {

// P^{-1} F^T with a fixed-size q x q LDLT (what adaptive_torque.cpp computed before it padded
// to 4 x 4), zero rows beyond q
template <int Q>
Eigen::Matrix<double, 4, 2> gain_q(const Eigen::MatrixXd& p, const Eigen::MatrixXd& f) {
  const Eigen::Matrix<double, Q, Q> pq = p;
  const Eigen::Matrix<double, 2, Q> fq = f;
  Eigen::Matrix<double, 4, 2> g = Eigen::Matrix<double, 4, 2>::Zero();
  g.topRows<Q>() = pq.ldlt().solve(fq.transpose());
  return g;
}

Eigen::Matrix<double, 4, 2> q_by_q_gain(const Eigen::MatrixXd& p, const Eigen::MatrixXd& f) {
  switch (p.rows()) {
    case 1: return gain_q<1>(p, f);
    case 2: return gain_q<2>(p, f);
    case 3: return gain_q<3>(p, f);
    default: return gain_q<4>(p, f);
  }
}

}  // namespace

// The gain P^{-1} F^T is computed as one 4 x 4 LDLT of the padded P (adaptive_torque.cpp).
// It must equal the q x q solve bit for bit, for every q, with P not diagonal: the rate (20)
// at tau_m_hat = 0 is P^{-1} F^T e.
TEST(InternalModel, PaddedGainEqualsTheQByQSolveBitForBit) {
  std::mt19937_64 rng(20261218);
  std::normal_distribution<double> n(0.0, 2.0);
  const AdaptiveTorqueParams circle = test::builtin("circle").torque_controller;
  long compared = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const int q = 1 + trial % 4;
    Eigen::MatrixXd b(q, q), f(2, q);
    for (int i = 0; i < q; ++i)
      for (int j = 0; j < q; ++j) b(i, j) = n(rng);
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < q; ++j) f(i, j) = n(rng);
    const Eigen::MatrixXd p = b * b.transpose() + 0.1 * Eigen::MatrixXd::Identity(q, q);
    AdaptiveTorqueParams params = circle;
    params.set_internal_model(Eigen::MatrixXd::Zero(q, q), f, p, Eigen::VectorXd::Zero(q));
    const AdaptiveTorqueController c(params);
    const Vec2 e(n(rng), n(rng));
    Vec4 theta_dot, tau_dot;
    c.rates(Mat24::Zero(), e, Vec4::Zero(), Vec4::Zero(), theta_dot, tau_dot);
    const Vec4 want = q_by_q_gain(p, f) * e;
    for (int i = 0; i < 4; ++i) {
      EXPECT_EQ(tau_dot(i), want(i)) << "q = " << q << ", trial " << trial << ", entry " << i;
      ++compared;
    }
  }
  EXPECT_EQ(compared, 1600);
}
