// Planned manoeuvres (Reeds-Shepp, Dubins): the plan reaches the goal, agrees with OMPL's own
// interpolation, is kinematically consistent, rests at every cusp and reverses with v_r < 0.
#include <gtest/gtest.h>

#include <cmath>
#include <ompl/base/spaces/ReedsSheppStateSpace.h>

#include "nhtrack/core/error.hpp"
#include "nhtrack/reference/maneuver.hpp"
#include "nhtrack/reference/reference.hpp"
#include "test_util.hpp"

using namespace nhtrack;

namespace {

ManeuverSpec spec(std::array<double, 3> goal, ManeuverPlanner p = ManeuverPlanner::kReedsShepp) {
  ManeuverSpec s;
  s.planner = p;
  s.goal = goal;
  s.turning_radius_m = 1.5;
  s.max_speed_m_per_s = 0.8;
  s.max_accel_m_per_s2 = 0.6;
  return s;
}

double wrap(double a) { return std::remainder(a, 2.0 * kPi); }

// every sample of a plan, with its (stretch, segment, tau)
template <class F>
void each_sample(const ManeuverPlan& plan, int per_segment, F&& f) {
  for (std::size_t st = 0; st < plan.stretches().size(); ++st) {
    const auto& segs = plan.stretches()[st].segments;
    for (std::size_t k = 0; k < segs.size(); ++k) {
      const double d = segs[k].t1_s - segs[k].t0_s;
      for (int i = 1; i < per_segment; ++i) f(st, k, d * i / per_segment, d);
    }
  }
}

}  // namespace

TEST(Maneuver, ReachesTheGoalOnSeededRandomPairs) {
  test::Rng rng(7);
  for (int i = 0; i < 50; ++i) {
    const std::array<double, 3> a{rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(-4, 4)};
    const std::array<double, 3> g{rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(-4, 4)};
    for (auto p : {ManeuverPlanner::kReedsShepp, ManeuverPlanner::kDubins}) {
      const auto plan = ManeuverPlan::plan(spec(g, p), a, "reference");
      const auto e = plan->end_pose();
      EXPECT_NEAR(e[0], g[0], 1e-9) << i;
      EXPECT_NEAR(e[1], g[1], 1e-9) << i;
      EXPECT_NEAR(wrap(e[2] - g[2]), 0.0, 1e-9) << i;
      // the last segment's sample at its end is the end pose
      const auto& st = plan->stretches().back();
      const auto& seg = st.segments.back();
      const ReferenceSample r = plan->sample(plan->stretches().size() - 1, st.segments.size() - 1,
                                             seg.t1_s - seg.t0_s);
      EXPECT_NEAR(r.x, g[0], 1e-9);
      EXPECT_NEAR(r.y, g[1], 1e-9);
      EXPECT_NEAR(r.v, 0.0, 1e-12);
      if (p == ManeuverPlanner::kDubins) {
        for (const auto& s : plan->stretches()) EXPECT_EQ(s.sigma, 1.0);
      }
    }
  }
}

TEST(Maneuver, AgreesWithOmplsInterpolation) {
  namespace ob = ompl::base;
  const std::array<double, 3> a{0.0, 0.0, 0.0}, g{-1.0, 2.5, -2.0};
  const ManeuverSpec s = spec(g);
  const auto plan = ManeuverPlan::plan(s, a, "reference");
  ob::ReedsSheppStateSpace space(s.turning_radius_m);
  ob::State *s1 = space.allocState(), *s2 = space.allocState(), *q = space.allocState();
  s1->as<ob::SE2StateSpace::StateType>()->setXY(a[0], a[1]);
  s1->as<ob::SE2StateSpace::StateType>()->setYaw(a[2]);
  s2->as<ob::SE2StateSpace::StateType>()->setXY(g[0], g[1]);
  s2->as<ob::SE2StateSpace::StateType>()->setYaw(g[2]);
  const double total = plan->total_length_m();
  EXPECT_NEAR(total, space.distance(s1, s2), 1e-9);
  // OMPL interpolates at a fraction of the path length; compare at the distance travelled
  double travelled = 0.0;
  for (const auto& st : plan->stretches()) {
    for (int i = 1; i < 20; ++i) {
      const double t = st.profile.duration_s() * i / 20.0;
      const double s_here = st.profile.at(t).s;
      std::size_t k = 0;
      while (k + 1 < st.segments.size() && st.segments[k + 1].s0_m <= s_here) ++k;
      const std::size_t st_i = static_cast<std::size_t>(&st - &plan->stretches()[0]);
      const ReferenceSample r = plan->sample(st_i, k, t - st.segments[k].t0_s);
      space.interpolate(s1, s2, (travelled + s_here) / total, q);
      const auto* se2 = q->as<ob::SE2StateSpace::StateType>();
      EXPECT_NEAR(r.x, se2->getX(), 1e-7);
      EXPECT_NEAR(r.y, se2->getY(), 1e-7);
      EXPECT_NEAR(wrap(r.theta - se2->getYaw()), 0.0, 1e-7);
    }
    travelled += st.profile.length_m();
  }
  space.freeState(s1);
  space.freeState(s2);
  space.freeState(q);
}

