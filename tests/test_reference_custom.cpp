// The expression, samples and waypoints references (issue 9): exact derivatives against
// finite differences and closed forms, reverse and cusp pieces, speed profile bounds, fit
// error against sample spacing.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <thread>
#include <vector>

#include "nhtrack/core/error.hpp"
#include "nhtrack/reference/expression.hpp"
#include "nhtrack/reference/samples.hpp"
#include "nhtrack/reference/speed_profile.hpp"
#include "nhtrack/reference/waypoints.hpp"
#include "test_util.hpp"

using namespace nhtrack;

namespace {

using nhtrack::test::kInf;


Reference expression(const std::string& x, const std::string& y, bool reverse = false,
                     std::vector<std::pair<std::string, double>> params = {}) {
  return Reference::expression(
      ExpressionCurve::compile({x, y, params, reverse}, kInf, "reference"));
}

// The kinematic identities dx/dt = v cos(theta), dy/dt = v sin(theta), dtheta/dt = w to
// tol_kin, and dv/dt = v_dot, dw/dt = w_dot to tol_rate, by central differences of the
// sampled reference at n points inside each piece. The pose: fourth-order differences with
// h = 1e-4 s (truncation about 1e-16, rounding about 1e-11 per unit of pose). v and w: second-
// order differences with h = 1e-6 s (a waypoints profile's snap steps cost h |jump| there).
void expect_exact(const Reference& ref, double t_end, double tol_kin = 1e-9, double tol_rate = 1e-6,
                  int n = 200) {
  for (std::size_t k = 0; k < ref.num_pieces(); ++k) {
    const double a = ref.piece_start(k);
    const double b = k + 1 < ref.num_pieces() ? ref.piece_start(k + 1) : t_end;
    if (!(b > a + 1e-3)) continue;
    for (int i = 0; i <= n; ++i) {
      const double t = a + 3e-4 + (b - a - 6e-4) * i / n;
      const ReferenceSample s = ref.sample(t, k);
      auto d = [&](double h, auto get) {
        if (h > 1e-5)
          return (-get(ref.sample(t + 2 * h, k)) + 8 * get(ref.sample(t + h, k)) -
                  8 * get(ref.sample(t - h, k)) + get(ref.sample(t - 2 * h, k))) /
                 (12 * h);
        return (get(ref.sample(t + h, k)) - get(ref.sample(t - h, k))) / (2 * h);
      };
      const double scale = 1.0 + std::abs(s.v) + std::abs(s.w);
      EXPECT_NEAR(d(1e-4, [](const ReferenceSample& q) { return q.x; }), s.v * std::cos(s.theta),
                  tol_kin * scale)
          << "piece " << k << " t " << t;
      EXPECT_NEAR(d(1e-4, [](const ReferenceSample& q) { return q.y; }), s.v * std::sin(s.theta),
                  tol_kin * scale)
          << "piece " << k << " t " << t;
      EXPECT_NEAR(d(1e-4, [](const ReferenceSample& q) { return q.theta; }), s.w, tol_kin * scale)
          << "piece " << k << " t " << t;
      EXPECT_NEAR(d(1e-6, [](const ReferenceSample& q) { return q.v; }), s.v_dot,
                  tol_rate * (1.0 + std::abs(s.v_dot)))
          << "piece " << k << " t " << t;
      EXPECT_NEAR(d(1e-6, [](const ReferenceSample& q) { return q.w; }), s.w_dot,
                  tol_rate * (1.0 + std::abs(s.w_dot)))
          << "piece " << k << " t " << t;
    }
  }
}

// pose continuity at every junction, exactly as the simulator sees it
void expect_continuous(const Reference& ref) {
  for (std::size_t k = 0; k + 1 < ref.num_pieces(); ++k) {
    const double tb = ref.piece_start(k + 1);
    const ReferenceSample l = ref.sample(tb, k), r = ref.sample(tb, k + 1);
    EXPECT_NEAR(l.x, r.x, 1e-12) << "junction " << k;
    EXPECT_NEAR(l.y, r.y, 1e-12) << "junction " << k;
    EXPECT_NEAR(l.theta, r.theta, 1e-12) << "junction " << k;
  }
}

std::string error_of(const std::function<void()>& f) { return test::invalid_input_of(f); }

}  // namespace

