// DOP853: the explicit Runge-Kutta method of order 8 of Dormand and Prince, with embedded
// error estimators of orders 5 and 3 and a continuous extension (dense output) of order 7, as
// published by Hairer, Norsett and Wanner, "Solving Ordinary Differential Equations I",
// 2nd ed., Springer 1993, section II.10, and their code dop853.f. Written here as an
// odeint-compatible dense-output stepper (boost::numeric::odeint::dense_output_stepper_tag:
// initialize, do_step, calc_state, current_state, ...), so that odeint's integrate_* functions
// and nhtrack's integrate_interval drive it like runge_kutta_dopri5's dense output.
//
// One step of size h from (t, y), stages k_1 .. k_12 with k_1 = f(t, y) (reused from the
// previous step: FSAL):
//   k_s   = f(t + c_s h, y + h sum_{j<s} a_sj k_j),          s = 2..12
//   y_new = y + h sum_j b_j k_j,                             (order 8; b = row 13 of a)
// Error (Hairer's combination of a 5th- and a 3rd-order estimate), with the scale
// sk_i = atol + rtol max(|y_i|, |y_new,i|) and n the state size:
//   e5_i = sum_j (b_j - bhat5_j) k_j,i,   e3_i = sum_j (b_j - bhat3_j) k_j,i
//   E5 = sum_i (e5_i / sk_i)^2,  E3 = sum_i (e3_i / sk_i)^2,
//   err = |h| E5 / sqrt(n (E5 + 0.01 E3))                    (dimensionless)
// The step is accepted if err <= 1; then k_13 = f(t + h, y_new), which is also the next
// step's k_1 (12 evaluations per accepted step, 11 per rejected one).
// Step size (dop853.f defaults: safety 0.9, 1/3 <= h_new / h <= 6, no Lund stabilisation):
//   h_new = h / clamp(err^(1/8) / 0.9, 1/6, 3),   and h_new <= h just after a rejection.
// A step that would end within 1.01 h of the end time (set_end_time) is stretched or
// shortened to land on it exactly. The first step size is Hairer's starting-step estimate
// (hinit, one extra evaluation) when initialize() is given dt0 <= 0.
// A non-finite error estimate (a NaN or infinity in some stage) ends the step as accepted,
// so that the caller sees the non-finite state and reports it.
//
// Dense output on [t, t + h], theta = (t_out - t) / h, with three more stages k_14 .. k_16
// (prepare_dense, computed once per step and only when asked for):
//   y(theta) = y + theta (F0 + (1 - theta) (F1 + theta (F2 + (1 - theta) (F3 + theta (F4
//              + (1 - theta) (F5 + theta F6))))))
//   F0 = y_new - y,  F1 = h k_1 - F0,  F2 = 2 F0 - h (k_1 + k_13),  F_{r} = h sum_j d_rj k_j
//   (r = 3..6). It interpolates y and y_new exactly and has order 7.
// The coefficients below are the published decimal values (dop853.f); tests/test_dop853.cpp
// checks them against the order conditions (all 200 rooted trees up to order 8 for b, order 7
// for the dense output at several theta, orders 5 and 3 for the estimators).
#pragma once

#include <algorithm>
#include <array>
#include <boost/numeric/odeint/stepper/stepper_categories.hpp>
#include <boost/numeric/odeint/util/unwrap_reference.hpp>
#include <cmath>
#include <cstddef>
#include <limits>
#include <stdexcept>
#include <utility>