TEST(Maneuver, KinematicIdentitiesAndExactRates) {
  // a parallel-parking goal beside the start needs reverse stretches and cusps
  const auto plan = ManeuverPlan::plan(spec({0.0, -2.0, 0.0}), {0.0, 0.0, 0.0}, "reference");
  ASSERT_GE(plan->num_cusps(), 1u);
  bool saw_reverse = false;
  const double h = 1e-5;
  each_sample(*plan, 40, [&](std::size_t st, std::size_t k, double tau, double dur) {
    if (tau < 2 * h || tau > dur - 2 * h) return;
    const ReferenceSample r = plan->sample(st, k, tau);
    const ReferenceSample p = plan->sample(st, k, tau + h), m = plan->sample(st, k, tau - h);
    EXPECT_NEAR((p.x - m.x) / (2 * h), r.v * std::cos(r.theta), 1e-7);
    EXPECT_NEAR((p.y - m.y) / (2 * h), r.v * std::sin(r.theta), 1e-7);
    EXPECT_NEAR((p.theta - m.theta) / (2 * h), r.w, 1e-7);
    EXPECT_NEAR((p.v - m.v) / (2 * h), r.v_dot, 1e-5);
    EXPECT_NEAR((p.w - m.w) / (2 * h), r.w_dot, 1e-5);
    const double sigma = plan->stretches()[st].sigma;
    EXPECT_GE(sigma * r.v, 0.0);  // v_r < 0 exactly on reverse stretches
    saw_reverse |= sigma < 0 && r.v < -1e-3;
  });
  EXPECT_TRUE(saw_reverse);
}

TEST(Maneuver, RestsAtEveryCuspWithContinuousAcceleration) {
  const auto plan = ManeuverPlan::plan(spec({0.0, -2.0, 0.0}), {0.0, 0.0, 0.0}, "reference");
  const auto& sts = plan->stretches();
  for (std::size_t st = 0; st < sts.size(); ++st) {
    const auto& first = sts[st].segments.front();
    const auto& last = sts[st].segments.back();
    const ReferenceSample a = plan->sample(st, 0, 0.0);
    const ReferenceSample b = plan->sample(st, sts[st].segments.size() - 1, last.t1_s - last.t0_s);
    EXPECT_EQ(first.t0_s, 0.0);
    EXPECT_NEAR(a.v, 0.0, 1e-12);
    EXPECT_NEAR(a.v_dot, 0.0, 1e-12);
    EXPECT_NEAR(b.v, 0.0, 1e-12);
    EXPECT_NEAR(b.v_dot, 0.0, 1e-12);
    // within a stretch, v and v_dot are continuous across segment junctions
    for (std::size_t k = 0; k + 1 < sts[st].segments.size(); ++k) {
      const auto& s0 = sts[st].segments[k];
      const ReferenceSample e = plan->sample(st, k, s0.t1_s - s0.t0_s);
      const ReferenceSample n = plan->sample(st, k + 1, 0.0);
      EXPECT_NEAR(e.v, n.v, 1e-9);
      EXPECT_NEAR(e.v_dot, n.v_dot, 1e-9);
      EXPECT_NEAR(e.x, n.x, 1e-9);
      EXPECT_NEAR(e.y, n.y, 1e-9);
      EXPECT_NEAR(e.theta, n.theta, 1e-9);
    }
  }
}