TEST(ExpressionReference, FigureEightMatchesItsClosedForm) {
  const Reference r = expression("2*sin(t/2)", "sin(t)");
  for (double t : {0.0, 0.4, 1.7, 3.0, 5.5, 9.1, 20.0}) {
    const ReferenceSample s = r.sample(t);
    const double xd = std::cos(t / 2), yd = std::cos(t), xdd = -0.5 * std::sin(t / 2),
                 ydd = -std::sin(t), xddd = -0.25 * std::cos(t / 2), yddd = -std::cos(t);
    const double v = std::hypot(xd, yd);
    EXPECT_NEAR(s.x, 2 * std::sin(t / 2), 1e-14);
    EXPECT_NEAR(s.y, std::sin(t), 1e-14);
    EXPECT_NEAR(wrap_angle(s.theta - std::atan2(yd, xd)), 0.0, 1e-14);
    EXPECT_NEAR(s.v, v, 1e-14);
    EXPECT_NEAR(s.w, (xd * ydd - yd * xdd) / (v * v), 1e-13);
    EXPECT_NEAR(s.v_dot, (xd * xdd + yd * ydd) / v, 1e-13);
    const double c1 = xd * ydd - yd * xdd, c2 = xd * yddd - yd * xddd, d1 = xd * xdd + yd * ydd;
    EXPECT_NEAR(s.w_dot, c2 / (v * v) - 2 * c1 * d1 / (v * v * v * v), 1e-13);
  }
  EXPECT_NEAR(r.sample(0.0).theta, kPi / 4, 1e-15);
  expect_exact(r, 30.0);
}

TEST(ExpressionReference, HeadingIsUnwrappedAndReverseFlipsIt) {
  // a figure-eight winds back: after one period the heading is where it started
  const Reference f = expression("2*sin(t/2)", "sin(t)");
  EXPECT_NEAR(f.sample(4 * kPi).theta, f.sample(0.0).theta, 1e-12);
  // a circle winds on: theta = pi/2 + w t, in the table covering() extends to 4000 s and
  // past its end (stepped unwrapping)
  const Reference c = expression("a*cos(k*t)", "a*sin(k*t)", false, {{"a", 2.0}, {"k", 0.5}})
                          .covering(4000.0);
  for (double t : {0.0, 10.0, 100.0, 3599.0, 3700.0, 4000.5, 4059.0}) {
    EXPECT_NEAR(c.sample(t).theta, kPi / 2 + 0.5 * t, 1e-9 * (1 + t)) << t;
    EXPECT_NEAR(c.sample(t).v, 1.0, 1e-12);
    EXPECT_NEAR(c.sample(t).w, 0.5, 1e-12);
  }
  // reverse: v < 0, the same w, theta = tangent + pi, and still exact
  const Reference b = expression("2*sin(t/2)", "sin(t)", true);
  for (double t : {0.0, 1.0, 6.0, 13.0}) {
    const ReferenceSample s = f.sample(t), q = b.sample(t);
    EXPECT_NEAR(q.v, -s.v, 1e-15);
    EXPECT_LT(q.v, 0.0);
    EXPECT_NEAR(q.w, s.w, 1e-15);
    EXPECT_NEAR(q.v_dot, -s.v_dot, 1e-15);
    EXPECT_NEAR(wrap_angle(q.theta - s.theta - kPi), 0.0, 1e-14);
  }
  expect_exact(b, 30.0);
}

