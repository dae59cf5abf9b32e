// The internal model's hold map (include/nhtrack/control/hold_map.hpp): Phi = e^{E h} and
// Psi = int_0^h e^{E s} ds from one padded exponential, against closed forms and, bit for bit,
// against Eigen's exponential of the 2q x 2q augmented matrix of each q.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "../include/nhtrack/control/hold_map.hpp"

using namespace nhtrack;

namespace {

// [Phi, Psi] from the fixed-size 2q x 2q exponential (how sampled.cpp computed it before the
// padding)
template <int Q>
void hold_q(const Mat4& e, double h, Mat4& phi, Mat4& psi) {
  using MQ = Eigen::Matrix<double, Q, Q>;
  Eigen::Matrix<double, 2 * Q, 2 * Q> a = Eigen::Matrix<double, 2 * Q, 2 * Q>::Zero();
  a.template topLeftCorner<Q, Q>() = MQ(e.topLeftCorner<Q, Q>()) * h;
  a.template topRightCorner<Q, Q>() = MQ::Identity() * h;
  const Eigen::Matrix<double, 2 * Q, 2 * Q> x = a.exp();
  phi.setIdentity();
  psi.setZero();
  phi.topLeftCorner<Q, Q>() = x.template topLeftCorner<Q, Q>();
  psi.topLeftCorner<Q, Q>() = x.template topRightCorner<Q, Q>();
}

void hold_reference(const Mat4& e, int q, double h, Mat4& phi, Mat4& psi) {
  switch (q) {
    case 1: hold_q<1>(e, h, phi, psi); break;
    case 2: hold_q<2>(e, h, phi, psi); break;
    case 3: hold_q<3>(e, h, phi, psi); break;
    default: hold_q<4>(e, h, phi, psi); break;
  }
}

}  // namespace

// E = diag(lambda): Phi = e^{lambda h}, Psi = (e^{lambda h} - 1) / lambda, and lambda = 0 gives
// Psi = h; beyond q the identity and 0
TEST(HoldMap, DiagonalModelMatchesTheClosedForm) {
  const double h = 0.01;
  for (int q = 1; q <= 4; ++q) {
    Mat4 e = Mat4::Zero();
    const double lambdas[4] = {-2.0, 0.0, -0.5, -7.0};
    for (int i = 0; i < q; ++i) e(i, i) = lambdas[i];
    detail::HoldMap m;
    m.set(e, q, h);
    EXPECT_EQ(m.h, h);
    for (int i = 0; i < 4; ++i) {
      for (int j = 0; j < 4; ++j) {
        const double l = lambdas[i];
        const double phi = i != j ? 0.0 : (i < q ? std::exp(l * h) : 1.0);
        const double psi = i != j || i >= q ? 0.0 : (l == 0.0 ? h : std::expm1(l * h) / l);
        EXPECT_NEAR(m.phi(i, j), phi, 1e-15) << "q " << q << " (" << i << ", " << j << ")";
        EXPECT_NEAR(m.psi(i, j), psi, 1e-17) << "q " << q << " (" << i << ", " << j << ")";
      }
    }
  }
}

// the paper's oscillator (E = [[0, 3], [-3, 0]]): Phi is the rotation by 3h,
// Psi = [[sin 3h, 1 - cos 3h], [cos 3h - 1, sin 3h]] / 3
TEST(HoldMap, OscillatorMatchesTheClosedForm) {
  Mat4 e = Mat4::Zero();
  e(0, 1) = 3.0;
  e(1, 0) = -3.0;
  const double h = 0.05, c = std::cos(3 * h), s = std::sin(3 * h);
  detail::HoldMap m;
  m.set(e, 3, h);
  EXPECT_NEAR(m.phi(0, 0), c, 1e-15);
  EXPECT_NEAR(m.phi(0, 1), s, 1e-15);
  EXPECT_NEAR(m.phi(1, 0), -s, 1e-15);
  EXPECT_NEAR(m.psi(0, 0), s / 3, 1e-16);
  EXPECT_NEAR(m.psi(0, 1), (1 - c) / 3, 1e-16);
  EXPECT_NEAR(m.psi(1, 0), (c - 1) / 3, 1e-16);
  EXPECT_NEAR(m.psi(2, 2), h, 1e-17);  // the constant state integrates
}

// Padding to 8 x 8 (q = 1, 2, 4) or keeping 6 x 6 (q = 3) gives Eigen's exponential of the
// 2q x 2q matrix exactly: random E, h from 1e-6 s to 10 s
TEST(HoldMap, EqualsTheTwoQExponentialBitForBit) {
  std::mt19937_64 rng(20261218);
  std::normal_distribution<double> n(0.0, 3.0);
  std::uniform_real_distribution<double> decade(-6.0, 1.0);
  long compared = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    const int q = 1 + trial % 4;
    Mat4 e = Mat4::Zero();
    for (int i = 0; i < q; ++i)
      for (int j = 0; j < q; ++j) e(i, j) = n(rng);
    const double h = std::pow(10.0, decade(rng));
    Mat4 phi, psi;
    hold_reference(e, q, h, phi, psi);
    detail::HoldMap m;
    m.set(e, q, h);
    for (int k = 0; k < 16; ++k) {
      ASSERT_EQ(m.phi(k), phi(k)) << "q = " << q << ", h = " << h << ", Phi entry " << k;
      ASSERT_EQ(m.psi(k), psi(k)) << "q = " << q << ", h = " << h << ", Psi entry " << k;
      ++compared;
    }
  }
  EXPECT_EQ(compared, 64000);
}
