// The spline's system (quintic_spline.hpp): where the header says sparse LU, the equations, with
// each knot's given value substituted and ordered by their first unknown, form a band matrix,
// solved by Gaussian elimination with partial pivoting in band storage: O(n) time and memory (a
// general sparse LU took 2.5 GB and 140 s for 10^6 knots). The header's comment is left as it is
// so that this change recompiles one file.
#include "nhtrack/reference/quintic_spline.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace nhtrack {
namespace {

using Row6 = std::array<double, 6>;  // coefficients on (p0, d0, a0, p1, d1, a1)

// D, E h, F h^2 of an interval of length h as rows over its Hermite data
void def_rows(double h, Row6& D, Row6& Eh, Row6& Fh2) {
  D = {-1.0, -h, -0.5 * h * h, 1.0, 0.0, 0.0};
  Eh = {0.0, -h, -h * h, 0.0, h, 0.0};
  Fh2 = {0.0, 0.0, -h * h, 0.0, 0.0, h * h};
}

Row6 combo(double h, double cd, double ce, double cf, int power) {
  Row6 D, Eh, Fh2, r;
  def_rows(h, D, Eh, Fh2);
  const double s = 1.0 / std::pow(h, power);
  for (int i = 0; i < 6; ++i) r[i] = (cd * D[i] + ce * Eh[i] + cf * Fh2[i]) * s;
  return r;
}
Row6 third_start(double h) { return combo(h, 60, -24, 3, 3); }
Row6 third_end(double h) { return combo(h, 60, -36, 9, 3); }
Row6 fourth_start(double h) { return combo(h, -360, 168, -24, 4); }
Row6 fourth_end(double h) { return combo(h, 360, -192, 36, 4); }
Row6 fifth(double h) { return combo(h, 720, -360, 60, 5); }

using Terms = std::vector<std::array<double, 3>>;  // (knot, kind, coefficient)

// interval k-to-k+1 row: coefficients on (p_k, d_k, a_k, p_{k+1}, d_{k+1}, a_{k+1})
void put(Terms& terms, std::size_t k, const Row6& r, double sign) {
  for (int i = 0; i < 6; ++i)
    terms.push_back({static_cast<double>(k + static_cast<std::size_t>(i / 3)),
                     static_cast<double>(i % 3), sign * r[static_cast<std::size_t>(i)]});
}

// Every equation of the spline, in a fixed order, as emit(terms, rx, ry); generated again for
// the residual check instead of being stored.
template <class Emit>
void spline_equations(std::span<const SplineKnot> knots, SplineEnds ends, Emit&& emit) {
  const std::size_t n = knots.size();
  Terms terms;
  auto h_of = [&](std::size_t k) { return knots[k + 1].u - knots[k].u; };
  // knot equations
  for (std::size_t k = 0; k < n; ++k) {
    const SplineKnot& kn = knots[k];
    if (kn.has_value) emit(Terms{{static_cast<double>(k), 0.0, 1.0}}, kn.x, kn.y);
    if (kn.has_slope) emit(Terms{{static_cast<double>(k), 1.0, 1.0}}, kn.dx, kn.dy);
    if (k == 0 || k + 1 == n) continue;
    const double hl = h_of(k - 1), hr = h_of(k);
    terms.clear();
    put(terms, k - 1, third_end(hl), 1.0);
    put(terms, k, third_start(hr), -1.0);
    emit(terms, 0.0, 0.0);
    if (!kn.smooth_c4) continue;
    terms.clear();
    put(terms, k - 1, fourth_end(hl), 1.0);
    put(terms, k, fourth_start(hr), -1.0);
    emit(terms, 0.0, 0.0);
  }
  // end conditions: two per end, one where the end knot has a slope
  for (int side = 0; side < 2; ++side) {
    const bool left = side == 0;
    const std::size_t end = left ? 0 : n - 1;
    const int count = knots[end].has_slope ? 1 : 2;
    for (int c = 0; c < count; ++c) {
      terms.clear();
      if (ends == SplineEnds::kNatural) {
        const std::size_t seg = left ? 0 : n - 2;
        const Row6 r = left ? (c == 0 ? third_start(h_of(seg)) : fourth_start(h_of(seg)))
                            : (c == 0 ? third_end(h_of(seg)) : fourth_end(h_of(seg)));
        put(terms, seg, r, 1.0);
      } else {
        // fifth derivative continuous at interior knot j (between intervals j-1 and j)
        const std::size_t j =
            left ? 1 + static_cast<std::size_t>(c) : n - 2 - static_cast<std::size_t>(c);
        if (j < 1 || j + 1 >= n) throw std::runtime_error("too few knots for not-a-knot ends");
        put(terms, j - 1, fifth(h_of(j - 1)), 1.0);
        put(terms, j, fifth(h_of(j)), -1.0);
      }
      emit(terms, 0.0, 0.0);
    }
  }
}

// The system in scaled unknowns z (P = z, P' = z / scale, P'' = z / scale^2, scale the mean
// interval), each equation divided by its largest coefficient. A knot's given value is
// substituted (its P is no unknown), which leaves about 2 unknowns a knot; the equations,
// ordered by their first unknown, form a band matrix (about 3 below and 5 above the diagonal),
// solved by Gaussian elimination with partial pivoting in band storage: O(n) time and memory,
// where a general sparse LU took 2.5 GB and 140 s for 10^6 knots.
class BandSystem {
 public:
  BandSystem(std::span<const SplineKnot> knots, double scale) : knots_(knots), scale_(scale) {
    const std::size_t n = knots.size();
    col_.assign(3 * n, -1);
    long c = 0;
    for (std::size_t k = 0; k < n; ++k)
      for (int kind = 0; kind < 3; ++kind)
        if (kind != 0 || !knots[k].has_value) col_[3 * k + static_cast<std::size_t>(kind)] = c++;
    unknowns_ = static_cast<std::size_t>(c);
  }
  double col_scale(int kind) const {
    return kind == 0 ? 1.0 : kind == 1 ? 1.0 / scale_ : 1.0 / (scale_ * scale_);
  }
  // the equation's largest scaled coefficient (its divisor)
  double row_max(const Terms& terms) const {
    double m = 0.0;
    for (const auto& t : terms) m = std::max(m, std::abs(t[2] * col_scale(static_cast<int>(t[1]))));
    return m == 0.0 ? 1.0 : m;
  }
  long column(const std::array<double, 3>& t) const {
    return col_[3 * static_cast<std::size_t>(t[0]) + static_cast<std::size_t>(t[1])];
  }
  bool is_value_equation(const Terms& terms) const {
    return terms.size() == 1 && terms[0][1] == 0.0 && knots_[static_cast<std::size_t>(terms[0][0])].has_value;
  }