TEST(ExpressionReference, RejectsBadStringsWithTheColumnInside) {
  auto compile = [](const std::string& x, const std::string& y) {
    return error_of([&] { (void)ExpressionCurve::compile({x, y, {}, false}, kInf, "reference"); });
  };
  EXPECT_EQ(compile("2*sinn(t/2)", "t"),
            "reference.x: 2*sinn(t/2): unknown function 'sinn' at column 3 (did you mean 'sin'?)");
  EXPECT_EQ(compile("t", "2*sin(t"),
            "reference.y: 2*sin(t: syntax error at column 8: missing parenthesis");
  EXPECT_EQ(compile("t^2+", "t"),
            "reference.x: t^2+: syntax error at column 5: unexpected end of expression");
  EXPECT_EQ(compile("2 sin(t)", "t"),
            "reference.x: 2 sin(t): syntax error at column 3: unexpected function \"sin\"");
  EXPECT_EQ(compile("u*t", "t"),
            "reference.x: u*t: unknown name 'u' at column 1 (did you mean 't'?)");
  EXPECT_EQ(compile("t", "t < 2"),
            "reference.y: t < 2: character '<' at column 3 is not allowed (operators: + - * / ^ "
            "and parentheses)");
  EXPECT_EQ(compile("2^-1*t", "t"),
            "reference.x: 2^-1*t: is read two ways (0.9330329915368074 or 0.05 at t = 0.1 s); add "
            "parentheses, e.g. 2^(-1) or (-t)^2");
  // the speed vanishes: the heading is undefined there
  EXPECT_EQ(compile("cos(t)", "0"),
            "reference: x = cos(t), y = 0: the speed |dp/dt| is below 1e-9 m/s at t = 0 s, so the "
            "heading is undefined there; a stop belongs in a piecewise reference, as a hold piece");
  EXPECT_NE(compile("sin(t)", "0").find("at t = 1.5707963"), std::string::npos)
      << compile("sin(t)", "0");
  EXPECT_EQ(compile("sqrt(t)", "t"),
            "reference.x: sqrt(t): its first derivative is not finite (inf) at t = 0 s");
  EXPECT_EQ(error_of([] {
              (void)ExpressionCurve::compile({"a*t", "t", {{"t", 1.0}}, false}, kInf, "reference");
            }),
            "reference.parameters.t: t: is a reserved name (t, pi, I, Pi, Euler, Catalan or a "
            "function)");
}

// kinks_s() against the profile itself: s0'' is piecewise constant, so the jerk
// d3s/dt3 = D2 s0'/T^2 is piecewise linear in t, with its slope changing exactly at the kinks.
// Between two kinks the jerk is linear (its midpoint is the mean of the ends); at a kink the
// slopes on either side differ. A straight path with a notch in the limit, as below.
TEST(SpeedProfile, KinksAreWhereTheJerkChangesSlope) {
  auto limit = [](double s) { return std::min(1.0, 0.6 + 0.2 * std::abs(s - 7.0)); };
  std::vector<double> grid, lim;
  for (int i = 0; i <= 800; ++i) {
    grid.push_back(0.025 * i);
    lim.push_back(limit(0.025 * i));
  }
  const SpeedProfile p(grid, lim, 0.5, 2.0);
  std::vector<double> k = p.kinks_s();
  ASSERT_GE(k.size(), 6u);  // at least 0 -> +a and -a -> 0, each shifted by T and 2T, inside
  EXPECT_TRUE(std::is_sorted(k.begin(), k.end()));
  EXPECT_GT(k.front(), 0.0);
  EXPECT_LT(k.back(), p.duration_s());
  k.insert(k.begin(), 0.0);
  k.push_back(p.duration_s());
  auto jerk = [&](double t) { return p.at(t).s_dddot; };
  int changes = 0;
  for (std::size_t i = 0; i + 1 < k.size(); ++i) {
    const double a = k[i], b = k[i + 1];
    if (b - a < 1e-6) continue;
    const double m = 0.5 * (a + b);
    // linear on [a, b] (the ends taken just inside)
    const double e = 1e-9 * (b - a);
    EXPECT_NEAR(jerk(m), 0.5 * (jerk(a + e) + jerk(b - e)), 1e-7) << "between " << a << " and " << b;
  }
  for (std::size_t i = 1; i + 1 < k.size(); ++i) {
    const double h = 1e-4;
    const double left = (jerk(k[i]) - jerk(k[i] - h)) / h, right = (jerk(k[i] + h) - jerk(k[i])) / h;
    if (std::abs(right - left) > 1e-3) ++changes;
  }
  // every kink not closer than h to another one shows a change of slope
  EXPECT_GE(changes, static_cast<int>(k.size()) - 2 - 2) << k.size();
}

