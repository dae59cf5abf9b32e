// Samples references: direction and cusps, the constrained quintic fit, checks, evaluation.
#include "nhtrack/reference/samples.hpp"

#include <algorithm>
#include <cmath>

#include "curve_kinematics.hpp"
#include "nhtrack/core/error.hpp"
#include "nhtrack/reference/quintic_spline.hpp"

namespace nhtrack {
namespace {

constexpr double kSnap = 1e-3;    // of a spacing: a cusp this close to a row is on the row
constexpr double kMaxTurn = 3.0;  // rad between two rows
constexpr int kChecksPerSegment = 16;

enum Col { kT = 0, kX = 1, kY = 2, kTheta = 3, kV = 4, kW = 5 };

SourceLocation where(const SampleTable& r, std::size_t row, int col) {
  if (row >= r.line.size()) return {r.source, 0, 0};
  return {r.source, r.line[row], r.column[row][static_cast<std::size_t>(col)]};
}

[[noreturn]] void fail(const SampleTable& r, std::size_t row, int col, const std::string& value,
                       const std::string& rule) {
  throw InvalidInput(r.names[static_cast<std::size_t>(col)], value, rule, where(r, row, col));
}

// tangent P' of a fitted spline at u (segment k)
void tangent(const QuinticSegment& g, double u, double& dx, double& dy) {
  double p[2], d1[2], d2[2], d3[2];
  eval_quintic(g, u, p, d1, d2, d3);
  dx = d1[0];
  dy = d1[1];
}

// the minimum of |P'| on [a, b] (segment g): dense sampling, then golden-section refinement
double argmin_speed(const QuinticSegment& g, double a, double b) {
  auto sp = [&](double u) {
    double dx, dy;
    tangent(g, u, dx, dy);
    return std::hypot(dx, dy);
  };
  int best = 0;
  double bv = sp(a);
  for (int i = 1; i <= 64; ++i) {
    const double v = sp(a + (b - a) * i / 64.0);
    if (v < bv) bv = v, best = i;
  }
  double lo = a + (b - a) * std::max(0, best - 1) / 64.0,
         hi = a + (b - a) * std::min(64, best + 1) / 64.0;
  const double r = 0.5 * (std::sqrt(5.0) - 1.0);
  for (int i = 0; i < 80; ++i) {
    const double m1 = hi - r * (hi - lo), m2 = lo + r * (hi - lo);
    if (sp(m1) < sp(m2))
      hi = m2;
    else
      lo = m1;
  }
  return 0.5 * (lo + hi);
}

std::size_t nearest_row(const std::vector<double>& t, double tc) {
  const auto it = std::lower_bound(t.begin(), t.end(), tc);
  if (it == t.begin()) return 0;
  if (it == t.end()) return t.size() - 1;
  const std::size_t j = static_cast<std::size_t>(it - t.begin());
  return (tc - t[j - 1] < t[j] - tc) ? j - 1 : j;
}

}  // namespace

ReferenceSample SampledCurve::eval(std::size_t k, double t) const {
  const Seg& g = segs_[k];
  const double d = t - g.origin;
  const double* c[2] = {g.cx, g.cy};
  const double* q[2] = {g.qx, g.qy};
  double p[2], q0[2], q1[2], q2[2];
  for (int i = 0; i < 2; ++i) {
    const double* a = c[i];
    p[i] = a[0] + d * (a[1] + d * (a[2] + d * (a[3] + d * (a[4] + d * a[5]))));
    const double* b = q[i];
    q0[i] = b[0] + d * (b[1] + d * (b[2] + d * (b[3] + d * b[4])));
    q1[i] = b[1] + d * (2 * b[2] + d * (3 * b[3] + d * 4 * b[4]));
    q2[i] = 2 * b[2] + d * (6 * b[3] + d * 12 * b[4]);
  }
  const detail::TangentJet j{q0[0], q0[1], q1[0], q1[1], q2[0], q2[1]};
  return detail::tangent_kinematics(p[0], p[1], j, g.root ? d : 1.0, g.root ? 1.0 : 0.0, g.s, 1.0,
                                    0.0, g.theta_ref);
}

ReferenceSample SampledCurve::sample(std::size_t part, double tau) const {
  const double t = part_t0_[part] + tau;
  const std::size_t first = part_seg_[part], last = part_seg_[part + 1];
  const auto it = std::upper_bound(seg_u0_.begin() + static_cast<std::ptrdiff_t>(first) + 1,
                                   seg_u0_.begin() + static_cast<std::ptrdiff_t>(last), t);
  return eval(static_cast<std::size_t>(it - seg_u0_.begin()) - 1, t);
}

std::shared_ptr<const SampledCurve> SampledCurve::load(const SamplesSpec& spec) {
  return fit(read_samples_csv(spec.file, spec.columns), spec);
}

std::shared_ptr<const SampledCurve> SampledCurve::fit(const SampleTable& r,
                                                      const SamplesSpec& spec) {
  const std::size_t n = r.t_s.size();
  // a NaN tolerance would switch its check off without a word
  for (const auto& [key, tol] :
       {std::pair<const char*, double>{"max_heading_mismatch_rad", spec.max_heading_mismatch_rad},
        {"max_speed_mismatch_m_per_s", spec.max_speed_mismatch_m_per_s},
        {"max_turn_rate_mismatch_rad_per_s", spec.max_turn_rate_mismatch_rad_per_s}})
    if (std::isnan(tol) || tol < 0.0)
      throw InvalidInput(key, format_number(tol), "must be >= 0 (.inf switches the check off)");
  if (n < kMinRows)
    throw InvalidInput("rows", std::to_string(n),
                       "a quintic spline needs at least " + std::to_string(kMinRows) + " rows",
                       where(r, n ? n - 1 : 0, kT));
  // the first row is t = 0 of the reference; a file starting later is not shifted silently
  if (r.t_s[0] != 0.0)
    fail(r, 0, kT, format_number(r.t_s[0]),
         "the first row must be t = 0, where the reference starts (nothing is shifted: subtract " +
             format_number(r.t_s[0]) + " s from every t, or start the reference with a hold "
             "piece of that duration)");
  const bool has_theta = !r.theta_rad.empty(), has_v = !r.v_m_per_s.empty(),
             has_w = !r.w_rad_per_s.empty();
  std::vector<double> t(n);
  for (std::size_t i = 0; i < n; ++i) t[i] = r.t_s[i] - r.t_s[0];

  // first fit, through the positions only
  std::vector<SplineKnot> knots(n);
  for (std::size_t i = 0; i < n; ++i)
    knots[i] = {t[i], true, r.x_m[i], r.y_m[i], false, 0, 0, true};
  std::vector<QuinticSegment> first;
  try {
    first = fit_quintic_spline(knots, SplineEnds::kNotAKnot);
  } catch (const std::exception& e) {
    throw InvalidInput("rows", std::to_string(n), std::string("cannot be fitted: ") + e.what(),
                       where(r, 0, kT));
  }
  // direction of each row: +1, -1, or 0 (v = 0 given)
  std::vector<int> dir(n, 1);
  for (std::size_t i = 0; i < n; ++i) {
    if (has_v && r.v_m_per_s[i] == 0.0)
      dir[i] = 0;
    else if (has_theta) {
      double dx, dy;
      tangent(first[std::min(i, n - 2)], t[i], dx, dy);
      dir[i] = std::cos(r.theta_rad[i] - std::atan2(dy, dx)) >= 0.0 ? 1 : -1;
    } else if (has_v) {
      dir[i] = r.v_m_per_s[i] > 0.0 ? 1 : -1;
    }
  }
  // cusps between consecutive signed rows of opposite direction; rest at v = 0 ends
  struct Cusp {
    double t;
    std::size_t row;    // the row it is on, or n if between rows
    std::size_t after;  // inserted after this row
  };
  std::vector<Cusp> cusps;
  std::vector<std::size_t> signed_rows;
  for (std::size_t i = 0; i < n; ++i)
    if (dir[i] != 0) signed_rows.push_back(i);
  if (signed_rows.empty()) fail(r, 0, kV, "0", "every row has v = 0: the samples never move");
  if (signed_rows.front() > 1)
    fail(r, 1, kV, "0",
         "v = 0 on several rows: a stop cannot be fitted; split the file and hold in between");
  if (signed_rows.back() + 2 < n)
    fail(r, signed_rows.back() + 1, kV, "0",
         "v = 0 on several rows: a stop cannot be fitted; split the file and hold in between");
  bool rest_start = signed_rows.front() == 1, rest_end = signed_rows.back() + 2 == n;
  // a cusp on the first or last row is a rest point there
  auto on_row = [&](std::size_t row, double tc) {
    if (row == 0)
      rest_start = true;
    else if (row + 1 == n)
      rest_end = true;
    else
      cusps.push_back({tc, row, row});
  };
  for (std::size_t a = 0; a + 1 < signed_rows.size(); ++a) {
    const std::size_t i = signed_rows[a], j = signed_rows[a + 1];
    if (j > i + 2)
      fail(r, i + 1, kV, "0",
           "v = 0 on several rows: a stop cannot be fitted; split the file and hold in between");
    if (dir[i] == dir[j]) continue;
    if (j == i + 2) {
      on_row(i + 1, t[i + 1]);
      continue;
    }
    const double h = t[j] - t[i];
    double tc;
    if (has_v && r.v_m_per_s[i] * r.v_m_per_s[j] < 0.0)
      tc = t[i] + h * r.v_m_per_s[i] / (r.v_m_per_s[i] - r.v_m_per_s[j]);
    else
      tc = argmin_speed(first[i], t[i], t[j]);
    if (tc - t[i] <= kSnap * h)
      on_row(i, t[i]);
    else if (t[j] - tc <= kSnap * h)
      on_row(j, t[j]);
    else
      cusps.push_back({tc, n, i});
  }
  // the first fit is done with: its memory goes before the second (10^6 rows: 180 MB)
  std::vector<QuinticSegment>().swap(first);
  std::vector<SplineKnot>().swap(knots);
  // knots of the constrained fit
  std::vector<SplineKnot> kn;
  kn.reserve(n + cusps.size());
  std::vector<std::size_t> row_knot(n);
  std::vector<bool> zero;  // p' = 0 at the knot
  std::vector<bool> is_cusp;
  std::size_t ci = 0;
  for (std::size_t i = 0; i < n; ++i) {
    SplineKnot k{t[i], true, r.x_m[i], r.y_m[i], false, 0, 0, true};
    bool cusp_here = ci < cusps.size() && cusps[ci].row == i;
    const bool rest_here = (i == 0 && rest_start) || (i + 1 == n && rest_end);
    if (cusp_here || rest_here) {
      k.has_slope = true;
      k.smooth_c4 = !cusp_here;
    }
    row_knot[i] = kn.size();
    kn.push_back(k);
    zero.push_back(cusp_here || rest_here);
    is_cusp.push_back(cusp_here);
    if (cusp_here) ++ci;
    if (ci < cusps.size() && cusps[ci].row == n && cusps[ci].after == i) {
      kn.push_back({cusps[ci].t, false, 0, 0, true, 0, 0, true});
      zero.push_back(true);
      is_cusp.push_back(true);
      ++ci;
    }
  }
  const std::size_t nk = kn.size();
  std::vector<bool> right(nk - 1);
  for (std::size_t k = 0; k + 1 < nk; ++k) {
    if (zero[k] && zero[k + 1])
      fail(r, nearest_row(t, kn[k].u), kT, format_number(r.t_s[nearest_row(t, kn[k].u)]),
           "two neighbouring cusps or rest points: the samples are too coarse there");
    right[k] = zero[k + 1];
  }
  std::vector<QuinticSegment> segs;
  try {
    segs = fit_quintic_spline(kn, SplineEnds::kNotAKnot, right);
  } catch (const std::exception& e) {
    throw InvalidInput("rows", std::to_string(n), std::string("cannot be fitted: ") + e.what(),
                       where(r, 0, kT));
  }

  std::shared_ptr<SampledCurve> c(new SampledCurve());
  c->spec_ = spec;
  c->report_.rows = n;
  // segments, stretches and signs; sigma of the first stretch from the first signed row
  double sigma = rest_start ? dir[1] : dir[signed_rows.front()];
  c->part_seg_.assign(1, 0);
  c->part_t0_.assign(1, 0.0);
  c->segs_.reserve(nk - 1);
  c->seg_u0_.reserve(nk - 1);
  for (std::size_t k = 0; k + 1 < nk; ++k) {
    if (k > 0 && is_cusp[k]) {
      sigma = -sigma;
      c->part_seg_.push_back(k);
      c->part_t0_.push_back(kn[k].u);
      c->report_.cusp_times_s.push_back(kn[k].u);
    }
    const QuinticSegment& g = segs[k];
    Seg s;
    s.u0 = g.u0;
    s.origin = g.origin;
    std::copy(g.cx, g.cx + 6, s.cx);
    std::copy(g.cy, g.cy + 6, s.cy);
    s.root = zero[k] || zero[k + 1];
    const int lo = s.root ? 2 : 1;  // Q = P'/(u - origin) drops the zero constant term
    for (int m = 0; m + lo <= 5; ++m) {
      s.qx[m] = (m + lo) * g.cx[m + lo];
      s.qy[m] = (m + lo) * g.cy[m + lo];
    }
    s.s = sigma * (right[k] ? -1.0 : 1.0);
    c->segs_.push_back(s);
    c->seg_u0_.push_back(g.u0);
  }
  c->part_seg_.push_back(c->segs_.size());
  c->part_t0_.push_back(t[n - 1]);
  std::vector<QuinticSegment>().swap(segs);

  // |Q| > 0 and the heading, unwrapped from the first row, segment by segment
  double theta = 0.0;
  for (std::size_t k = 0; k < c->segs_.size(); ++k) {
    Seg& s = c->segs_[k];
    const double u0 = kn[k].u, u1 = kn[k + 1].u;
    for (int i = 0; i <= kChecksPerSegment; ++i) {
      const double u = u0 + (u1 - u0) * i / kChecksPerSegment;
      s.theta_ref = k == 0 && i == 0 ? 0.0 : (i == 0 ? theta : s.theta_ref);
      const ReferenceSample q = c->eval(k, u);
      const double d = u - s.origin;
      const double qx = s.qx[0] + d * (s.qx[1] + d * (s.qx[2] + d * (s.qx[3] + d * s.qx[4])));
      const double qy = s.qy[0] + d * (s.qy[1] + d * (s.qy[2] + d * (s.qy[3] + d * s.qy[4])));
      if (std::hypot(qx, qy) < kMinSpeed) {
        const std::size_t row = nearest_row(t, u);
        fail(r, row, kT, format_number(r.t_s[row]),
             "the spline's speed falls below 1e-9 m/s near t = " + format_number(u + r.t_s[0]) +
                 " s, where the heading is undefined; mark a cusp with theta_rad or v_m_per_s, "
                 "or hold in a piecewise reference");
      }
      if (k == 0 && i == 0) {
        theta = has_theta ? detail::unwrap_near(q.theta, r.theta_rad[0]) : q.theta;
        s.theta_ref = theta;
        continue;
      }
      const double prev = theta;
      theta = detail::unwrap_near(q.theta, prev);
      if (i == 0) s.theta_ref = theta;
      if (std::abs(theta - s.theta_ref) > kMaxTurn) {
        const std::size_t row = nearest_row(t, u0);
        fail(r, row, kT, format_number(r.t_s[row]),
             "the heading turns by more than 3 rad before the next row; the samples are too "
             "coarse there");
      }
    }
  }

  // given theta, v, w against the spline's
  SamplesFit& rep = c->report_;
  auto at_row = [&](std::size_t i) {
    const std::size_t k = std::min(row_knot[i], c->segs_.size() - 1);
    return c->eval(k, t[i]);
  };
  struct Worst {
    double err = -1.0, mine = 0.0;
    std::size_t row = 0;
  } wt, wv, ww;
  for (std::size_t i = 0; i < n; ++i) {
    const ReferenceSample q = at_row(i);
    auto track = [&](Worst& w, double e, double mine) {
      if (e > w.err) w = {e, mine, i};
    };
    if (has_theta) track(wt, std::abs(wrap_angle(q.theta - r.theta_rad[i])), q.theta);
    if (has_v) track(wv, std::abs(q.v - r.v_m_per_s[i]), q.v);
    if (has_w) track(ww, std::abs(q.w - r.w_rad_per_s[i]), q.w);
  }
  struct Check {
    bool given;
    const Worst& w;
    double tol;
    int col;
    double* max;
    double* at;
    const char* what;
    const char* key;
    const std::vector<double>& data;
  };
  const Check checks[] = {
      {has_theta, wt, spec.max_heading_mismatch_rad, kTheta, &rep.max_heading_mismatch_rad,
       &rep.heading_at_s, "heading", "max_heading_mismatch_rad", r.theta_rad},
      {has_v, wv, spec.max_speed_mismatch_m_per_s, kV, &rep.max_speed_mismatch_m_per_s,
       &rep.speed_at_s, "speed", "max_speed_mismatch_m_per_s", r.v_m_per_s},
      {has_w, ww, spec.max_turn_rate_mismatch_rad_per_s, kW, &rep.max_turn_rate_mismatch_rad_per_s,
       &rep.turn_rate_at_s, "turn rate", "max_turn_rate_mismatch_rad_per_s", r.w_rad_per_s}};
  for (const Check& ch : checks) {
    if (!ch.given) continue;
    *ch.max = ch.w.err;
    *ch.at = t[ch.w.row];
    if (ch.w.err > ch.tol)
      fail(r, ch.w.row, ch.col, format_number(ch.data[ch.w.row]),
           std::string("differs from the spline's ") + ch.what + " " + format_number(ch.w.mine) +
               " by " + format_number(ch.w.err) + ", more than " + ch.key + " = " +
               format_number(ch.tol) +
               ": the samples are not a path a differential drive can follow");
  }
  return c;
}

}  // namespace nhtrack