  // x, y: the scaled unknowns P, P', P'' of every knot (3 n each), P of a valued knot its value
  void solve(SplineEnds ends, std::vector<double>& x, std::vector<double>& y) {
    const std::size_t n = knots_.size(), N = unknowns_;
    // pass 1: each equation's first and last unknown, to order them and size the band
    std::vector<std::pair<long, std::size_t>> first;  // (first unknown, equation number)
    std::vector<long> last;
    std::size_t eq = 0;
    spline_equations(knots_, ends, [&](const Terms& terms, double, double) {
      if (is_value_equation(terms)) return;
      long lo = std::numeric_limits<long>::max(), hi = -1;
      for (const auto& t : terms)
        if (column(t) >= 0 && t[2] != 0.0) lo = std::min(lo, column(t)), hi = std::max(hi, column(t));
      if (hi < 0) lo = hi = 0;
      first.emplace_back(lo, eq++);
      last.push_back(hi);
    });
    if (eq != N)
      throw std::runtime_error("spline equations are not square (" + std::to_string(eq + n - (3 * n - N)) +
                               " for " + std::to_string(3 * n) + " unknowns)");
    std::stable_sort(first.begin(), first.end());
    std::vector<std::size_t> row_of(N);
    long kl = 0, ku = 0;
    for (std::size_t r = 0; r < N; ++r) {
      row_of[first[r].second] = r;
      kl = std::max(kl, static_cast<long>(r) - first[r].first);
      ku = std::max(ku, last[first[r].second] - static_cast<long>(r));
    }
    std::vector<std::pair<long, std::size_t>>().swap(first);
    std::vector<long>().swap(last);
    // band storage: row r keeps the columns r - kl .. r + kl + ku (room for the pivoting's fill)
    kl_ = kl;
    w_ = static_cast<std::size_t>(2 * kl + ku + 1);
    a_.assign(N * w_, 0.0);
    bx_.assign(N, 0.0);
    by_.assign(N, 0.0);
    eq = 0;
    spline_equations(knots_, ends, [&](const Terms& terms, double rx, double ry) {
      if (is_value_equation(terms)) return;
      const double m = row_max(terms);
      const std::size_t r = row_of[eq++];
      for (const auto& t : terms) {
        if (t[2] == 0.0) continue;  // outside the band, maybe
        const double v = t[2] * col_scale(static_cast<int>(t[1])) / m;
        const long c = column(t);
        if (c >= 0) {
          at(r, c) += v;
        } else {  // a given value: to the right-hand side
          const SplineKnot& kn = knots_[static_cast<std::size_t>(t[0])];
          rx -= t[2] * kn.x;
          ry -= t[2] * kn.y;
        }
      }
      bx_[r] += rx / m;
      by_[r] += ry / m;
    });
    std::vector<std::size_t>().swap(row_of);
    eliminate();
    // back substitution, then the scaled unknowns of every knot
    std::vector<double> zx(N), zy(N);
    const long hi_off = static_cast<long>(w_) - kl_ - 1;  // kl + ku: U's upper bandwidth
    for (long r = static_cast<long>(N) - 1; r >= 0; --r) {
      double sx = bx_[static_cast<std::size_t>(r)], sy = by_[static_cast<std::size_t>(r)];
      const long end = std::min(static_cast<long>(N) - 1, r + hi_off);
      for (long c = r + 1; c <= end; ++c) {
        const double v = at(static_cast<std::size_t>(r), c);
        sx -= v * zx[static_cast<std::size_t>(c)];
        sy -= v * zy[static_cast<std::size_t>(c)];
      }
      const double d = at(static_cast<std::size_t>(r), r);
      zx[static_cast<std::size_t>(r)] = sx / d;
      zy[static_cast<std::size_t>(r)] = sy / d;
    }
    std::vector<double>().swap(a_);
    x.assign(3 * n, 0.0);
    y.assign(3 * n, 0.0);
    for (std::size_t k = 0; k < n; ++k)
      for (std::size_t kind = 0; kind < 3; ++kind) {
        const long c = col_[3 * k + kind];
        x[3 * k + kind] = c >= 0 ? zx[static_cast<std::size_t>(c)] : knots_[k].x;
        y[3 * k + kind] = c >= 0 ? zy[static_cast<std::size_t>(c)] : knots_[k].y;
      }
  }