TEST(Maneuver, HonoursTheLimits) {
  ManeuverSpec s = spec({6.0, 3.0, kPi / 2});
  const auto plan = ManeuverPlan::plan(s, {0.0, 0.0, 0.0}, "reference");
  double vmax = 0.0, amax = 0.0;
  each_sample(*plan, 200, [&](std::size_t st, std::size_t k, double tau, double) {
    const ReferenceSample r = plan->sample(st, k, tau);
    vmax = std::max(vmax, std::abs(r.v));
    amax = std::max(amax, std::abs(r.v_dot));
  });
  EXPECT_LE(vmax, s.max_speed_m_per_s * (1 + 1e-9));
  EXPECT_GT(vmax, 0.5 * s.max_speed_m_per_s);
  EXPECT_LE(amax, s.max_accel_m_per_s2 * (1 + 1e-9));
}

// Where the curvature jumps inside a stretch (arc to straight, left to right), w_r = kappa v_r
// steps by at most max_turn_rate_step_rad_per_s; with the cap lifted the same plans step by
// more (so the check sees a step), and the cap is reached, not just respected from far below.
TEST(Maneuver, TurnRateStepsAtCurvatureJumpsAreBounded) {
  const std::array<std::array<double, 3>, 4> goals{{{0.0, -2.0, 0.0}, {2.0, 1.0, kPi},
                                                   {-1.0, 3.0, -kPi / 2}, {0.5, 0.5, 2.0}}};
  for (const double cap : {0.3, 0.1}) {
    double worst_capped = 0.0, worst_free = 0.0;
    for (const auto& g : goals) {
      for (const double c : {cap, 1e9}) {
        ManeuverSpec s = spec(g);
        s.turning_radius_m = 0.5;
        s.max_turn_rate_step_rad_per_s = c;
        const auto plan = ManeuverPlan::plan(s, {0.0, 0.0, 0.0}, "reference");
        for (std::size_t st = 0; st < plan->stretches().size(); ++st) {
          const auto& segs = plan->stretches()[st].segments;
          for (std::size_t k = 0; k + 1 < segs.size(); ++k) {
            if (segs[k].kind == segs[k + 1].kind) continue;
            const double step = std::abs(plan->sample(st, k + 1, 0.0).w -
                                         plan->sample(st, k, segs[k].t1_s - segs[k].t0_s).w);
            (c == cap ? worst_capped : worst_free) = std::max(c == cap ? worst_capped : worst_free, step);
          }
        }
      }
    }
    EXPECT_LE(worst_capped, cap * (1 + 1e-9));
    EXPECT_GT(worst_capped, 0.5 * cap);
    EXPECT_GT(worst_free, 2.0 * cap);
  }
  ManeuverSpec s = spec({1.0, 0.0, 0.0});
  s.max_turn_rate_step_rad_per_s = 0.0;
  EXPECT_EQ(test::invalid_input_of([&] { ManeuverPlan::plan(s, {0, 0, 0}, "reference"); }),
            "reference.max_turn_rate_step_rad_per_s: 0: must be finite and > 0");
}

TEST(Maneuver, StartEqualToGoalHasNoMotion) {
  const auto plan = ManeuverPlan::plan(spec({1.0, 2.0, 0.3}), {1.0, 2.0, 0.3}, "reference");
  EXPECT_TRUE(plan->stretches().empty());
  EXPECT_EQ(plan->end_pose()[2], 0.3);
}

TEST(Maneuver, BadSpecsNameTheField) {
  ManeuverSpec s = spec({1.0, 0.0, 0.0});
  s.turning_radius_m = 0.0;
  try {
    ManeuverPlan::plan(s, {0, 0, 0}, "reference");
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_STREQ(e.what(), "reference.turning_radius_m: 0: must be finite and > 0");
  }
  s = spec({1.0, std::nan(""), 0.0});
  try {
    ManeuverPlan::plan(s, {0, 0, 0}, "reference");
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_STREQ(e.what(), "reference.goal[1]: nan: must be finite");
  }
  // a heading OMPL cannot reduce modulo 2 pi (1e308 tripped its assertion and aborted)
  s = spec({1.0, 0.0, 0.0});
  try {
    ManeuverPlan::plan(s, {0, 0, 1e308}, "reference");
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_STREQ(e.what(),
                 "reference.start[2]: 1e+308: must be within +/- 1e+06 rad for a planned manoeuvre "
                 "(headings are continuous; wrap it)");
  }
  s = spec({1.0, 0.0, -2e6});
  EXPECT_THROW(ManeuverPlan::plan(s, {0, 0, 0}, "reference"), InvalidInput);
  s = spec({1.0, 0.0, 1e6});  // at the bound: planned
  EXPECT_NO_THROW(ManeuverPlan::plan(s, {0, 0, 0}, "reference"));
}