namespace nhtrack {
namespace dop853_tableau {

// nodes c_i
inline constexpr double kC[16] = {
    0.0, 0.526001519587677318785587544488e-01, 0.789002279381515978178381316732e-01,
    0.118350341907227396726757197510, 0.281649658092772603273242802490,
    0.333333333333333333333333333333, 0.25, 0.307692307692307692307692307692,
    0.651282051282051282051282051282, 0.6, 0.857142857142857142857142857142, 1.0, 1.0, 0.1, 0.2,
    0.777777777777777777777777777778};
// a_ij, row i = stage i + 1; row 12 is b (the stage at t + h, y_new); rows 13-15 dense output
inline constexpr double kA[16][16] = {
    // stage 1, c = 0.0
    {},
    // stage 2, c = 0.526001519587677318785587544488e-01
    {5.26001519587677318785587544488e-2},
    // stage 3, c = 0.789002279381515978178381316732e-01
    {1.97250569845378994544595329183e-2, 5.91751709536136983633785987549e-2},
    // stage 4, c = 0.118350341907227396726757197510
    {2.95875854768068491816892993775e-2, 0, 8.87627564304205475450678981324e-2},
    // stage 5, c = 0.281649658092772603273242802490
    {2.41365134159266685502369798665e-1, 0, -8.84549479328286085344864962717e-1,
     9.24834003261792003115737966543e-1},
    // stage 6, c = 0.333333333333333333333333333333
    {3.7037037037037037037037037037e-2, 0, 0, 1.70828608729473871279604482173e-1,
     1.25467687566822425016691814123e-1},
    // stage 7, c = 0.25
    {3.7109375e-2, 0, 0, 1.70252211019544039314978060272e-1, 6.02165389804559606850219397283e-2,
     -1.7578125e-2},
    // stage 8, c = 0.307692307692307692307692307692
    {3.70920001185047927108779319836e-2, 0, 0, 1.70383925712239993810214054705e-1,
     1.07262030446373284651809199168e-1, -1.53194377486244017527936158236e-2,
     8.27378916381402288758473766002e-3},
    // stage 9, c = 0.651282051282051282051282051282
    {6.24110958716075717114429577812e-1, 0, 0, -3.36089262944694129406857109825,
     -8.68219346841726006818189891453e-1, 2.75920996994467083049415600797e1,
     2.01540675504778934086186788979e1, -4.34898841810699588477366255144e1},
    // stage 10, c = 0.6
    {4.77662536438264365890433908527e-1, 0, 0, -2.48811461997166764192642586468,
     -5.90290826836842996371446475743e-1, 2.12300514481811942347288949897e1,
     1.52792336328824235832596922938e1, -3.32882109689848629194453265587e1,
     -2.03312017085086261358222928593e-2},
    // stage 11, c = 0.857142857142857142857142857142
    {-9.3714243008598732571704021658e-1, 0, 0, 5.18637242884406370830023853209,
     1.09143734899672957818500254654, -8.14978701074692612513997267357,
     -1.85200656599969598641566180701e1, 2.27394870993505042818970056734e1,
     2.49360555267965238987089396762, -3.0467644718982195003823669022},
    // stage 12, c = 1.0
    {2.27331014751653820792359768449, 0, 0, -1.05344954667372501984066689879e1,
     -2.00087205822486249909675718444, -1.79589318631187989172765950534e1,
     2.79488845294199600508499808837e1, -2.85899827713502369474065508674,
     -8.87285693353062954433549289258, 1.23605671757943030647266201528e1,
     6.43392746015763530355970484046e-1},
    // stage 13, c = 1.0
    {5.42937341165687622380535766363e-2, 0, 0, 0, 0, 4.45031289275240888144113950566,
     1.89151789931450038304281599044, -5.8012039600105847814672114227,
     3.1116436695781989440891606237e-1, -1.52160949662516078556178806805e-1,
     2.01365400804030348374776537501e-1, 4.47106157277725905176885569043e-2},
    // stage 14, c = 0.1
    {5.61675022830479523392909219681e-2, 0, 0, 0, 0, 0, 2.53500210216624811088794765333e-1,
     -2.46239037470802489917441475441e-1, -1.24191423263816360469010140626e-1,
     1.5329179827876569731206322685e-1, 8.20105229563468988491666602057e-3,
     7.56789766054569976138603589584e-3, -8.298e-3},
    // stage 15, c = 0.2
    {3.18346481635021405060768473261e-2, 0, 0, 0, 0, 2.83009096723667755288322961402e-2,
     5.35419883074385676223797384372e-2, -5.49237485713909884646569340306e-2, 0, 0,
     -1.08347328697249322858509316994e-4, 3.82571090835658412954920192323e-4,
     -3.40465008687404560802977114492e-4, 1.41312443674632500278074618366e-1},
    // stage 16, c = 0.777777777777777777777777777778
    {-4.28896301583791923408573538692e-1, 0, 0, 0, 0, -4.69762141536116384314449447206,
     7.68342119606259904184240953878, 4.06898981839711007970213554331,
     3.56727187455281109270669543021e-1, 0, 0, 0, -1.39902416515901462129418009734e-3,
     2.9475147891527723389556272149, -9.15095847217987001081870187138},
};
// b - bhat5 (the 5th-order error estimate) on stages 1-12
inline constexpr double kE5[12] = {
    0.1312004499419488073250102996e-1, 0, 0, 0, 0, -0.1225156446376204440720569753e+1,
    -0.4957589496572501915214079952, 0.1664377182454986536961530415e+1,
    -0.3503288487499736816886487290, 0.3341791187130174790297318841,
    0.8192320648511571246570742613e-1, -0.2235530786388629525884427845e-1};
// bhat3 on stages 1, 9 and 12: b - bhat3 is the 3rd-order estimate
inline constexpr double kBhh[3] = {
    0.244094488188976377952755905512, 0.733846688281611857341361741547,
    0.220588235294117647058823529412e-1};
// d_ri, r = 4..7: the dense-output coefficients on the 16 stages
inline constexpr double kD[4][16] = {
    {-0.84289382761090128651353491142e+1, 0, 0, 0, 0, 0.56671495351937776962531783590,
     -0.30689499459498916912797304727e+1, 0.23846676565120698287728149680e+1,
     0.21170345824450282767155149946e+1, -0.87139158377797299206789907490,
     0.22404374302607882758541771650e+1, 0.63157877876946881815570249290,
     -0.88990336451333310820698117400e-1, 0.18148505520854727256656404962e+2,
     -0.91946323924783554000451984436e+1, -0.44360363875948939664310572000e+1},
    {0.10427508642579134603413151009e+2, 0, 0, 0, 0, 0.24228349177525818288430175319e+3,
     0.16520045171727028198505394887e+3, -0.37454675472269020279518312152e+3,
     -0.22113666853125306036270938578e+2, 0.77334326684722638389603898808e+1,
     -0.30674084731089398182061213626e+2, -0.93321305264302278729567221706e+1,
     0.15697238121770843886131091075e+2, -0.31139403219565177677282850411e+2,
     -0.93529243588444783865713862664e+1, 0.35816841486394083752465898540e+2},
    {0.19985053242002433820987653617e+2, 0, 0, 0, 0, -0.38703730874935176555105901742e+3,
     -0.18917813819516756882830838328e+3, 0.52780815920542364900561016686e+3,
     -0.11573902539959630126141871134e+2, 0.68812326946963000169666922661e+1,
     -0.10006050966910838403183860980e+1, 0.77771377980534432092869265740,
     -0.27782057523535084065932004339e+1, -0.60196695231264120758267380846e+2,
     0.84320405506677161018159903784e+2, 0.11992291136182789328035130030e+2},
    {-0.25693933462703749003312586129e+2, 0, 0, 0, 0, -0.15418974869023643374053993627e+3,
     -0.23152937917604549567536039109e+3, 0.35763911791061412378285349910e+3,
     0.93405324183624310003907691704e+2, -0.37458323136451633156875139351e+2,
     0.10409964950896230045147246184e+3, 0.29840293426660503123344363579e+2,
     -0.43533456590011143754432175058e+2, 0.96324553959188282948394950600e+2,
     -0.39177261675615439165231486172e+2, -0.14972683625798562581422125276e+3},
};

// weight w_j of row r of the combined tables: rows 0..15 = a (stage inputs; row 12 = b),
// rows 16..19 = d_3..d_6 (dense output), row 20 = b - bhat5 (the 5th-order estimate)
constexpr double weight(int r, int j) {
  if (r < 16) return kA[r][j];
  if (r < 20) return kD[r - 16][j];
  return j < 12 ? kE5[j] : 0.0;
}
// the nonzero entries of row r, so that sums skip the zeros at compile time
template <int R>
struct NonZero {
  static constexpr std::size_t count = [] {
    std::size_t n = 0;
    for (int j = 0; j < 16; ++j) n += weight(R, j) != 0.0 ? 1 : 0;
    return n;
  }();
  static constexpr std::array<int, count> index = [] {
    std::array<int, count> a{};
    std::size_t n = 0;
    for (int j = 0; j < 16; ++j)
      if (weight(R, j) != 0.0) a[n++] = j;
    return a;
  }();
};

// sum_j w_rj k_j[i] over the nonzero weights of row R
template <int R, class Stages, std::size_t... N>
inline double row_sum(const Stages& k, std::size_t i, std::index_sequence<N...>) {
  return (... + (weight(R, NonZero<R>::index[N]) * k[NonZero<R>::index[N]][i]));
}
template <int R, class Stages>
inline double row_sum(const Stages& k, std::size_t i) {
  return row_sum<R>(k, i, std::make_index_sequence<NonZero<R>::count>{});
}

}  // namespace dop853_tableau

template <class State>
class Dop853 {
 public:
  using state_type = State;
  using deriv_type = State;
  using value_type = double;
  using time_type = double;
  using order_type = unsigned short;
  using stepper_category = boost::numeric::odeint::dense_output_stepper_tag;
  static constexpr order_type order_value = 8;
  static constexpr order_type dense_order_value = 7;

