// The internal model (20) over a hold interval h with its forcing b = P^{-1} F^T e held:
//
//   tau_m_hat(t + h) = Phi tau_m_hat(t) + Psi b,   Phi = e^{E h},   Psi = int_0^h e^{E s} ds,
//
// from the exponential of the augmented 2q x 2q matrix [[E h, I h], [0, 0]], whose top blocks
// are [Phi, Psi] (docs/derivation.md section 14). E is q x q, q = 1 to 4 (1/s); h in s.
//
// One 8 x 8 exponential serves q = 1, 2 and 4: the augmented matrix is padded with zero rows
// and columns at the end, which leave its exponential's top blocks unchanged. q = 3 keeps its
// own 6 x 6 exponential, because the 8 x 8 one differs from it in the last bit of some
// entries (both are Eigen's scaling and squaring with a Pade approximant). Two instantiations
// of Eigen's MatrixFunctions instead of four: they were among the largest in the compile-time
// trace (docs/build.md, item 4). test_hold_map checks that every q equals Eigen's exponential of its own
// 2q x 2q matrix, bit for bit.
#pragma once

#include <unsupported/Eigen/MatrixFunctions>

#include "nhtrack/core/types.hpp"

namespace nhtrack::detail {

struct HoldMap {
  Mat4 phi = Mat4::Identity();  // beyond q: the identity
  Mat4 psi = Mat4::Zero();      // beyond q: 0 (those entries of tau_m_hat stay 0)
  real h = -1.0;              // the interval phi and psi are of [s]; -1: not set

  void set(const Mat4& e, int q, real step) {
    h = step;
    if (q == 3) {
      set_padded<6>(e, q, step);
    } else {
      set_padded<8>(e, q, step);
    }
  }

 private:
  template <int N>
  void set_padded(const Mat4& e, int q, real step) {
    using MN = Eigen::Matrix<real, N, N>;
    MN a = MN::Zero();
    a.topLeftCorner(q, q) = e.topLeftCorner(q, q) * step;
    a.block(0, q, q, q).diagonal().setConstant(step);
    const MN x = a.exp();
    phi.setIdentity();
    psi.setZero();
    phi.topLeftCorner(q, q) = x.topLeftCorner(q, q);
    psi.topLeftCorner(q, q) = x.block(0, q, q, q);
  }
};

}  // namespace nhtrack::detail
