// nhtrack identify's fit (nhtrack/sim/identify.hpp) against closed forms: the filter on
// polynomials, and M, I, c, d recovered from a log whose torques the test computes itself from
// analytic v(t), w(t) (never from the code under test), from wheel speeds and from wheel angles.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <string>

#include "nhtrack/core/error.hpp"
#include "nhtrack/sim/identify.hpp"

using namespace nhtrack;

namespace {

constexpr double kM = 7.3, kI = 0.61, kC = 0.085, kD = 0.031;  // the truth [kg, kg m^2, N m, N m s]
constexpr double kR = 0.07, kHalf = 0.19;                       // r, R [m]
constexpr double kOmegaS = 0.05;                                // sign smoothing [rad/s]

// v = sum a_k sin(f_k t), w = sum b_k sin(g_k t): their derivatives and integrals in closed form
struct Motion {
  double a[3] = {0.4, 0.25, 0.12}, f[3] = {0.37, 0.91, 1.9};
  double b[3] = {0.5, 0.3, 0.2}, g[3] = {0.53, 1.21, 2.7};
  double v(double t) const { return a[0] * std::sin(f[0] * t) + a[1] * std::sin(f[1] * t) + a[2] * std::sin(f[2] * t); }
  double w(double t) const { return b[0] * std::sin(g[0] * t) + b[1] * std::sin(g[1] * t) + b[2] * std::sin(g[2] * t); }
  double dv(double t) const {
    return a[0] * f[0] * std::cos(f[0] * t) + a[1] * f[1] * std::cos(f[1] * t) + a[2] * f[2] * std::cos(f[2] * t);
  }
  double dw(double t) const {
    return b[0] * g[0] * std::cos(g[0] * t) + b[1] * g[1] * std::cos(g[1] * t) + b[2] * g[2] * std::cos(g[2] * t);
  }
  double s(double t) const {  // the distance, integral of v
    double x = 0;
    for (int k = 0; k < 3; ++k) x += a[k] / f[k] * (1 - std::cos(f[k] * t));
    return x;
  }
  double th(double t) const {  // the heading, integral of w
    double x = 0;
    for (int k = 0; k < 3; ++k) x += b[k] / g[k] * (1 - std::cos(g[k] * t));
    return x;
  }
};

// The log: t, v, w, phi_R, phi_L and the wheel torques of the model
//   tau_j = (r/2) M dv/dt + s_j (r/(2R)) I dw/dt + c tanh(omega_j/omega_s) + d omega_j,
//   omega_j = (v + s_j R w)/r, phi_j = (s + s_j R theta)/r.
// Written here from the plant's equations M dv/dt = (tau_R + tau_L - f_R - f_L)/r and
// I dw/dt = R (tau_R - tau_L - f_R + f_L)/r, solved for tau_R and tau_L.
std::string write_log(const std::string& name, double rate_hz, double duration_s) {
  const Motion mo;
  const std::string path = ::testing::TempDir() + name;
  std::ofstream f(path);
  f.precision(17);
  f << "t_s,v_m_per_s,w_rad_per_s,phi_right_rad,phi_left_rad,tau_right_n_m,tau_left_n_m\n";
  const long n = std::lround(duration_s * rate_hz);
  for (long k = 0; k <= n; ++k) {
    const double t = static_cast<double>(k) / rate_hz;
    const double v = mo.v(t), w = mo.w(t);
    const double om_r = (v + kHalf * w) / kR, om_l = (v - kHalf * w) / kR;
    const double fr = kC * std::tanh(om_r / kOmegaS) + kD * om_r;
    const double fl = kC * std::tanh(om_l / kOmegaS) + kD * om_l;
    const double force = kM * mo.dv(t);   // (tau_R + tau_L - f_R - f_L) / r
    const double torque = kI * mo.dw(t);  // R (tau_R - tau_L - f_R + f_L) / r
    const double sum = kR * force + fr + fl, diff = kR * torque / kHalf + fr - fl;
    f << t << "," << v << "," << w << "," << (mo.s(t) + kHalf * mo.th(t)) / kR << ","
      << (mo.s(t) - kHalf * mo.th(t)) / kR << "," << (sum + diff) / 2 << "," << (sum - diff) / 2
      << "\n";
  }
  return path;
}

IdentifyOptions exact_options() {
  IdentifyOptions o;
  o.wheel_radius_m = kR;
  o.half_track_m = kHalf;
  o.sign_smoothing_rad_per_s = kOmegaS;
  o.torque_held = false;           // instantaneous torques
  o.stiction_speed_rad_per_s = 0;  // the model has no stiction
  return o;
}

void expect_truth(const IdentifyResult& r, double rel) {
  EXPECT_NEAR(r.params[0].value, kM, rel * kM);
  EXPECT_NEAR(r.params[1].value, kI, rel * kI);
  EXPECT_NEAR(r.params[2].value, kC, rel * kC);
  EXPECT_NEAR(r.params[3].value, kD, rel * kD);
}

}  // namespace

