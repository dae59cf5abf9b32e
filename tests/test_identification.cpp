// Excitation and uncertainty of the estimators (include/nhtrack/control/estimator.hpp,
// docs/derivation.md section 20): the windowed information matrix against its closed form, the
// standard deviations against the scatter of the windowed least-squares estimate over seeds,
// and, closed loop, a circle that cannot excite M and I (not_excited, the estimates held) next
// to a figure eight that excites everything (the truth within 3 sd).
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <complex>
#include <random>
#include <string>
#include <vector>

#include "nhtrack/control/estimator.hpp"
#include "nhtrack/io/scenario_io.hpp"
#include "nhtrack/sim/simulator.hpp"
#include "test_util.hpp"

namespace nhtrack {
namespace {

constexpr double kR = 0.22;  // half track [m]: N = diag(1, 1/R^2)

ResolvedEstimator window_params(double window_s) {
  ResolvedEstimator r;
  r.type = EstimatorType::kLeastSquares;
  r.filter_time_constant_s = 0.2;
  r.weight = Vec2(1.0, 1.0 / (kR * kR));
  r.column_scale = Vec4(150.0, 40.0 / kR, 1.0, 1.0);
  r.identification_window_s = window_s;
  r.min_excitation = 0.02;
  r.hold_unexcited = true;
  return r;
}

// int_0^t e^-(t - u)/T e^(i a u) du = (e^(i a t) - e^-t/T) / (1/T + i a)
std::complex<double> weighted(double a, double t, double tw) {
  const std::complex<double> i(0.0, 1.0);
  return (std::exp(i * a * t) - std::exp(-t / tw)) / (1.0 / tw + i * a);
}

// W = [[A sin(om t), 0], [C, B cos(om t)]] (force row, yaw-torque row):
//   J00 = A^2 int e sin^2 + N1 C^2 int e,   J11 = N1 B^2 int e cos^2,   J01 = N1 C B int e cos,
// with sin^2 = (1 - cos 2 om t)/2, cos^2 = (1 + cos 2 om t)/2.
TEST(Identification, InformationMatrixMatchesItsClosedForm) {
  const double a = 2.0, b = 0.5, c = 0.8, om = 1.3, tw = 5.0, h = 1e-3, t_end = 7.0;
  const ResolvedEstimator r = window_params(tw);
  EstimatorState s;
  const double decay = std::exp(-h / tw);
  const long n = std::lround(t_end / h);
  for (long k = 1; k <= n; ++k) {
    const double t = k * h;
    Mat24 w = Mat24::Zero();
    w(0, 0) = a * std::sin(om * t);
    w(1, 0) = c;
    w(1, 1) = b * std::cos(om * t);
    advance_information(r, 2, w, Vec2(0.0, 0.0), decay, s);
  }
  const double n1 = r.weight(1);
  const double one = tw * (1.0 - std::exp(-t_end / tw));
  const double cos2 = weighted(2.0 * om, t_end, tw).real(), cos1 = weighted(om, t_end, tw).real();
  Mat2 j;
  j << a * a * 0.5 * (one - cos2) + n1 * c * c * one, n1 * c * b * cos1, n1 * c * b * cos1, n1 * b * b * 0.5 * (one + cos2);
  for (int i = 0; i < 2; ++i)
    for (int k = 0; k < 2; ++k) EXPECT_NEAR(s.information(i, k), j(i, k), 2e-3 * j.norm()) << i << k;
  EXPECT_EQ(s.information.bottomRows<2>(), (Eigen::Matrix<real, 2, 4>::Zero()));
  // the smallest eigenvalue of Jc = S^-1 J S^-1 / T_w, from the closed form's
  const Mat2 jc = Vec2(1.0 / r.column_scale(0), 1.0 / r.column_scale(1)).asDiagonal() * j *
                  Vec2(1.0 / r.column_scale(0), 1.0 / r.column_scale(1)).asDiagonal() / tw;
  Eigen::SelfAdjointEigenSolver<Mat2> eig;
  eig.computeDirect(jc);
  Identification id;
  identify(r, 2, s, id);
  EXPECT_TRUE(id.available);
  EXPECT_NEAR(id.min_eigenvalue, eig.eigenvalues()(0), 3e-3 * eig.eigenvalues()(0));
}

// Without acceleration in the force row (a circle: W's mass column is zero) the mass is not
// excited: its sd is +inf and the hold projector removes any change of M_hat, while I_hat's
// changes pass unchanged.
TEST(Identification, AnUnexcitedParameterIsHeld) {
  const ResolvedEstimator r = window_params(5.0);
  EstimatorState s;
  for (int k = 0; k < 2000; ++k) {
    Mat24 w = Mat24::Zero();
    w(1, 1) = 3.0 * std::sin(0.01 * k);  // yaw acceleration [rad/s^2]
    advance_information(r, 2, w, Vec2(0.5, 0.1), std::exp(-0.01 / 5.0), s);
  }
  Identification id;
  identify(r, 2, s, id);
  EXPECT_EQ(id.excited, 2u);
  EXPECT_EQ(id.sd(0), std::numeric_limits<real>::infinity());
  EXPECT_GT(id.sd(1), 0.0);
  EXPECT_LT(id.sd(1), 1.0);
  const Vec4 dm = id.hold * Vec4(1.0, 0.0, 0.0, 0.0), di = id.hold * Vec4(0.0, 1.0, 0.0, 0.0);
  EXPECT_LT(dm.norm(), 1e-12);
  EXPECT_LT((di - Vec4(0.0, 1.0, 0.0, 0.0)).norm(), 1e-12);
  // hold_unexcited false: the projector is the identity, the sd the same
  ResolvedEstimator free = r;
  free.hold_unexcited = false;
  Identification id2;
  identify(free, 2, s, id2);
  EXPECT_EQ(id2.hold, Mat4::Identity());
  EXPECT_EQ(id2.sd(1), id.sd(1));
}

// The sd is that of the exponentially weighted least-squares estimate from the window's data,
// with a residual correlated over the filter's T_s. Over 300 seeds of y = W Theta + n, n white
// noise through 1/(T_s s + 1), the scatter of that estimate (computed here from the data) and
// the mean reported sd agree within 15 % (measured 1.02 and 0.99).
TEST(Identification, SdMatchesTheScatterOfTheWindowedEstimate) {
  const double tw = 4.0, h = 0.01, ts = 0.2;
  ResolvedEstimator r = window_params(tw);
  r.filter_time_constant_s = ts;
  const Vec2 theta(18.0, 0.9);
  const double decay = std::exp(-h / tw), fd = std::exp(-h / ts);
  const int seeds = 300;
  const long steps = static_cast<long>(4.0 * tw / h);
  std::vector<Vec2> est;
  Vec2 sd_sum = Vec2::Zero();
  for (int seed = 0; seed < seeds; ++seed) {
    std::mt19937_64 gen(1000 + seed);
    std::normal_distribution<double> n01;
    EstimatorState s;
    Mat2 j = Mat2::Zero();
    Vec2 rhs = Vec2::Zero();
    Vec2 noise = Vec2::Zero();
    const double sigma_f = 3.0, sigma_t = 0.4;  // the filtered noise's sd [N], [N m]
    for (long k = 1; k <= steps; ++k) {
      const double t = k * h;
      Mat24 w = Mat24::Zero();
      w(0, 0) = 20.0 * std::sin(1.1 * t) + 5.0;
      w(1, 1) = 4.0 * std::cos(0.7 * t);
      w(1, 0) = 0.3 * std::sin(0.4 * t);
      // first-order filtered white noise with stationary sd sigma
      const double g = std::sqrt(1.0 - fd * fd);
      noise(0) = fd * noise(0) + g * sigma_f * n01(gen);
      noise(1) = fd * noise(1) + g * sigma_t * n01(gen);
      if (k == 1) noise = Vec2(sigma_f * n01(gen), sigma_t * n01(gen));
      const Vec2 y = w.leftCols<2>() * theta + noise;
      const Vec2 eps = w.leftCols<2>() * theta - y;
      advance_information(r, 2, w, eps, decay, s);
      // the windowed estimate, independently: weights e^-(t - t_k)/T_w
      const Mat2 wn = w.leftCols<2>().transpose() * r.weight.asDiagonal();
      j = decay * j + wn * w.leftCols<2>();
      rhs = decay * rhs + wn * y;
    }
    Identification id;
    identify(r, 2, s, id);
    ASSERT_EQ(id.excited, 3u);
    sd_sum += id.sd.head<2>();
    est.push_back(j.ldlt().solve(rhs));
  }
  Vec2 mean = Vec2::Zero(), var = Vec2::Zero();
  for (const Vec2& e : est) mean += e / seeds;
  for (const Vec2& e : est) var += (e - mean).cwiseAbs2() / (seeds - 1);
  for (int i = 0; i < 2; ++i) {
    const double scatter = std::sqrt(var(i)), reported = sd_sum(i) / seeds;
    std::printf("parameter %d: scatter %.4g, reported sd %.4g (ratio %.3f)\n", i, scatter, reported,
                reported / scatter);
    EXPECT_GT(reported / scatter, 0.85) << i;
    EXPECT_LT(reported / scatter, 1.15) << i;
  }
}

Scenario learn(const std::string& type, const std::string& reference, double duration_s, bool hold) {
  std::vector<Override> o = {parse_override("torque_controller.estimator.type=" + type),
                             parse_override("duration_s=" + std::to_string(duration_s)),
                             parse_override("output_dt_s=10")};
  if (!hold) o.push_back(parse_override("torque_controller.estimator.hold_unexcited=false"));
  if (reference == "circle") {
    o.push_back(parse_override(
        "reference={type: circle, center_x_m: 0, center_y_m: 0, radius_m: 2, speed_m_per_s: 0.5, "
        "direction: ccw, theta0_rad: 0}"));
    o.push_back(parse_override("initial_state={x_m: 2, y_m: -0.2, theta_rad: 1.5, v_m_per_s: 0, w_rad_per_s: 0}"));
  }
  return load_scenario_file(std::string(NHTRACK_SOURCE_DIR) + "/tests/data/learn_18kg.yaml", o);
}

bool has_warning(const Summary& s, const std::string& code, std::string* message = nullptr) {
  for (const RunWarning& w : s.warnings)
    if (w.code == code) {
      if (message) *message = w.message;
      return true;
    }
  return false;
}

// The 18 kg robot of tests/data/learn_18kg.yaml (field profile, 100 Hz, estimates 30 % high) on
// a circle at constant speed, for 30 min: the commanded acceleration is zero, so M and I are not
// excited (the friction is, by the two wheel speeds). With least squares' defaults the warning
// names M and I, their estimates stay within 1 % after the first minute, and the RMS position
// error after it is <= 5 mm. Side by side, hold_unexcited false lets them move by more.
TEST(Identification, CircleExcitesNeitherMassNorInertiaAndTheEstimatesHold) {
#ifdef NHTRACK_SANITIZED_BUILD
  // the same code paths, shorter (Coulomb time stepping under ASan): 5 min, least squares
  const double duration_s = 300.0;
  const std::vector<const char*> types = {"least_squares"};
#else
  const double duration_s = 1800.0;
  const std::vector<const char*> types = {"least_squares", "composite"};
#endif
  for (const char* type : types) {
    const SimResult held = simulate(learn(type, "circle", duration_s, true));
    const Summary& s = held.summary;
    ASSERT_EQ(s.status, Status::kOk) << s.message;
    std::string msg;
    ASSERT_TRUE(has_warning(s, "not_excited", &msg)) << type;
    EXPECT_NE(msg.find("this reference does not excite mass_kg, yaw_inertia_kg_m2 ("), std::string::npos) << msg;
    EXPECT_EQ(msg.find("friction"), std::string::npos) << msg;
    ASSERT_TRUE(s.identification.available);
    EXPECT_EQ(s.identification.sd(0), std::numeric_limits<double>::infinity());
    EXPECT_EQ(s.identification.sd(1), std::numeric_limits<double>::infinity());
    EXPECT_TRUE(std::isfinite(s.identification.sd(2)));
    // from the row at 60 s to the end
    const TraceRow& a = held.trace[6];
    ASSERT_NEAR(a.t, 60.0, 1e-9);
    const TraceRow& b = held.trace.back();
    const double move_m = std::abs(b.theta_hat(0) / a.theta_hat(0) - 1.0);
    const double move_i = std::abs(b.theta_hat(1) / a.theta_hat(1) - 1.0);
    double sq = 0.0;
    int n = 0;
    for (std::size_t k = 6; k < held.trace.size(); ++k, ++n)
      sq += held.trace[k].error.x_e * held.trace[k].error.x_e + held.trace[k].error.y_e * held.trace[k].error.y_e;
    const double rms = std::sqrt(sq / n);
    EXPECT_LT(move_m, 0.01) << type;
    EXPECT_LT(move_i, 0.01) << type;
    EXPECT_LE(rms, 0.005) << type;
    const SimResult free = simulate(learn(type, "circle", duration_s, false));
    const TraceRow& fa = free.trace[6];
    const TraceRow& fb = free.trace.back();
    const double free_m = std::abs(fb.theta_hat(0) / fa.theta_hat(0) - 1.0);
    const double free_i = std::abs(fb.theta_hat(1) / fa.theta_hat(1) - 1.0);
    std::printf("%s on the circle, 60 s to %g s: M_hat moves %.3g %%, I_hat %.3g %% (held); %.3g %%, %.3g %% "
                "(hold_unexcited false); RMS position error %.3g mm\n",
                type, duration_s, 100 * move_m, 100 * move_i, 100 * free_m, 100 * free_i, 1e3 * rms);
    EXPECT_GT(std::max(free_m, free_i), 10.0 * std::max(move_m, move_i)) << type;
  }
}

// The figure eight excites every parameter: no not_excited warning, and with least squares the
// true M and I lie within 3 sd of the estimates after 10 min.
TEST(Identification, FigureEightExcitesEverythingAndTheTruthIsWithinThreeSd) {
#ifdef NHTRACK_SANITIZED_BUILD
  GTEST_SKIP() << "10 min with Coulomb time stepping: Release only (the circle test runs these paths)";
#endif
  const Summary s = simulate(learn("least_squares", "eight", 600.0, true), {false}).summary;
  ASSERT_EQ(s.status, Status::kOk) << s.message;
  EXPECT_FALSE(has_warning(s, "not_excited"));
  ASSERT_TRUE(s.identification.available);
  EXPECT_EQ(s.identification.excited, 15u);
  const double zm = (s.final_theta_hat(0) - 18.0) / s.identification.sd(0);
  const double zi = (s.final_theta_hat(1) - 0.9) / s.identification.sd(1);
  std::printf("M_hat %.4g +- %.3g kg (%.2f sd from 18), I_hat %.4g +- %.3g kg m^2 (%.2f sd from 0.9)\n",
              s.final_theta_hat(0), s.identification.sd(0), zm, s.final_theta_hat(1), s.identification.sd(1), zi);
  EXPECT_LE(std::abs(zm), 3.0);
  EXPECT_LE(std::abs(zi), 3.0);
  // the sd is not vacuous: below 2 % of M and 5 % of I
  EXPECT_LT(s.identification.sd(0), 0.02 * 18.0);
  EXPECT_LT(s.identification.sd(1), 0.05 * 0.9);
}

TEST(Identification, BadSettingsAreRefusedByName) {
  auto err = [](const std::string& key_value) {
    return test::invalid_input_of([&] {
      const std::vector<Override> o = {parse_override("torque_controller.estimator.type=least_squares"),
                                       parse_override(key_value)};
      load_scenario_file(std::string(NHTRACK_SOURCE_DIR) + "/tests/data/learn_18kg.yaml", o);
    });
  };
  EXPECT_EQ(err("torque_controller.estimator.min_excitation=0"),
            "--set torque_controller.estimator.min_excitation=0: torque_controller.estimator.min_excitation: 0: "
            "must be finite and > 0");
  EXPECT_EQ(err("torque_controller.estimator.identification_window_s=-1"),
            "--set torque_controller.estimator.identification_window_s=-1: "
            "torque_controller.estimator.identification_window_s: -1: must be finite and > 0 [s]");
}

}  // namespace
}  // namespace nhtrack

