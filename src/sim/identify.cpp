// The least-squares fit of nhtrack/sim/identify.hpp: filters, regressor, QR, Newey-West sd.
#include "nhtrack/sim/identify.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>

#include "nhtrack/core/error.hpp"

namespace nhtrack {
namespace {

// Gauss-Legendre nodes and weights on [0, 1], 6 points (exact for degree 11)
constexpr std::array<double, 6> kGaussX = {0.033765242898423987, 0.16939530676686776,
                                           0.38069040695840156,  0.61930959304159845,
                                           0.83060469323313224,  0.96623475710157601};
constexpr std::array<double, 6> kGaussW = {0.085662246189585173, 0.18038078652406930,
                                           0.23395696728634552,  0.23395696728634552,
                                           0.18038078652406930,  0.085662246189585173};

// L1 = 1/(tau s + 1) on a fixed grid, exact for the cubic through the four nearest samples:
//   y_{k+1} = a_k y_k + sum_m w_{k,m} x_{i_k + m},  a_k = exp(-h_k / tau),
//   w_{k,m} = int_0^h (1/tau) exp(-(h - s)/tau) l_m(t_k + s) ds   (l_m Lagrange's basis)
class LowPass {
 public:
  LowPass(const std::vector<double>& t, double tau) : a_(t.size()), w_(t.size()), i0_(t.size()) {
    const std::size_t n = t.size();
    for (std::size_t k = 0; k + 1 < n; ++k) {
      const double h = t[k + 1] - t[k];
      a_[k] = std::exp(-h / tau);
      const std::size_t i0 = n < 4 ? 0 : std::min(k > 0 ? k - 1 : 0, n - 4);
      const std::size_t np = std::min<std::size_t>(4, n);
      i0_[k] = i0;
      std::array<double, 4> w = {0, 0, 0, 0};
      for (std::size_t g = 0; g < kGaussX.size(); ++g) {
        const double s = kGaussX[g] * h;
        const double ts = t[k] + s;
        const double kern = kGaussW[g] * h / tau * std::exp(-(h - s) / tau);
        for (std::size_t m = 0; m < np; ++m) {
          double l = 1.0;
          for (std::size_t q = 0; q < np; ++q)
            if (q != m) l *= (ts - t[i0 + q]) / (t[i0 + m] - t[i0 + q]);
          w[m] += kern * l;
        }
      }
      w_[k] = w;
    }
  }
  std::vector<double> operator()(const std::vector<double>& x) const {
    std::vector<double> y(x.size());
    if (x.empty()) return y;
    y[0] = x[0];
    const std::size_t np = std::min<std::size_t>(4, x.size());
    for (std::size_t k = 0; k + 1 < x.size(); ++k) {
      double acc = a_[k] * y[k];
      for (std::size_t m = 0; m < np; ++m) acc += w_[k][m] * x[i0_[k] + m];
      y[k + 1] = acc;
    }
    return y;
  }