TEST(SpeedProfile, RestToRestWithinItsBoundsAndContinuousAcceleration) {
  // a limit with a notch at s = 7 m
  auto limit = [](double s) { return std::min(1.0, 0.6 + 0.2 * std::abs(s - 7.0)); };
  std::vector<double> grid, lim;
  for (int i = 0; i <= 800; ++i) {
    grid.push_back(0.025 * i);
    lim.push_back(limit(0.025 * i));
  }
  const double a = 0.5, j = 2.0;
  const SpeedProfile p(grid, lim, a, j);
  EXPECT_DOUBLE_EQ(p.window_s(), 0.5);
  const ProfileState s0 = p.at(0.0), s1 = p.at(p.duration_s());
  EXPECT_EQ(s0.s, 0.0);
  EXPECT_EQ(s0.s_dot, 0.0);
  EXPECT_EQ(s0.s_ddot, 0.0);
  EXPECT_NEAR(s1.s, 20.0, 1e-12);
  EXPECT_NEAR(s1.s_dot, 0.0, 1e-12);
  EXPECT_NEAR(s1.s_ddot, 0.0, 1e-12);
  EXPECT_NEAR(s1.s_dddot, 0.0, 1e-12);
  double prev_a = 0.0, prev_j = 0.0, max_jump = 0.0, max_jerk_jump = 0.0;
  const int n = 200000;
  for (int i = 0; i <= n; ++i) {
    const double t = p.duration_s() * i / n;
    const ProfileState q = p.at(t);
    EXPECT_LE(q.s_dot, limit(q.s) + 1e-12) << t;
    EXPECT_GE(q.s_dot, -1e-14);
    EXPECT_LE(std::abs(q.s_ddot), a + 1e-12);
    EXPECT_LE(std::abs(q.s_dddot), j + 1e-12);
    max_jump = std::max(max_jump, std::abs(q.s_ddot - prev_a));
    max_jerk_jump = std::max(max_jerk_jump, std::abs(q.s_dddot - prev_j));
    prev_a = q.s_ddot;
    prev_j = q.s_dddot;
  }
  // continuous acceleration: steps between neighbours bounded by jerk * dt; the jerk is
  // continuous too (its steps shrink with dt, here < 1% of its bound)
  EXPECT_LE(max_jump, j * p.duration_s() / n * (1 + 1e-9));
  EXPECT_LT(max_jerk_jump, 0.01 * j);
}