  // eager_dense: compute the dense-output stages in every do_step, so that calc_state works
  // without prepare_dense (as odeint's integrate_* functions need). Otherwise call
  // prepare_dense(system) before calc_state in a step.
  Dop853(double atol, double rtol, bool eager_dense = true)
      : atol_(atol), rtol_(rtol), eager_dense_(eager_dense) {}

  order_type order() const { return order_value; }

  // dt0 <= 0: Hairer's starting-step estimate at the first do_step.
  void initialize(const State& x0, double t0, double dt0) {
    x_ = x_old_ = y_new_ = tmp_ = x0;  // also sizes dynamic states
    for (State& k : k_) k = x0;
    for (State& f : f_) f = x0;
    t_ = t_old_ = t0;
    h_ = dt0;
    h_used_ = 0.0;
    have_f0_ = false;
    fsal_pending_ = false;
    dense_ready_ = false;
  }
  // The RMS error norm over the first n entries (0: all). Entries beyond n must be
  // identically 0 (unused state slots), so that they would only dilute the norm.
  void set_norm_size(std::size_t n) { norm_size_ = n; }
  // Steps never go past t_end (+inf: no bound). Call after initialize.
  void set_end_time(double t_end) { t_end_ = t_end; }

  // One accepted step; returns (t_old, t_new). Throws std::runtime_error when the step size
  // underflows.
  template <class System>
  std::pair<double, double> do_step(System system) {
    auto& sys = static_cast<typename boost::numeric::odeint::unwrap_reference<System>::type&>(system);
    using namespace dop853_tableau;
    if (fsal_pending_) {
      k_[0] = k_[12];
      fsal_pending_ = false;
    }
    if (!have_f0_) {
      call(sys, x_, k_[0], t_);
      have_f0_ = true;
    }
    const double hmax = std::isfinite(t_end_) ? t_end_ - t_ : std::numeric_limits<double>::infinity();
    if (!(h_ > 0.0)) h_ = initial_step(sys, hmax);
    bool rejected = false;
    for (;;) {
      double h = std::min(h_, hmax);
      if (std::isfinite(t_end_) && t_ + 1.01 * h >= t_end_) h = t_end_ - t_;
      if (!(h > 10.0 * std::numeric_limits<double>::epsilon() * std::max(1.0, std::abs(t_))))
        throw std::runtime_error("step size underflow");
      stages(sys, h);
      const double err = error_norm(h);
      const double fac11 = std::pow(err, 0.125);
      if (err <= 1.0 || !std::isfinite(err)) {
        double fac = std::clamp(fac11 / kSafe, kFacMin, kFacMax);
        double hnew = h / fac;
        if (rejected) hnew = std::min(hnew, h);
        x_old_ = x_;
        t_old_ = t_;
        h_used_ = h;
        x_ = y_new_;
        t_ = (std::isfinite(t_end_) && h == t_end_ - t_old_) ? t_end_ : t_old_ + h;
        call(sys, x_, k_[12], t_);  // k_13 = f(t + h, y_new), the next k_1
        fsal_pending_ = true;
        dense_ready_ = false;
        h_ = hnew;
        if (eager_dense_) prepare_dense(system);
        return {t_old_, t_};
      }
      ++rejected_steps_;
      rejected = true;
      h_ = h / std::min(kFacMax, fac11 / kSafe);
    }
  }