 private:
  double& at(std::size_t r, long c) {
    return a_[r * w_ + static_cast<std::size_t>(c - (static_cast<long>(r) - kl_))];
  }
  // Gaussian elimination with partial pivoting within the band
  void eliminate() {
    const long N = static_cast<long>(unknowns_), span = static_cast<long>(w_) - kl_ - 1;  // kl + ku
    for (long j = 0; j < N; ++j) {
      long p = j;
      const long last_row = std::min(N - 1, j + kl_);
      for (long r = j + 1; r <= last_row; ++r)
        if (std::abs(at(static_cast<std::size_t>(r), j)) > std::abs(at(static_cast<std::size_t>(p), j))) p = r;
      if (at(static_cast<std::size_t>(p), j) == 0.0) throw std::runtime_error("spline system is singular");
      const long end = std::min(N - 1, j + span);
      if (p != j) {
        for (long c = j; c <= end; ++c)
          std::swap(at(static_cast<std::size_t>(j), c), at(static_cast<std::size_t>(p), c));
        std::swap(bx_[static_cast<std::size_t>(j)], bx_[static_cast<std::size_t>(p)]);
        std::swap(by_[static_cast<std::size_t>(j)], by_[static_cast<std::size_t>(p)]);
      }
      const double d = at(static_cast<std::size_t>(j), j);
      for (long r = j + 1; r <= last_row; ++r) {
        const double f = at(static_cast<std::size_t>(r), j) / d;
        if (f == 0.0) continue;
        at(static_cast<std::size_t>(r), j) = 0.0;
        for (long c = j + 1; c <= end; ++c)
          at(static_cast<std::size_t>(r), c) -= f * at(static_cast<std::size_t>(j), c);
        bx_[static_cast<std::size_t>(r)] -= f * bx_[static_cast<std::size_t>(j)];
        by_[static_cast<std::size_t>(r)] -= f * by_[static_cast<std::size_t>(j)];
      }
    }
  }

  std::span<const SplineKnot> knots_;
  double scale_;
  std::vector<long> col_;  // unknown of (knot, kind), -1 for a given value
  std::size_t unknowns_ = 0, w_ = 0;
  long kl_ = 0;
  std::vector<double> a_, bx_, by_;
};

// Taylor coefficients of interval data about its start (right = false) or end
void coefficients(const double q[6], double h, bool right, double c[6]) {
  const double D = q[3] - q[0] - q[1] * h - 0.5 * q[2] * h * h;
  const double E = q[4] - q[1] - q[2] * h;
  const double F = q[5] - q[2];
  if (!right) {
    c[0] = q[0];
    c[1] = q[1];
    c[2] = 0.5 * q[2];
    c[3] = (10 * D - 4 * E * h + 0.5 * F * h * h) / (h * h * h);
    c[4] = (-15 * D + 7 * E * h - F * h * h) / (h * h * h * h);
    c[5] = (6 * D - 3 * E * h + 0.5 * F * h * h) / (h * h * h * h * h);
    return;
  }
  c[0] = q[3];
  c[1] = q[4];
  c[2] = 0.5 * q[5];
  c[3] = (60 * D - 36 * E * h + 9 * F * h * h) / (6 * h * h * h);
  c[4] = (360 * D - 192 * E * h + 36 * F * h * h) / (24 * h * h * h * h);
  c[5] = (720 * D - 360 * E * h + 60 * F * h * h) / (120 * h * h * h * h * h);
}

}  // namespace