TEST(WaypointsReference, ExactAtRestAtBothEndsAndWithinItsLimits) {
  WaypointsSpec w;
  w.points = {{0, 0, 0.0}, {4, 0, {}},  {6, 2, {}}, {4, 4, {}},
              {0, 4, {}},  {-2, 2, {}}, {0, 0, 0.0}};
  for (bool reverse : {false, true}) {
    // the robot's heading: along the path forward, against it in reverse
    const double h0 = reverse ? kPi : 0.0;
    w.reverse = reverse;
    w.points.front().theta_rad = h0;
    w.points.back().theta_rad = h0;
    const auto path = WaypointPath::build(w, "reference");
    const Reference r = Reference::waypoints(path);
    const double T = path->duration_s();
    ASSERT_EQ(r.num_pieces(), 2u);
    EXPECT_DOUBLE_EQ(r.rest_time_s(), T);
    expect_exact(r, T + 5.0);
    expect_continuous(r);
    const ReferenceSample a = r.sample(0.0), b = r.sample(T);
    EXPECT_EQ(a.v, 0.0);
    EXPECT_EQ(a.v_dot, 0.0);
    EXPECT_NEAR(b.v, 0.0, 1e-12);
    EXPECT_NEAR(b.v_dot, 0.0, 1e-12);
    EXPECT_NEAR(b.x, 0.0, 1e-9);
    EXPECT_NEAR(b.y, 0.0, 1e-9);
    // the given headings (theta_r = robot heading, also when reversing)
    EXPECT_NEAR(a.theta, h0, 1e-12);
    EXPECT_NEAR(wrap_angle(b.theta - h0), 0.0, 1e-9);
    double vmax = 0, amax = 0, lat = 0, near_pt = 1e9;
    for (int i = 0; i <= 40000; ++i) {
      const ReferenceSample s = r.sample(T * i / 40000.0);
      EXPECT_TRUE(reverse ? s.v <= 1e-15 : s.v >= -1e-15) << i;
      vmax = std::max(vmax, std::abs(s.v));
      amax = std::max(amax, std::abs(s.v_dot));
      lat = std::max(lat, std::abs(s.v * s.w));
      near_pt = std::min(near_pt, std::hypot(s.x - 6, s.y - 2));
    }
    // the limits hold up to the arc-length table's error (about 1e-11 here)
    std::printf(
        "waypoints loop%s: %.3f m in %.3f s; max |v| - 1 = %.1e, max |v_dot| - 0.5 = "
        "%.1e, max |v w| - 0.5 = %.1e m/s^2, arc-length error %.1e\n",
        reverse ? " (reverse)" : "", path->length_m(), T, vmax - 1.0, amax - 0.5, lat - 0.5,
        path->arc_length_error());
    EXPECT_LE(vmax, 1.0 + 1e-9);
    EXPECT_GT(vmax, 0.99);  // it reaches the speed limit on the straights
    EXPECT_LE(amax, 0.5 + 1e-7);
    EXPECT_LE(lat, 0.5 + 1e-9);
    EXPECT_LT(near_pt, 1e-3);  // passes through (6, 2)
    EXPECT_LT(path->arc_length_error(), 1e-9);
  }
}

TEST(WaypointsReference, TwoPointsAreAStraightLine) {
  WaypointsSpec w;
  w.points = {{1, 1, {}}, {4, 5, {}}};
  const Reference r = Reference::waypoints(WaypointPath::build(w, "reference"));
  for (double t : {0.5, 2.0, 4.0}) {
    const ReferenceSample s = r.sample(t);
    EXPECT_NEAR((s.x - 1) * 4 - (s.y - 1) * 3, 0.0, 1e-9);
    EXPECT_NEAR(s.theta, std::atan2(4.0, 3.0), 1e-9);
    EXPECT_NEAR(s.w, 0.0, 1e-9);
  }
  expect_exact(r, 20.0);
}

TEST(WaypointsReference, RejectsBadInput) {
  auto build = [](WaypointsSpec w) {
    return error_of([&] { (void)WaypointPath::build(w, "reference"); });
  };
  WaypointsSpec w;
  w.points = {{0, 0, {}}};
  EXPECT_EQ(build(w), "reference.points: 1 points: must list at least 2 waypoints");
  w.points = {{0, 0, {}}, {1, 0, {}}, {1, 0, {}}};
  EXPECT_EQ(build(w),
            "reference.points[2]: [1, 0]: repeats the previous waypoint; consecutive waypoints "
            "must be more than 1e-9 m apart");
  w.points = {{0, 0, {}}, {1, 0, {}}};
  w.max_lateral_accel_m_per_s2 = 0.0;
  EXPECT_EQ(build(w), "reference.max_lateral_accel_m_per_s2: 0: must be finite, from 1e-06 to 1e+06");
  w.max_lateral_accel_m_per_s2 = 0.5;
  w.max_jerk_m_per_s3 = -1.0;
  EXPECT_EQ(build(w), "reference.max_jerk_m_per_s3: -1: must be finite and >= 1e-06");
}