  // One step of size dt from (t, x) in place, without error control (odeint's explicit
  // stepper do_step(system, x, t, dt); for convergence tests and fixed-step use).
  template <class System>
  void do_fixed_step(System system, State& x, double t, double dt) {
    auto& sys = static_cast<typename boost::numeric::odeint::unwrap_reference<System>::type&>(system);
    initialize(x, t, dt);
    call(sys, x_, k_[0], t_);
    stages(sys, dt);
    x = y_new_;
  }

  // The three dense-output stages of the last step and the interpolation coefficients.
  template <class System>
  void prepare_dense(System system) {
    if (dense_ready_) return;
    auto& sys = static_cast<typename boost::numeric::odeint::unwrap_reference<System>::type&>(system);
    using namespace dop853_tableau;
    const double h = h_used_;
    stage<13>(sys, x_old_, t_old_, h, true);
    stage<14>(sys, x_old_, t_old_, h, true);
    stage<15>(sys, x_old_, t_old_, h, true);
    for (std::size_t i = 0; i < x_.size(); ++i) {
      const double dy = x_[i] - x_old_[i];
      f_[0][i] = dy;
      f_[1][i] = h * k_[0][i] - dy;
      f_[2][i] = 2.0 * dy - h * (k_[0][i] + k_[12][i]);
      f_[3][i] = h * row_sum<16>(k_, i);
      f_[4][i] = h * row_sum<17>(k_, i);
      f_[5][i] = h * row_sum<18>(k_, i);
      f_[6][i] = h * row_sum<19>(k_, i);
    }
    dense_ready_ = true;
  }

