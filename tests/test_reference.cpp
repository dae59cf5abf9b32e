#include <gtest/gtest.h>

#include <cmath>

#include "nhtrack/core/error.hpp"
#include "nhtrack/reference/reference.hpp"
#include "test_util.hpp"

using namespace nhtrack;

namespace {

// checks (8) and the v_dot, w_dot rates on piece k at time t by central differences
void expect_consistent(const Reference& ref, std::size_t k, double t, double h = 1e-5) {
  const ReferenceSample s = ref.sample(t, k);
  const ReferenceSample p = ref.sample(t + h, k), m = ref.sample(t - h, k);
  const double tol = 1e-6 * (1.0 + std::abs(s.v) + std::abs(s.w));
  EXPECT_NEAR((p.x - m.x) / (2 * h), s.v * std::cos(s.theta), tol) << "t=" << t << " k=" << k;
  EXPECT_NEAR((p.y - m.y) / (2 * h), s.v * std::sin(s.theta), tol) << "t=" << t << " k=" << k;
  EXPECT_NEAR((p.theta - m.theta) / (2 * h), s.w, tol) << "t=" << t << " k=" << k;
  EXPECT_NEAR((p.v - m.v) / (2 * h), s.v_dot, tol) << "t=" << t << " k=" << k;
  EXPECT_NEAR((p.w - m.w) / (2 * h), s.w_dot, tol) << "t=" << t << " k=" << k;
}

void expect_all_pieces_consistent(const Reference& ref, double t_max) {
  for (std::size_t k = 0; k < ref.num_pieces(); ++k) {
    const double a = ref.piece_start(k);
    const double b = k + 1 < ref.num_pieces() ? ref.piece_start(k + 1) : t_max;
    for (int i = 1; i < 20; ++i) expect_consistent(ref, k, a + (b - a) * i / 20.0);
  }
}

void expect_continuous(const Reference& ref) {
  for (std::size_t k = 0; k + 1 < ref.num_pieces(); ++k) {
    const double tb = ref.piece_start(k + 1);
    const ReferenceSample l = ref.sample(tb, k), r = ref.sample(tb, k + 1);
    EXPECT_NEAR(l.x, r.x, 1e-12) << "junction " << k;
    EXPECT_NEAR(l.y, r.y, 1e-12) << "junction " << k;
    EXPECT_NEAR(l.theta, r.theta, 1e-12) << "junction " << k;
  }
}

}  // namespace