TEST(SamplesReference, FigureEightAt20HzMatchesTheExpression) {
  SamplesSpec spec;
  spec.file = test::test_data("figure_eight_20hz.csv");
  const auto c = SampledCurve::load(spec);
  const Reference s = Reference::samples(c), e = expression("2*sin(t/2)", "sin(t)");
  ASSERT_EQ(s.num_pieces(), 2u);  // the curve, then the hold at 60 s
  EXPECT_DOUBLE_EQ(s.rest_time_s(), 60.0);
  expect_exact(s, 60.0);
  double dp = 0, dth = 0, dv = 0, dw = 0;
  for (int i = 0; i <= 6000; ++i) {
    const double t = 0.01 * i;
    const ReferenceSample a = s.sample(t, 0), b = e.sample(t);
    dp = std::max(dp, std::hypot(a.x - b.x, a.y - b.y));
    dth = std::max(dth, std::abs(a.theta - b.theta));
    dv = std::max(dv, std::abs(a.v - b.v));
    dw = std::max(dw, std::abs(a.w - b.w));
  }
  EXPECT_LT(dp, 1e-6);
  EXPECT_LT(dth, 1e-5);
  EXPECT_LT(dv, 1e-5);
  EXPECT_LT(dw, 1e-4);
  EXPECT_LT(c->fit_report().max_heading_mismatch_rad, 1e-6);
  EXPECT_LT(c->fit_report().max_turn_rate_mismatch_rad_per_s, 1e-5);
  // the given theta, v, w only check the fit: positions alone give the same reference
  spec.file = test::test_data("figure_eight_xy_20hz.csv");
  const Reference xy = Reference::samples(SampledCurve::load(spec));
  for (double t : {0.0, 0.33, 17.0, 59.99}) {
    EXPECT_EQ(xy.sample(t).x, s.sample(t).x);
    EXPECT_EQ(xy.sample(t).theta, s.sample(t).theta);
    EXPECT_EQ(xy.sample(t).w_dot, s.sample(t).w_dot);
  }
}

TEST(SamplesReference, CuspsSplitIntoStretchesWithContinuousHeading) {
  // p = (tau^2, tau^3), tau = t - 1 + offset: forward, a cusp at tau = 0, then reverse
  for (const char* name : {"cusp_theta.csv", "cusp_v.csv", "cusp_on_row.csv"}) {
    SamplesSpec spec;
    spec.file = test::test_data(name);
    const auto c = SampledCurve::load(spec);
    const Reference r = Reference::samples(c);
    ASSERT_EQ(c->num_parts(), 2u) << name;
    const double offset = std::string(name) == "cusp_on_row.csv" ? 0.0 : 0.0123;
    ASSERT_EQ(c->fit_report().cusp_times_s.size(), 1u);
    EXPECT_NEAR(c->fit_report().cusp_times_s[0], 1.0 - offset, 2e-4) << name;
    EXPECT_EQ(r.breakpoints().size(), 2u);  // the cusp, and the hold at the end
    expect_continuous(r);
    expect_exact(r, 2.0);
    // forward before, reverse after; the heading is pi + atan(1.5 tau) on both sides
    const double tc = r.breakpoints()[0];
    EXPECT_GT(r.sample(tc - 0.3).v, 0.0);
    EXPECT_LT(r.sample(tc + 0.3).v, 0.0);
    for (double t : {0.2, 0.7, tc - 0.01, tc, tc + 0.01, 1.5, 1.9}) {
      const double tau = t - 1 + offset;
      EXPECT_NEAR(r.sample(t).theta, kPi + std::atan(1.5 * tau), 2e-3) << name << " t " << t;
      EXPECT_NEAR(r.sample(t).v, -tau * std::sqrt(4 + 9 * tau * tau), 2e-3) << name << " t " << t;
    }
    // v_r and v_dot_r are continuous through the cusp
    EXPECT_NEAR(r.sample(tc, 0).v, 0.0, 1e-12);
    EXPECT_NEAR(r.sample(tc, 1).v, 0.0, 1e-12);
    EXPECT_NEAR(r.sample(tc, 0).v_dot, r.sample(tc, 1).v_dot, 1e-9);
    EXPECT_NEAR(r.sample(tc, 0).w, r.sample(tc, 1).w, 1e-9);
  }
}