namespace nhtrack {
namespace {

// A nominal outside its own projection box (issue 31: field_circle's inertia box [2.5, 15]
// kg m^2 kept a user's 0.9 out, and nothing warned): validate and every run warn, naming the
// field, its value and the box.
TEST(ScenarioWarnings, ANominalOutsideItsOwnBoxIsNamed) {
  const std::vector<Override> o = {parse_override("torque_controller.estimator.type=least_squares"),
                                   parse_override("torque_controller.nominal_mass_kg=18"),
                                   parse_override("torque_controller.nominal_yaw_inertia_kg_m2=0.9")};
  Scenario sc = load_scenario("field_circle", o);
  std::vector<RunWarning> w = scenario_warnings(sc);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(w[0].code, "nominal_outside_box");
  EXPECT_EQ(w[0].message,
            "torque_controller.nominal_yaw_inertia_kg_m2: 0.9 kg m^2 lies outside its own projection box "
            "torque_controller.projection.yaw_inertia_kg_m2 [2.5, 15]: the estimate is kept in the box, so a "
            "robot with this value could never be matched");
  // robust.theta0 too (theta_hat0 outside its box is an error already); inside, nothing
  const std::vector<Override> o2 = {parse_override("torque_controller.robust.theta0=[4, 6, 0, 0]")};
  w = scenario_warnings(load_scenario("field_circle", o2));
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(w[0].message.substr(0, 41), "torque_controller.robust.theta0[0]: 4 kg ");
  EXPECT_TRUE(scenario_warnings(load_scenario("field_circle")).empty());
}

}  // namespace
}  // namespace nhtrack