  // The state at t in [previous_time(), current_time()] (after prepare_dense).
  void calc_state(double t, State& x) const {
    x = x_old_;
    const double th = (t - t_old_) / h_used_, th1 = 1.0 - th;
    for (std::size_t i = 0; i < x.size(); ++i) {
      double y = f_[6][i] * th;
      y = (y + f_[5][i]) * th1;
      y = (y + f_[4][i]) * th;
      y = (y + f_[3][i]) * th1;
      y = (y + f_[2][i]) * th;
      y = (y + f_[1][i]) * th1;
      y = (y + f_[0][i]) * th;
      x[i] = x_old_[i] + y;
    }
  }

  const State& current_state() const { return x_; }
  double current_time() const { return t_; }
  const State& previous_state() const { return x_old_; }
  double previous_time() const { return t_old_; }
  double current_time_step() const { return h_; }  // the size proposed for the next step
  const State& current_deriv() const { return k_[12]; }  // f(current_time, current_state)

  long evaluations() const { return evals_ + dense_evals_; }  // all right-hand-side calls
  long dense_evaluations() const { return dense_evals_; }    // those for the dense output
  long rejected_steps() const { return rejected_steps_; }

 private:
  static constexpr double kSafe = 0.9, kFacMin = 1.0 / 6.0, kFacMax = 1.0 / 0.333;

  template <class Sys>
  void call(Sys& sys, const State& x, State& dx, double t) {
    sys(x, dx, t);
    ++evals_;
  }