std::vector<QuinticSegment> fit_quintic_spline(std::span<const SplineKnot> knots, SplineEnds ends,
                                               const std::vector<bool>& origin_at_right) {
  const std::size_t n = knots.size();
  if (n < 2) throw std::runtime_error("a spline needs at least 2 knots");
  for (std::size_t k = 0; k + 1 < n; ++k)
    if (!(knots[k + 1].u > knots[k].u)) throw std::runtime_error("knots must increase");
  const double scale = (knots.back().u - knots.front().u) / static_cast<double>(n - 1);
  BandSystem sys(knots, scale);
  std::vector<double> X, Y;
  sys.solve(ends, X, Y);
  // the residual of every equation (the given values included), generated again
  {
    double rx2 = 0.0, ry2 = 0.0, bx2 = 0.0, by2 = 0.0;
    spline_equations(knots, ends, [&](const Terms& terms, double rx, double ry) {
      const double m = sys.row_max(terms);
      double ax = 0.0, ay = 0.0;
      for (const auto& t : terms) {
        const std::size_t i = 3 * static_cast<std::size_t>(t[0]) + static_cast<std::size_t>(t[1]);
        const double v = t[2] * sys.col_scale(static_cast<int>(t[1])) / m;
        ax += v * X[i];
        ay += v * Y[i];
      }
      rx2 += (ax - rx / m) * (ax - rx / m), ry2 += (ay - ry / m) * (ay - ry / m);
      bx2 += (rx / m) * (rx / m), by2 += (ry / m) * (ry / m);
    });
    double x2 = 0.0, y2 = 0.0;
    for (std::size_t i = 0; i < X.size(); ++i) x2 += X[i] * X[i], y2 += Y[i] * Y[i];
    const double tol = 1e-8 * (1.0 + std::sqrt(bx2) + std::sqrt(by2) + std::sqrt(x2) + std::sqrt(y2));
    if (!(std::sqrt(rx2) <= tol && std::sqrt(ry2) <= tol)) throw std::runtime_error("spline system is singular");
  }
  for (std::size_t i = 0; i < X.size(); ++i) {
    X[i] *= sys.col_scale(static_cast<int>(i % 3));
    Y[i] *= sys.col_scale(static_cast<int>(i % 3));
  }
  std::vector<QuinticSegment> out(n - 1);
  for (std::size_t k = 0; k + 1 < n; ++k) {
    QuinticSegment& s = out[k];
    s.u0 = knots[k].u;
    s.u1 = knots[k + 1].u;
    const bool right = k < origin_at_right.size() && origin_at_right[k];
    s.origin = right ? s.u1 : s.u0;
    double qx[6], qy[6];
    for (int i = 0; i < 6; ++i) {
      qx[i] = X[3 * k + static_cast<std::size_t>(i)];
      qy[i] = Y[3 * k + static_cast<std::size_t>(i)];
    }
    // imposed values hold exactly (the solve meets them to rounding)
    for (int e = 0; e < 2; ++e) {
      const SplineKnot& kn = knots[k + static_cast<std::size_t>(e)];
      if (kn.has_value) {
        qx[3 * e] = kn.x;
        qy[3 * e] = kn.y;
      }
      if (kn.has_slope) {
        qx[3 * e + 1] = kn.dx;
        qy[3 * e + 1] = kn.dy;
      }
    }
    coefficients(qx, s.u1 - s.u0, right, s.cx);
    coefficients(qy, s.u1 - s.u0, right, s.cy);
  }
  return out;
}

void eval_quintic(const QuinticSegment& s, double u, double p[2], double d1[2], double d2[2],
                  double d3[2]) {
  const double t = u - s.origin;
  const double* c[2] = {s.cx, s.cy};
  for (int i = 0; i < 2; ++i) {
    const double* a = c[i];
    p[i] = a[0] + t * (a[1] + t * (a[2] + t * (a[3] + t * (a[4] + t * a[5]))));
    d1[i] = a[1] + t * (2 * a[2] + t * (3 * a[3] + t * (4 * a[4] + t * 5 * a[5])));
    d2[i] = 2 * a[2] + t * (6 * a[3] + t * (12 * a[4] + t * 20 * a[5]));
    d3[i] = 6 * a[3] + t * (24 * a[4] + t * 60 * a[5]);
  }
}

}  // namespace nhtrack