TEST(SamplesReference, FitErrorAgainstSpacing) {
  // the figure-eight sampled at spacing h; the error of position, heading and turn rate on a
  // fine grid, printed as the table of docs/references.md
  std::printf(
      "| h [s] | rows | max position error [m] | max heading error [rad] | max w error [rad/s] "
      "|\n");
  std::printf("|---|---|---|---|---|\n");
  const Reference e = expression("2*sin(t/2)", "sin(t)");
  double prev = 0.0;
  for (double h : {0.4, 0.2, 0.1, 0.05, 0.025}) {
    SampleTable tab;
    for (int i = 0; i * h <= 60.0 + 1e-9; ++i) {
      const double t = i * h;
      tab.t_s.push_back(t);
      tab.x_m.push_back(2 * std::sin(t / 2));
      tab.y_m.push_back(std::sin(t));
    }
    const Reference s = Reference::samples(SampledCurve::fit(tab, SamplesSpec{}));
    double dp = 0, dth = 0, dw = 0;
    for (int i = 0; i <= 60000; ++i) {
      const double t = 0.001 * i;
      const ReferenceSample a = s.sample(t, 0), b = e.sample(t);
      dp = std::max(dp, std::hypot(a.x - b.x, a.y - b.y));
      dth = std::max(dth, std::abs(a.theta - b.theta));
      dw = std::max(dw, std::abs(a.w - b.w));
    }
    std::printf("| %g | %zu | %.2e | %.2e | %.2e |\n", h, tab.t_s.size(), dp, dth, dw);
    if (prev > 0.0 && h >= 0.05) {
      EXPECT_GT(prev / dp, 20.0) << h;  // about h^6 (64x per halving)
    }
    prev = dp;
  }
}

TEST(CustomReferences, OneReferenceSampledFromTwoThreadsAtOnce) {
  // as in a sweep: copies of a scenario share the compiled data; no sample may disturb another
  SamplesSpec spec;
  spec.file = test::test_data("cusp_v.csv");
  WaypointsSpec w;
  w.points = {{0, 0, {}}, {4, 0, {}}, {6, 2, {}}, {4, 4, {}}};
  const Reference refs[] = {expression("2*sin(t/2)", "sin(t)"),
                            Reference::samples(SampledCurve::load(spec)),
                            Reference::waypoints(WaypointPath::build(w, "reference"))};
  for (const Reference& ref : refs) {
    const int n = 20000;
    std::vector<double> serial(n), a(n), b(n);
    auto run = [&](std::vector<double>& out) {
      const Reference copy = ref;  // shares the curve
      for (int i = 0; i < n; ++i) {
        const double t = 2.0 * i / n;
        const ReferenceSample s = copy.sample(t);
        out[static_cast<std::size_t>(i)] = s.x + s.theta + s.w + s.w_dot;
      }
    };
    run(serial);
    std::thread t1(run, std::ref(a)), t2(run, std::ref(b));
    t1.join();
    t2.join();
    EXPECT_EQ(a, serial);
    EXPECT_EQ(b, serial);
  }
}