  // k_S = f(t0 + c_S h, x0 + h sum_j a_Sj k_j)
  template <int S, class Sys>
  void stage(Sys& sys, const State& x0, double t0, double h, bool dense = false) {
    using namespace dop853_tableau;
    for (std::size_t i = 0; i < x0.size(); ++i) tmp_[i] = x0[i] + h * row_sum<S>(k_, i);
    sys(tmp_, k_[S], t0 + kC[S] * h);
    ++(dense ? dense_evals_ : evals_);
  }

  template <class Sys>
  void stages(Sys& sys, double h) {
    stages_from<1>(sys, h);
    using namespace dop853_tableau;
    for (std::size_t i = 0; i < x_.size(); ++i) y_new_[i] = x_[i] + h * row_sum<12>(k_, i);
  }
  template <int S, class Sys>
  void stages_from(Sys& sys, double h) {
    if constexpr (S < 12) {
      stage<S>(sys, x_, t_, h);
      stages_from<S + 1>(sys, h);
    }
  }

  double error_norm(double h) const {
    using namespace dop853_tableau;
    double e5 = 0.0, e3 = 0.0;
    const std::size_t n = norm_size_ > 0 ? std::min(norm_size_, x_.size()) : x_.size();
    for (std::size_t i = 0; i < n; ++i) {
      const double sk = atol_ + rtol_ * std::max(std::abs(x_[i]), std::abs(y_new_[i]));
      const double b = row_sum<12>(k_, i);  // sum_j b_j k_j
      const double d3 = b - kBhh[0] * k_[0][i] - kBhh[1] * k_[8][i] - kBhh[2] * k_[11][i];
      const double d5 = row_sum<20>(k_, i);
      e5 += (d5 / sk) * (d5 / sk);
      e3 += (d3 / sk) * (d3 / sk);
    }
    double deno = e5 + 0.01 * e3;
    if (deno <= 0.0) deno = 1.0;
    return std::abs(h) * e5 * std::sqrt(1.0 / (static_cast<double>(n) * deno));
  }

  // Hairer's hinit for order 8: an explicit Euler probe of the second derivative
  template <class Sys>
  double initial_step(Sys& sys, double hmax) {
    double dnf = 0.0, dny = 0.0;
    for (std::size_t i = 0; i < x_.size(); ++i) {
      const double sk = atol_ + rtol_ * std::abs(x_[i]);
      dnf += (k_[0][i] / sk) * (k_[0][i] / sk);
      dny += (x_[i] / sk) * (x_[i] / sk);
    }
    double h = (dnf <= 1e-10 || dny <= 1e-10) ? 1e-6 : std::sqrt(dny / dnf) * 0.01;
    h = std::min(h, hmax);
    for (std::size_t i = 0; i < x_.size(); ++i) tmp_[i] = x_[i] + h * k_[0][i];
    call(sys, tmp_, k_[1], t_ + h);
    double der2 = 0.0;
    for (std::size_t i = 0; i < x_.size(); ++i) {
      const double sk = atol_ + rtol_ * std::abs(x_[i]);
      const double d = (k_[1][i] - k_[0][i]) / sk;
      der2 += d * d;
    }
    der2 = std::sqrt(der2) / h;
    const double der12 = std::max(std::abs(der2), std::sqrt(dnf));
    const double h1 = der12 <= 1e-15 ? std::max(1e-6, h * 1e-3) : std::pow(0.01 / der12, 1.0 / 8.0);
    return std::min({100.0 * h, h1, hmax});
  }

  double atol_, rtol_;
  bool eager_dense_;
  std::size_t norm_size_ = 0;
  State x_{}, x_old_{}, y_new_{}, tmp_{};
  std::array<State, 16> k_{};  // stages; k_[12] = f(t_new, y_new)
  std::array<State, 7> f_{};   // dense-output coefficients F0..F6
  double t_ = 0.0, t_old_ = 0.0, h_ = 0.0, h_used_ = 0.0;
  double t_end_ = std::numeric_limits<double>::infinity();
  bool have_f0_ = false, fsal_pending_ = false, dense_ready_ = false;
  long evals_ = 0, dense_evals_ = 0, rejected_steps_ = 0;
};

}  // namespace nhtrack