 private:
  std::vector<double> a_;
  std::vector<std::array<double, 4>> w_;
  std::vector<std::size_t> i0_;
};

// S x = s L1 x = (x - L1 x) / tau
std::vector<double> derivative_of(const std::vector<double>& x, const std::vector<double>& lx,
                                  double tau) {
  std::vector<double> d(x.size());
  for (std::size_t k = 0; k < x.size(); ++k) d[k] = (x[k] - lx[k]) / tau;
  return d;
}

double median_step(const std::vector<double>& t) {
  std::vector<double> h(t.size() - 1);
  for (std::size_t k = 0; k + 1 < t.size(); ++k) h[k] = t[k + 1] - t[k];
  std::nth_element(h.begin(), h.begin() + static_cast<long>(h.size() / 2), h.end());
  return h[h.size() / 2];
}

// The logged torque x as an instantaneous signal: acting `latency` later (linear between rows,
// x_0 before), through the lag T dz/dt = x - z (z = x for T = 0; the input taken linear
// between rows).
std::vector<double> sampled_torque(const std::vector<double>& t, const std::vector<double>& x,
                                   double latency, double lag) {
  const std::size_t n = t.size();
  std::vector<double> y(x);
  if (latency > 0.0) {
    std::size_t j = 0;
    for (std::size_t k = 0; k < n; ++k) {
      const double tq = t[k] - latency;
      if (tq <= t[0]) {
        y[k] = x[0];
        continue;
      }
      while (j + 1 < n && t[j + 1] < tq) ++j;
      y[k] = x[j] + (tq - t[j]) / (t[j + 1] - t[j]) * (x[j + 1] - x[j]);
    }
  }
  if (lag == 0.0) return y;
  return LowPass(t, lag)(y);
}

// The first stage L1 = 1/(tau s + 1) of the torque at the wheel when the logged x_j is held
// from row j to row j + 1 and acts `latency` later (x_0 before), through the lag
// T dz/dt = u - z: exact for the piecewise-constant u. Over a stretch of length h with u
// constant, from (z0, y0):
//   z = u + (z0 - u) e^{-h/T},
//   y = u + A e^{-h/T} + (y0 - u - A) e^{-h/tau},  A = (z0 - u) T / (T - tau)   (T != tau),
//   y = u + ((z0 - u) h / tau + y0 - u) e^{-h/tau}                               (T = tau),
//   y = u + (y0 - u) e^{-h/tau}                                                   (T = 0).
std::vector<double> held_low_pass(const std::vector<double>& t, const std::vector<double>& x,
                                  double latency, double lag, double tau) {
  const std::size_t n = t.size();
  std::vector<double> out(n);
  double z = x[0], y = x[0], s = t[0];
  auto advance = [&](double to, double u) {
    const double h = to - s;
    if (h <= 0.0) return;
    const double et = std::exp(-h / tau);
    if (lag == 0.0) {
      y = u + (y - u) * et;
    } else {
      const double el = std::exp(-h / lag);
      if (std::abs(lag - tau) > 1e-9 * tau) {
        const double amp = (z - u) * lag / (lag - tau);
        y = u + amp * el + (y - u - amp) * et;
      } else {
        y = u + ((z - u) * h / tau + y - u) * et;
      }
      z = u + (z - u) * el;
    }
    s = to;
  };
  std::size_t j = 0;  // x[j] acts at time s
  for (std::size_t k = 0; k < n; ++k) {
    while (j + 1 < n && t[j + 1] + latency <= t[k]) {
      advance(t[j + 1] + latency, x[j]);
      ++j;
    }
    advance(t[k], x[j]);
    out[k] = y;
  }
  return out;
}

std::string pct(double x) { return format_number(std::round(x * 1000.0) / 10.0) + " %"; }

std::string round_sig(double x, int sig = 3) {
  if (x == 0.0 || !std::isfinite(x)) return format_number(x);
  const double p = std::pow(10.0, sig - 1 - static_cast<int>(std::floor(std::log10(std::abs(x)))));
  return format_number(std::round(x * p) / p);
}

}  // namespace

void IdentifyOptions::validate() const {
  auto need = [](bool ok, const char* field, double v, const char* rule) {
    if (!ok) throw InvalidInput(field, format_number(v), rule);
  };
  need(std::isfinite(wheel_radius_m) && wheel_radius_m > 0, "robot.wheel_radius_m", wheel_radius_m,
       "must be > 0 (give it with --set robot.wheel_radius_m=R when the log is not a run directory)");
  need(std::isfinite(half_track_m) && half_track_m > 0, "robot.half_track_m", half_track_m,
       "must be > 0 (give it with --set robot.half_track_m=R when the log is not a run directory)");
  need(std::isfinite(filter_time_constant_s) && filter_time_constant_s >= 0,
       "identify.filter_time_constant_s", filter_time_constant_s, "must be >= 0 (0: from the sample step)");
  need(std::isfinite(sign_smoothing_rad_per_s) && sign_smoothing_rad_per_s > 0,
       "identify.sign_smoothing_rad_per_s", sign_smoothing_rad_per_s, "must be > 0");
  need(std::isfinite(torque_latency_s) && torque_latency_s >= 0 && torque_latency_s <= 1,
       "identify.torque_latency_s", torque_latency_s, "must be within [0, 1] s");
  need(std::isfinite(torque_lag_s) && torque_lag_s >= 0 && torque_lag_s <= 1,
       "identify.torque_lag_s", torque_lag_s, "must be within [0, 1] s");
  need(std::isfinite(stiction_speed_rad_per_s) && stiction_speed_rad_per_s >= 0,
       "identify.stiction_speed_rad_per_s", stiction_speed_rad_per_s, "must be >= 0 (0: off)");
  need(std::isfinite(max_relative_sd) && max_relative_sd > 0, "identify.max_relative_sd",
       max_relative_sd, "must be > 0");
}

std::vector<double> low_pass(const std::vector<double>& t, const std::vector<double>& x, double tau) {
  return LowPass(t, tau)(x);
}

IdentifyResult identify(const IdentifyLog& log, const IdentifyOptions& opt) {
  opt.validate();
  const std::size_t n = log.t_s.size();
  const SourceLocation where{log.source, 0, 0};
  if (n < 8)
    throw InvalidInput("rows", std::to_string(n), "too short: identification needs at least 8 rows",
                       where);
  IdentifyResult res;
  res.options = opt;
  res.wheel_angles = log.wheel_angles;
  const double r = opt.wheel_radius_m, rr = opt.half_track_m;
  const double h = median_step(log.t_s);
  const double tau = opt.filter_time_constant_s > 0 ? opt.filter_time_constant_s : std::max(10.0 * h, 0.1);
  res.sample_step_s = h;
  res.filter_time_constant_s = tau;
  const std::vector<double>& t = log.t_s;
  const LowPass l1(t, tau);
  auto twice = [&](const std::vector<double>& x) { return l1(l1(x)); };

  // per wheel: L omega, s L omega, and omega itself for the sign; near[j][k]: wheel j was
  // slower than stiction_speed within the filters' memory (8 tau_f) before row k
  std::array<std::vector<double>, 2> lw, slw, sgn;
  std::array<std::vector<char>, 2> near;
  for (int j = 0; j < 2; ++j) {
    const std::vector<double>& q = j == 0 ? log.right : log.left;
    std::vector<double> omega(n);
    if (log.wheel_angles) {
      // omega for the sign only: central differences (one-sided at the ends)
      for (std::size_t k = 0; k < n; ++k) {
        const std::size_t a = k > 0 ? k - 1 : 0, b = k + 1 < n ? k + 1 : n - 1;
        omega[k] = (q[b] - q[a]) / (t[b] - t[a]);
      }
      const std::vector<double> sq = derivative_of(q, l1(q), tau);  // S phi = L1 omega
      lw[j] = l1(sq);                                                // L omega
      slw[j] = derivative_of(sq, lw[j], tau);                       // S S phi = s L omega
    } else {
      omega = q;
      const std::vector<double> lq = l1(q);
      lw[j] = l1(lq);
      slw[j] = derivative_of(lq, lw[j], tau);  // S L1 omega = s L omega
    }
    near[j].assign(n, 0);
    if (opt.stiction_speed_rad_per_s > 0) {
      double last_slow = -std::numeric_limits<double>::infinity();
      for (std::size_t k = 0; k < n; ++k) {
        if (std::abs(omega[k]) < opt.stiction_speed_rad_per_s) last_slow = t[k];
        near[j][k] = t[k] - last_slow <= 8.0 * tau ? 1 : 0;
      }
    }
    std::vector<double> s(n);
    for (std::size_t k = 0; k < n; ++k) s[k] = std::tanh(omega[k] / opt.sign_smoothing_rad_per_s);
    sgn[j] = twice(s);
  }
  auto torque = [&](const std::vector<double>& x) {
    return opt.torque_held
               ? l1(held_low_pass(t, x, opt.torque_latency_s, opt.torque_lag_s, tau))
               : twice(sampled_torque(t, x, opt.torque_latency_s, opt.torque_lag_s));
  };
  const std::vector<double> ltr = torque(log.tau_right_n_m);
  const std::vector<double> ltl = torque(log.tau_left_n_m);

  // the samples after the filters' start-up
  const double t_start = t[0] + 20.0 * tau;
  std::size_t k0 = 0;
  while (k0 < n && t[k0] < t_start - 1e-9 * tau) ++k0;
  const long m = static_cast<long>(n - k0);
  constexpr long kMinSamples = 100;
  if (m < kMinSamples)
    throw InvalidInput("t_s", format_number(t[n - 1] - t[0]) + " s",
                       "too short: after the filters' start-up of " + round_sig(20.0 * tau, 6) +
                           " s (20 filter time constants, identify.filter_time_constant_s) " +
                           std::to_string(std::max(0L, m)) + " samples remain; at least " +
                           std::to_string(kMinSamples) + " are needed",
                       where);
  res.samples_used = m;
  res.t_first_s = t[k0];
  res.t_last_s = t[n - 1];

  Eigen::MatrixXd phi(2 * m, 4);
  Eigen::VectorXd y(2 * m);
  double wmin = std::numeric_limits<double>::infinity(), wmax = -wmin;
  long active = 0;
  for (long i = 0; i < m; ++i) {
    const std::size_t k = k0 + static_cast<std::size_t>(i);
    const double dv = 0.5 * r * (slw[0][k] + slw[1][k]);         // s L v [m/s^2]
    const double dw = 0.5 * r / rr * (slw[0][k] - slw[1][k]);    // s L w [rad/s^2]
    res.max_abs_dv_dt_m_per_s2 = std::max(res.max_abs_dv_dt_m_per_s2, std::abs(dv));
    res.max_abs_dw_dt_rad_per_s2 = std::max(res.max_abs_dw_dt_rad_per_s2, std::abs(dw));
    for (int j = 0; j < 2; ++j) {
      const double sj = j == 0 ? 1.0 : -1.0;
      const long row = 2 * i + j;
      if (near[static_cast<std::size_t>(j)][k]) {  // left out: a zero row adds nothing
        phi.row(row).setZero();
        y(row) = 0.0;
        continue;
      }
      ++active;
      phi(row, 0) = 0.5 * r * dv;
      phi(row, 1) = sj * 0.5 * r / rr * dw;
      phi(row, 2) = sgn[j][k];
      phi(row, 3) = lw[j][k];
      y(row) = j == 0 ? ltr[k] : ltl[k];
      wmin = std::min(wmin, lw[j][k]);
      wmax = std::max(wmax, lw[j][k]);
    }
  }
  res.min_wheel_speed_rad_per_s = wmin;
  res.max_wheel_speed_rad_per_s = wmax;
  res.rows_used = active;
  if (active < 2 * kMinSamples)
    throw InvalidInput("rows", std::to_string(active),
                       "too few rows away from stiction (identify.stiction_speed_rad_per_s): at "
                       "least " + std::to_string(2 * kMinSamples) + " are needed",
                       where);
  const double rows = static_cast<double>(active);
  res.torque_rms_n_m = std::sqrt(y.squaredNorm() / rows);

  // columns scaled to unit RMS
  Eigen::Vector4d scale;
  for (int c = 0; c < 4; ++c) {
    const double s = std::sqrt(phi.col(c).squaredNorm() / rows);
    scale(c) = s > 0 ? s : 1.0;
    phi.col(c) /= scale(c);
  }
  const Eigen::Matrix4d info = phi.transpose() * phi / rows;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> eig(info);
  res.min_eigenvalue = eig.eigenvalues()(0);
  res.condition_number = eig.eigenvalues()(0) > 0 ? eig.eigenvalues()(3) / eig.eigenvalues()(0)
                                                  : std::numeric_limits<double>::infinity();

  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(phi);
  const Eigen::Matrix4d rq = qr.matrixQR().topRows(4).triangularView<Eigen::Upper>();
  bool singular = false;
  for (int c = 0; c < 4; ++c)
    if (!(std::abs(rq(c, c)) > 1e-12 * std::sqrt(rows))) singular = true;
  Eigen::Vector4d theta = Eigen::Vector4d::Constant(std::numeric_limits<double>::quiet_NaN());
  Eigen::Matrix4d cov_white = Eigen::Matrix4d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Matrix4d cov = cov_white;
  if (!singular) {
    theta = qr.solve(y);
    const Eigen::VectorXd e = y - phi * theta;
    res.residual_rms_n_m = std::sqrt(e.squaredNorm() / rows);
    const Eigen::Matrix4d rinv =
        rq.triangularView<Eigen::Upper>().solve(Eigen::Matrix4d::Identity());
    const Eigen::Matrix4d bread = rinv * rinv.transpose();  // (Phi^T Phi)^{-1}
    cov_white = e.squaredNorm() / (rows - 4.0) * bread;
    // Newey-West: g_k over the sample's two rows, Bartlett weights over m lags
    Eigen::MatrixXd g(4, m);
    for (long i = 0; i < m; ++i)
      g.col(i) = phi.row(2 * i).transpose() * e(2 * i) + phi.row(2 * i + 1).transpose() * e(2 * i + 1);
    const long lags = std::min<long>(m - 1, static_cast<long>(std::ceil(20.0 * tau / h)));
    res.newey_west_lags = static_cast<int>(lags);
    Eigen::Matrix4d meat = g * g.transpose();
    for (long l = 1; l <= lags; ++l) {
      const double wl = 1.0 - static_cast<double>(l) / static_cast<double>(lags + 1);
      const Eigen::Matrix4d gl = g.leftCols(m - l) * g.rightCols(m - l).transpose();
      meat += wl * (gl + gl.transpose());
    }
    cov = bread * meat * bread;
  }
  for (int c = 0; c < 4; ++c) {
    IdentifiedParameter& p = res.params[static_cast<std::size_t>(c)];
    p.value = theta(c) / scale(c);
    p.sd = std::sqrt(std::max(0.0, cov(c, c))) / scale(c);
    p.sd_white = std::sqrt(std::max(0.0, cov_white(c, c))) / scale(c);
  }

  // determination, in the order M, I, c, d
  const double wrms = std::sqrt(phi.col(3).squaredNorm() / rows) * scale(3);
  const std::array<double, 4> floors = {0.0, 0.0, 0.05 * res.torque_rms_n_m,
                                        wrms > 0 ? 0.05 * res.torque_rms_n_m / wrms : 0.0};
  const std::array<const char*, 4> units = {"kg", "kg m^2", "N m", "N m s"};
  std::vector<std::pair<int, std::string>> bad;
  for (int c = 0; c < 4; ++c) {
    const IdentifiedParameter& p = res.params[static_cast<std::size_t>(c)];
    const double bound = opt.max_relative_sd * std::max(std::abs(p.value), floors[static_cast<std::size_t>(c)]);
    std::string why;
    if (singular || !std::isfinite(p.value))
      why = "the regressor's columns are linearly dependent on this log";
    else if (c < 2 && p.value <= 0)
      why = "the estimate is not positive (sd " + round_sig(p.sd) + " " + units[static_cast<std::size_t>(c)] + ")";
    else if (!(p.sd <= bound))
      why = "sd " + round_sig(p.sd) + " " + units[static_cast<std::size_t>(c)] + " is more than " +
            pct(opt.max_relative_sd) + " of " +
            (std::abs(p.value) >= floors[static_cast<std::size_t>(c)] ? "the estimate"
                                                                     : "the floor " + round_sig(floors[static_cast<std::size_t>(c)])) +
            " (identify.max_relative_sd)";
    if (!why.empty()) bad.emplace_back(c, why);
  }
  if (!bad.empty()) {
    const int c = bad.front().first;
    std::string lacks;
    if (c == 0)
      lacks = "the log's filtered acceleration |dv/dt| never exceeds " +
              round_sig(res.max_abs_dv_dt_m_per_s2) + " m/s^2";
    else if (c == 1)
      lacks = "the log's filtered turn acceleration |dw/dt| never exceeds " +
              round_sig(res.max_abs_dw_dt_rad_per_s2) + " rad/s^2";
    else
      lacks = "the filtered wheel speeds stay within [" + round_sig(wmin) + ", " + round_sig(wmax) +
              "] rad/s; Coulomb and viscous friction are told apart by wheel speeds that vary "
              "widely and change sign";
    std::string rule = "not determined: " + bad.front().second + "; " + lacks;
    for (std::size_t i = 1; i < bad.size(); ++i)
      rule += std::string(i == 1 ? "; not determined either: " : ", ") +
              IdentifyResult::kNames[static_cast<std::size_t>(bad[i].first)];
    rule += "; drive an exciting reference (the built-in scenario excite, docs/identify.md)";
    const IdentifiedParameter& p = res.params[static_cast<std::size_t>(c)];
    throw InvalidInput(IdentifyResult::kNames[static_cast<std::size_t>(c)],
                       std::isfinite(p.value) ? round_sig(p.value, 4) : "(none)", rule, where);
  }
  return res;
}

}  // namespace nhtrack