namespace nhtrack {
namespace {

// The projection boxes and the leakage's theta0, when not given, are derived from the nominals
// (never from robot.*): [M_nom / 3, 3 M_nom], [I_nom / 3, 3 I_nom], theta0 = (M_nom, I_nom, 0, 0);
// without a nominal they are required, and the message says how to get them.
TEST(ScaledDefaults, BoxesAndTheta0ComeFromTheNominals) {
  const std::vector<Override> o = {parse_override("torque_controller.projection={enabled: true}"),
                                   parse_override("torque_controller.robust={leakage: sigma, sigma_per_s: 0.01}"),
                                   parse_override("robot.mass_kg=50")};
  const Scenario sc =
      load_scenario_file(std::string(NHTRACK_SOURCE_DIR) + "/tests/data/learn_18kg.yaml", o);
  const AdaptiveTorqueParams& tc = sc.torque_controller;
  EXPECT_EQ(tc.effective_projection_mass_kg(), Vec2(23.4 / 3.0, 3.0 * 23.4));
  EXPECT_EQ(tc.effective_projection_yaw_inertia_kg_m2(), Vec2(1.17 / 3.0, 3.0 * 1.17));
  EXPECT_EQ(tc.effective_theta0(), Vec4(23.4, 1.17, 0.0, 0.0));
  // in use: an estimate pushed out of the box is clamped to the derived face
  const AdaptiveTorqueController c(tc.with_geometry(0.08, 0.22));
  Vec4 th(500.0, 0.01, 0.0, 0.0);
  c.clamp_to_box(th);
  EXPECT_EQ(th(0), 3.0 * 23.4);
  EXPECT_EQ(th(1), 1.17 / 3.0);
  // given boxes win
  const std::vector<Override> o2 = {
      parse_override("torque_controller.projection={enabled: true, mass_kg: [10, 40], yaw_inertia_kg_m2: [0.5, 2]}")};
  const Scenario sc2 = load_scenario_file(std::string(NHTRACK_SOURCE_DIR) + "/tests/data/learn_18kg.yaml", o2);
  EXPECT_EQ(sc2.torque_controller.effective_projection_mass_kg(), Vec2(10.0, 40.0));
  // no nominal: required, and said how
  const std::string msg = test::invalid_input_of([] {
    const std::vector<Override> o3 = {parse_override("torque_controller.projection={enabled: true}"),
                                      parse_override("torque_controller.theta_hat0=[10, 5]")};
    load_scenario("circle", o3);
  });
  EXPECT_NE(msg.find("torque_controller.projection.mass_kg: (missing): is required when "
                     "torque_controller.projection.enabled is true ([min, max]), unless "
                     "torque_controller.nominal_mass_kg is given (the box is then [nominal / 3, 3 nominal])"),
            std::string::npos)
      << msg;
}

}  // namespace
}  // namespace nhtrack
