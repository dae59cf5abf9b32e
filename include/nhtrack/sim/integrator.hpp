// Integration of one smooth interval [ta, tb] with Boost.Odeint, shared by the simulator and
// the integrator tests.
//
//   dopri5  adaptive Dormand-Prince 5(4), controlled dense-output stepper. The local error of
//           component i is kept below atol + rtol (|x_i| + dt |dx_i/dt|) (odeint's default
//           error checker). The last step is shortened so that it lands exactly on tb.
//           States between step ends come from the method's dense output (4th order).
//   dop853  adaptive Dormand-Prince 8(5,3) (dop853.hpp): the RMS norm of Hairer's combined
//           5th/3rd-order estimate, with scale atol + rtol max(|x_i|, |x_new,i|), is kept <= 1.
//           The step that would end within 1.01 h of tb lands on it exactly. States between
//           step ends come from the method's 7th-order dense output; its three extra
//           evaluations are made only for a step in which a state is asked for.
//   rk4     classical Runge-Kutta with fixed step h from ta; the last step is shortened to
//           land on tb. A state between step ends is an extra RK4 step of the remaining
//           length from the previous step end (the main trajectory is unchanged).
//
// The step budget (StepBudget). A run may take at most integrator.max_steps accepted steps
// in all (N_max). So that a run which cannot finish within them stops early instead of
// grinding to N_max (a stiff or diverging loop, e.g. a huge disturbance), the budget also
// projects: after every window of W = 100 000 accepted steps that advanced the time by
// dt_W [s], the steps still needed at that window's rate are
//   N_rest = (t_end - t) W / dt_W
// and when N_used + N_rest > N_max the run stops at t, with status step_limit and a message
// naming the window's mean step dt_W / W [s]. A run that would finish within the budget at
// its current rate is never stopped early; a fixed-step rk4 run that needs more than N_max
// steps stops after its first window.
//
// After every accepted step, observer(t_old, t_new, x_new, at) is called, where
// at(t, out) gives the state at any t in [t_old, t_new]. Returning false stops.
// norm_size > 0: dop853's error norm counts only the first norm_size entries (the rest are
// unused slots that stay 0); the other methods use a max norm, which zeros do not change.
#pragma once

#include <algorithm>
// only the steppers used below: <boost/numeric/odeint.hpp> also parses every other stepper,
// uBLAS and parts of Boost.Math (docs/build.md, item 4)
#include <boost/numeric/odeint/stepper/generation/generation_dense_output_runge_kutta.hpp>
#include <boost/numeric/odeint/stepper/generation/generation_runge_kutta_dopri5.hpp>
#include <boost/numeric/odeint/stepper/generation/make_dense_output.hpp>
#include <boost/numeric/odeint/stepper/runge_kutta4.hpp>
#include <boost/numeric/odeint/stepper/runge_kutta_dopri5.hpp>
#include <cmath>
#include <cstdio>
#include <exception>
#include <limits>
#include <string>
#include <utility>

#include "nhtrack/core/error.hpp"
#include "nhtrack/sim/dop853.hpp"
#include "nhtrack/sim/scenario.hpp"

namespace nhtrack {

// A run's accepted-step budget, shared by the intervals it integrates (see the header).
class StepBudget {
 public:
  static constexpr long kWindow = 100'000;
  // t_end = +inf: the budget only counts (no projection)
  StepBudget(long max_steps, double t_end) : max_steps_(max_steps), t_end_(t_end) {}
  long used() const { return used_; }
  long max_steps() const { return max_steps_; }
  // One more accepted step ending at t; false (and `message` set) when the run must stop.
  bool step(double t, std::string& message) {
    if (window_steps_ == 0) window_t0_ = t;  // the window's first step end
    ++used_;
    if (used_ > max_steps_) {
      message = "exceeded integrator.max_steps at t = " + format_number(t) + " s";
      return false;
    }
    if (++window_steps_ <= kWindow) return true;
    const double dt = t - window_t0_;
    const double rest = std::isfinite(t_end_) && t < t_end_
                            ? (t_end_ - t) * static_cast<double>(kWindow) / std::max(dt, 1e-300)
                            : 0.0;
    window_steps_ = 0;
    if (static_cast<double>(used_) + rest <= static_cast<double>(max_steps_)) return true;
    char buf[320];
    std::snprintf(buf, sizeof buf,
                  "integrator.max_steps (%ld) would be exceeded: at t = %s s the last %ld steps "
                  "were %.3g s each, and the %.6g s left need about %.3g more (stiff or "
                  "diverging dynamics)",
                  max_steps_, format_number(t).c_str(), kWindow, dt / static_cast<double>(kWindow),
                  t_end_ - t, rest);
    message = buf;
    return false;
  }