// L1 = 1/(tau s + 1) is exact for the cubic interpolant: on x = t^3 (y(0) = 0) the solution of
// tau y' = x - y is y = t^3 - 3 tau t^2 + 6 tau^2 t - 6 tau^3 (1 - e^{-t/tau}).
TEST(Identify, LowPassIsExactOnACubic) {
  const double tau = 0.3;
  std::vector<double> t, x;
  for (int k = 0; k <= 400; ++k) {
    const double tk = 0.01 * k + 0.002 * std::sin(k);  // a non-uniform grid
    t.push_back(tk);
    x.push_back(std::pow(t.back(), 3));
  }
  const std::vector<double> y = low_pass(t, x, tau);
  for (std::size_t k = 0; k < t.size(); ++k) {
    const double tk = t[k];
    const double want = tk * tk * tk - 3 * tau * tk * tk + 6 * tau * tau * tk -
                        6 * tau * tau * tau * (1 - std::exp(-tk / tau));
    ASSERT_NEAR(y[k], want, 1e-11) << "t = " << tk;
  }
}

TEST(Identify, RecoversTheTruthFromAnExactLogOfWheelSpeeds) {
  const std::string path = write_log("exact.csv", 1000, 60);
  const IdentifyOptions o = exact_options();
  const IdentifyResult r = identify(read_identify_log(path, o), o);
  expect_truth(r, 1e-6);
  EXPECT_FALSE(r.wheel_angles);
  EXPECT_LT(r.residual_rms_n_m, 1e-7 * r.torque_rms_n_m);
}

// the same log's wheel angles: the second-order filter takes them without differencing
TEST(Identify, WheelAnglesGiveTheSameAsWheelSpeeds) {
  const std::string path = write_log("exact_angles.csv", 1000, 60);
  const IdentifyOptions o = exact_options();
  const IdentifyResult a = identify(read_identify_log(path, o, /*use_wheel_angles=*/true), o);
  const IdentifyResult v = identify(read_identify_log(path, o), o);
  EXPECT_TRUE(a.wheel_angles);
  for (std::size_t c = 0; c < 4; ++c)
    EXPECT_NEAR(a.params[c].value, v.params[c].value, 1e-6 * std::abs(v.params[c].value)) << c;
  expect_truth(a, 1e-6);
}

// at 100 Hz the cubic's O(h^4) is still far below the 3 % the issue asks
TEST(Identify, RecoversTheTruthAt100Hz) {
  const std::string path = write_log("exact_100.csv", 100, 120);
  const IdentifyOptions o = exact_options();
  expect_truth(identify(read_identify_log(path, o), o), 1e-4);
  expect_truth(identify(read_identify_log(path, o, true), o), 1e-4);
}

// The regressor's signs: with I's column sign or the torque's sides swapped, the fit is off
TEST(Identify, SwappedWheelsAreNotTheSameRobot) {
  const std::string path = write_log("swap.csv", 1000, 60);
  IdentifyOptions o = exact_options();
  IdentifyLog log = read_identify_log(path, o);
  std::swap(log.tau_right_n_m, log.tau_left_n_m);
  try {
    const IdentifyResult r = identify(log, o);
    EXPECT_GT(std::abs(r.params[1].value - kI), 0.5 * kI);  // I would come out negative
  } catch (const InvalidInput& e) {
    EXPECT_EQ(e.field(), "yaw_inertia_kg_m2") << e.what();
  }
}

TEST(Identify, AConstantSpeedLogDoesNotDetermineTheMass) {
  // v = 0.5 m/s, w = 0.2 rad/s throughout, the torques of the model: dv/dt = dw/dt = 0
  const std::string path = ::testing::TempDir() + "constant.csv";
  {
    std::ofstream f(path);
    f.precision(17);
    f << "t_s,v_m_per_s,w_rad_per_s,tau_right_n_m,tau_left_n_m\n";
    for (int k = 0; k <= 6000; ++k) {
      const double om_r = (0.5 + kHalf * 0.2) / kR, om_l = (0.5 - kHalf * 0.2) / kR;
      // a little noise on the torque, as a real log has (deterministic)
      const double noise = std::sin(12.9898 * k) * 43758.5453;
      const double nz = noise - std::floor(noise) - 0.5;
      f << 0.01 * k << ",0.5,0.2," << kC + kD * om_r + 1e-4 * nz << "," << kC + kD * om_l - 1e-4 * nz << "\n";
    }
  }
  const IdentifyOptions o = exact_options();
  try {
    identify(read_identify_log(path, o), o);
    FAIL() << "accepted";
  } catch (const InvalidInput& e) {
    EXPECT_EQ(e.field(), "mass_kg") << e.what();
    EXPECT_NE(std::string(e.what()).find("not determined"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("never exceeds"), std::string::npos) << e.what();
  }
}

TEST(Identify, ATooShortLogIsRejected) {
  const std::string path = write_log("short.csv", 100, 2.5);  // 2 s of start-up, 0.5 s left
  const IdentifyOptions o = exact_options();
  try {
    identify(read_identify_log(path, o), o);
    FAIL() << "accepted";
  } catch (const InvalidInput& e) {
    EXPECT_EQ(std::string(e.what()),
              path + ": t_s: 2.5 s: too short: after the filters' start-up of 2 s (20 filter time "
                     "constants, identify.filter_time_constant_s) 51 samples remain; at least 100 "
                     "are needed");
  }
}