TEST(Reference, PaperLineIsCase1) {
  const Reference r = Reference::paper_line();
  const ReferenceSample s = r.sample(3.0);
  EXPECT_NEAR(s.x, 30.0 / std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(s.y, 30.0 / std::sqrt(2.0), 1e-12);
  EXPECT_DOUBLE_EQ(s.theta, kPi / 4);
  EXPECT_DOUBLE_EQ(s.v, 10.0);
  EXPECT_DOUBLE_EQ(s.w, 0.0);
  expect_all_pieces_consistent(r, 10.0);
}

TEST(Reference, CircleMatchesScenarioFormulaBothDirections) {
  const Reference r = Reference::circle({0, 0, 5, 1, true, 0});
  for (double t : {0.0, 1.3, 7.7, 25.0}) {
    const ReferenceSample s = r.sample(t);
    EXPECT_NEAR(s.x, 5 * std::sin(0.2 * t), 1e-12);
    EXPECT_NEAR(s.y, -5 * std::cos(0.2 * t), 1e-12);
    EXPECT_NEAR(s.theta, 0.2 * t, 1e-12);
    EXPECT_DOUBLE_EQ(s.w, 0.2);
  }
  expect_all_pieces_consistent(r, 30.0);
  const Reference cw = Reference::circle({1, -2, 3, 1.5, false, 0.4});
  EXPECT_DOUBLE_EQ(cw.sample(0.0).w, -0.5);
  expect_all_pieces_consistent(cw, 30.0);
}

TEST(Reference, GarageIsCase2AndContinuous) {
  const Reference r = Reference::garage();
  ASSERT_EQ(r.breakpoints().size(), 3u);
  EXPECT_DOUBLE_EQ(r.breakpoints()[0], 5.0);
  EXPECT_DOUBLE_EQ(r.breakpoints()[1], 10.0);
  EXPECT_DOUBLE_EQ(r.breakpoints()[2], 14.0);
  EXPECT_NEAR(r.sample(2.0).x, 15 - 6, 1e-12);
  EXPECT_DOUBLE_EQ(r.sample(2.0).v, 3.0);
  EXPECT_NEAR(r.sample(7.5).theta, kPi + 2.5 / 10 * kPi, 1e-12);
  EXPECT_DOUBLE_EQ(r.sample(7.5).w, kPi / 10);
  EXPECT_NEAR(r.sample(12.0).y, 2.0, 1e-12);
  EXPECT_DOUBLE_EQ(r.sample(12.0).v, 1.0);
  EXPECT_NEAR(r.sample(20.0).theta, 1.5 * kPi, 1e-12);
  // right-continuous at the breakpoints: the later piece's velocities
  EXPECT_DOUBLE_EQ(r.sample(5.0).v, 0.0);
  EXPECT_DOUBLE_EQ(r.sample(5.0).w, kPi / 10);
  EXPECT_DOUBLE_EQ(r.sample(14.0).v, 0.0);
  expect_continuous(r);
  expect_all_pieces_consistent(r, 40.0);
}

TEST(Reference, ParallelParkingIsCase3WithExactRates) {
  const double a = 5, b = 4, c = 0.1;
  const Reference r = Reference::parallel_parking(a, b, c);
  ASSERT_EQ(r.breakpoints().size(), 1u);
  EXPECT_NEAR(r.breakpoints()[0], kPi / (2 * c), 1e-12);
  const ReferenceSample s0 = r.sample(0.0);
  EXPECT_NEAR(s0.x, a * std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(s0.y, b, 1e-12);
  EXPECT_NEAR(s0.theta, kPi, 1e-12);
  const ReferenceSample end = r.sample(40.0);
  EXPECT_NEAR(end.x, -a * std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(end.y, -b, 1e-12);
  EXPECT_DOUBLE_EQ(end.theta, kPi);
  EXPECT_DOUBLE_EQ(end.v, 0.0);
  // the printed formula for v_r
  const double t = 3.0, phi = c * t + kPi / 4;
  EXPECT_NEAR(r.sample(t).v,
              2 * c * std::sqrt(a * a * std::sin(phi) * std::sin(phi) +
                                b * b * std::cos(2 * phi) * std::cos(2 * phi)),
              1e-12);
  expect_continuous(r);
  expect_all_pieces_consistent(r, 40.0);
  // other shapes too
  expect_all_pieces_consistent(Reference::parallel_parking(2.0, 7.0, 0.3), 20.0);
}

TEST(Reference, PiecewiseCompositionIsConsistentAndContinuous) {
  // a line, a quarter circle ccw of radius 2, a turn on the spot, a hold
  std::vector<Piece> pieces = {
      {LinePrimitive{0, 0, 0, 1}, 3.0},
      {ArcPrimitive{3, 2, 2, 1, true, 0}, kPi},  // quarter circle: 2 * (pi/2) / 1 s
      {TurnPrimitive{5, 2, kPi / 2, -0.5}, 2.0},
      {HoldPrimitive{5, 2, kPi / 2 - 1.0}, 0.0}};
  const Reference r(pieces);
  EXPECT_EQ(r.num_pieces(), 4u);
  expect_continuous(r);
  expect_all_pieces_consistent(r, 15.0);
  EXPECT_EQ(r.piece_at(2.999), 0u);
  EXPECT_EQ(r.piece_at(3.0), 1u);
  EXPECT_EQ(r.piece_at(100.0), 3u);
}

TEST(Reference, RejectsAPoseJumpWithExactMessage) {
  std::vector<Piece> pieces = {{LinePrimitive{0, 0, 0, 1}, 2.0}, {HoldPrimitive{3, 0, 0}, 0.0}};
  try {
    Reference r(pieces);
    FAIL() << "accepted a jump";
  } catch (const InvalidInput& e) {
    EXPECT_STREQ(e.what(),
                 "reference.pieces[1]: hold: pose must continue from the previous piece's end "
                 "(2, 0, 0); it starts at (3, 0, 0)");
  }
}

TEST(Reference, RejectsBadParameters) {
  try {
    Reference::parallel_parking(5, -4, 0.1);
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_STREQ(e.what(), "reference.b_m: -4: must be finite and > 0");
  }
  std::vector<Piece> pieces = {{LinePrimitive{0, 0, 0, 1}, -1.0}, {HoldPrimitive{0, 0, 0}, 0.0}};
  try {
    Reference r(pieces);
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_STREQ(e.what(),
                 "reference.pieces[0].duration_s: -1: must be finite and > 0 (only the last piece "
                 "is unbounded)");
  }
}

TEST(Reference, ParallelPiecesEndByPiOver2c) {
  // as the last piece it would run past pi/(2c), where theta_r jumps by pi
  try {
    Reference r({Piece{ParallelPrimitive{5, 4, 0.1}, 0.0}});
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_STREQ(e.what(),
                 "reference.pieces[0].duration_s: unbounded (last piece): a parallel piece must end "
                 "by pi/(2c) = 15.707963267948966 s; follow it with a hold piece");
  }
  EXPECT_THROW(Reference({Piece{ParallelPrimitive{5, 4, 0.1}, 20.0},
                          Piece{HoldPrimitive{-5 * std::sqrt(2.0), -4, kPi}, 0.0}}),
               InvalidInput);
  // ending early is fine if the next piece continues from there
  const ReferenceSample end = sample_primitive(ParallelPrimitive{5, 4, 0.1}, 10.0);
  const Reference ok({Piece{ParallelPrimitive{5, 4, 0.1}, 10.0},
                      Piece{HoldPrimitive{end.x, end.y, end.theta}, 0.0}});
  EXPECT_EQ(ok.num_pieces(), 2u);
}