 private:
  long max_steps_;
  double t_end_;
  long used_ = 0;
  long window_steps_ = 0;
  double window_t0_ = 0.0;
};

struct IntervalOutcome {
  enum Kind { kDone, kStopped, kFailed } kind = kDone;
  std::string message;  // for kFailed
  long steps = 0;
  long dense_evals = 0;  // right-hand-side calls made for the dense output (dop853)
};

template <class StateT, class Sys, class Observer>
IntervalOutcome integrate_interval(const IntegratorOptions& opt, Sys& sys, StateT& x, double ta,
                                   double tb, StepBudget& budget, Observer&& observer,
                                   std::size_t norm_size = 0) {
  namespace odeint = boost::numeric::odeint;
  IntervalOutcome out;
  auto system = [&sys](const StateT& s, StateT& ds, double t) { sys(s, ds, t); };
  if (opt.kind == IntegratorKind::kDop853) {
    Dop853<StateT> st(opt.atol, opt.rtol, /*eager_dense=*/false);
    st.set_norm_size(norm_size);
    st.initialize(x, ta, 0.0);  // Hairer's starting step
    st.set_end_time(tb);
    auto finish = [&](IntervalOutcome::Kind k) {
      out.kind = k;
      out.dense_evals = st.dense_evaluations();
      return out;
    };
    double t = ta;
    try {
      while (t < tb) {
        const auto [t_old, t_new] = st.do_step(system);
        t = t_new;
        ++out.steps;
        if (!budget.step(t, out.message)) return finish(IntervalOutcome::kFailed);
        auto at = [&](double tg, StateT& xg) {
          st.prepare_dense(system);
          st.calc_state(tg, xg);
        };
        if (!observer(t_old, t_new, st.current_state(), at)) {
          x = st.current_state();
          return finish(IntervalOutcome::kStopped);
        }
      }
    } catch (const std::exception& e) {
      out.message = "integrator failed at t = " + format_number(t) + " s: " + e.what();
      return finish(IntervalOutcome::kFailed);
    }
    x = st.current_state();
    return finish(IntervalOutcome::kDone);
  }
  if (opt.kind == IntegratorKind::kDopri5) {
    auto dense = odeint::make_dense_output(opt.atol, opt.rtol, odeint::runge_kutta_dopri5<StateT>());
    const double end_tol = 1e-12 * std::max(1.0, std::abs(tb));
    dense.initialize(x, ta, std::min(1e-3, tb - ta));
    double t = ta;
    try {
      while (tb - t > end_tol) {
        // never step across tb: shorten the proposed step so it lands on tb
        if (t + 1.1 * dense.current_time_step() >= tb)
          dense.initialize(dense.current_state(), t, tb - t);
        const auto [t_old, t_new] = dense.do_step(system);
        if (!(t_new > t_old)) {
          out.kind = IntervalOutcome::kFailed;
          out.message = "step size underflow at t = " + format_number(t_old) + " s";
          return out;
        }
        t = t_new;
        ++out.steps;
        if (!budget.step(t, out.message)) {
          out.kind = IntervalOutcome::kFailed;
          return out;
        }
        auto at = [&dense](double tg, StateT& xg) { dense.calc_state(tg, xg); };
        if (!observer(t_old, t_new, dense.current_state(), at)) {
          x = dense.current_state();
          out.kind = IntervalOutcome::kStopped;
          return out;
        }
      }
    } catch (const std::exception& e) {
      out.kind = IntervalOutcome::kFailed;
      out.message = "integrator failed at t = " + format_number(t) + " s: " + e.what();
      return out;
    }
    x = dense.current_state();
    return out;
  }
  odeint::runge_kutta4<StateT> rk;
  const double h = opt.step_s;
  const double end_tol = 1e-9 * h;
  double t = ta;
  for (long n = 0; tb - t > end_tol; ++n) {
    double t_next = ta + static_cast<double>(n + 1) * h;
    if (t_next > tb - end_tol) t_next = tb;
    const StateT x_old = x;
    const double t_old = t;
    rk.do_step(system, x, t, t_next - t);
    t = t_next;
    ++out.steps;
    if (!budget.step(t, out.message)) {
      out.kind = IntervalOutcome::kFailed;
      return out;
    }
    auto at = [&](double tg, StateT& xg) {
      xg = x_old;
      if (tg > t_old) rk.do_step(system, xg, t_old, tg - t_old);
    };
    if (!observer(t_old, t, x, at)) {
      out.kind = IntervalOutcome::kStopped;
      return out;
    }
  }
  return out;
}

// The same with a budget of step_budget accepted steps and no projection.
template <class StateT, class Sys, class Observer>
IntervalOutcome integrate_interval(const IntegratorOptions& opt, Sys& sys, StateT& x, double ta,
                                   double tb, long step_budget, Observer&& observer,
                                   std::size_t norm_size = 0) {
  StepBudget budget(step_budget, std::numeric_limits<double>::infinity());
  return integrate_interval(opt, sys, x, ta, tb, budget, std::forward<Observer>(observer), norm_size);
}

}  // namespace nhtrack
