#include "nhtrack/sim/simulator.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "grid_reference.hpp"
#include "nhtrack/sim/integrator.hpp"
#include "summary_accumulator.hpp"

namespace nhtrack {
namespace detail {
SimResult simulate_sampled(const Scenario& sc, const SimOptions& opt);  // sampled.cpp
}

namespace {

class Run {
 public:
  Run(const Scenario& sc, const SimOptions& opt)
      : sc_(sc), loop_(sc), opt_(opt), acc_(sc, loop_.torque_controller().num_params(), loop_.reference()),
        n_grid_(grid_size(sc)), grid_ref_(loop_.reference(), sc.output_dt_s, n_grid_) {
    tol_ = 1e-9 * sc.output_dt_s;
    if (opt_.record_trace) trace_.reserve(static_cast<std::size_t>(n_grid_));
  }

  SimResult go() {
    SimResult res;
    const auto t_start = std::chrono::steady_clock::now();
    State x = loop_.initial_state();
    // interval k is [ends[k-1], ends[k]] with the formula of reference piece pieces[k]
    std::vector<double> ends;
    std::vector<std::size_t> pieces;
    {
      const auto bps = loop_.reference().breakpoints();
      std::vector<std::pair<double, bool>> cuts;  // (time, is a reference breakpoint)
      for (double b : bps)
        if (b < sc_.duration_s) cuts.push_back({b, true});
      for (double b : loop_.controller_breakpoints())
        if (b > 0.0 && b < sc_.duration_s &&
            std::none_of(bps.begin(), bps.end(), [&](double r) { return r == b; }))
          cuts.push_back({b, false});
      std::sort(cuts.begin(), cuts.end());
      std::size_t piece = 0;
      pieces.push_back(piece);
      for (const auto& [t, is_ref] : cuts) {
        ends.push_back(t);
        if (is_ref) ++piece;
        pieces.push_back(piece);
      }
      ends.push_back(sc_.duration_s);
    }
    double ta = 0.0;
    bool ok = true;
    for (std::size_t k = 0; k < ends.size() && ok; ++k) {
      const double tb = ends[k];
      const bool last = k + 1 == ends.size();
      loop_.set_piece(pieces[k]);
      cache_valid_ = false;  // the last evaluation used the previous piece's formula
      ok = at_step_end(x, ta, observe(x, ta), true, true);
      if (!ok) break;
      ok = segment(x, ta, tb, last);
      ta = tb;
    }
    const auto t_stop = std::chrono::steady_clock::now();
    grid_ref_.publish();
    Summary& s = res.summary;
    acc_.finish(s, last_state_, t_last_, last_error_);
    s.status = status_;
    s.message = message_;
    s.integrator.name = to_string(integ_.kind);
    if (is_adaptive(integ_.kind)) {
      s.integrator.rtol = integ_.rtol;
      s.integrator.atol = integ_.atol;
    } else {
      s.integrator.step_s = integ_.step_s;
    }
    s.integrator.steps = steps_;
    s.integrator.rhs_evals = rhs_evals_;
    s.integrator.dense_rhs_evals = dense_evals_;
    s.wall_time_s = std::chrono::duration<double>(t_stop - t_start).count();
    s.plant.type = "ideal";
    s.plant.effective_mass_kg = sc_.robot.mass_kg;
    s.plant.effective_yaw_inertia_kg_m2 = sc_.robot.yaw_inertia_kg_m2;
    s.plant.total_mass_kg = sc_.robot.mass_kg;
    s.plant.torque_limit_n_m = sc_.actuator_limits.wheel_torque_n_m;
    res.trace = std::move(trace_);
    return res;
  }

 private:
  static double grid_time(const Scenario& sc, long i) {
    return std::min(static_cast<double>(i) * sc.output_dt_s, sc.duration_s);
  }
  double grid_time(long i) const { return grid_time(sc_, i); }
  // the output grid's points: 0, dt, 2 dt, ... and the final time
  static long grid_size(const Scenario& sc) {
    const double dt = sc.output_dt_s;
    long n = static_cast<long>(std::floor(sc.duration_s / dt * (1.0 + 1e-12))) + 1;
    if (grid_time(sc, n - 1) < sc.duration_s - 1e-9 * dt) ++n;  // final point
    return n;
  }

  // false (and status set) if s or the controller's outputs at (s, t) are non-finite
  bool check(const State& s, double t, const Observation& o) {
    if (const char* bad = non_finite(s, o)) {
      status_ = Status::kDiverged;
      message_ = std::string("non-finite ") + bad + " at t = " + format_number(t) + " s";
      t_last_ = t;
      return false;
    }
    return true;
  }

  // the observation at (s, t), computed once: the stepper's last evaluation when it was at
  // (s, t) (fsal; its tracking error is added here), else a fresh one. The disturbance is
  // computed only for a trace row.
  const Observation& observe(const State& s, double t) {
    if (cache_valid_ && cache_t_ == t && cache_s_ == s) {
      obs_ = cache_obs_;
      ClosedLoop::with_error(s, obs_);
    } else {
      obs_ = loop_.observe(s, t, opt_.record_trace);
    }
    return obs_;
  }

  void mark_last(const State& s, double t, const Observation& o) {
    last_error_ = o.error;
    last_state_ = s;
    t_last_ = t;
  }

  bool record_grid(const State& s, double t, const Observation& o) {
    if (!check(s, t, o)) return false;
    acc_.add_grid(t, o, s);
    step_peaks_.add(t, peak_values(o));
    if (opt_.record_trace) trace_.push_back(make_row(t, s, o));
    mark_last(s, t, o);
    return true;
  }

  bool record_step(const State& s, double t, const Observation& o) {
    if (!check(s, t, o)) return false;
    acc_.add_peak(o);
    last_end_peaks_ = peak_values(o);
    step_peaks_.add(t, last_end_peaks_);
    mark_last(s, t, o);
    return true;
  }

  // step_peaks.hpp: a new maximum inside the step is searched for on the dense output
  template <class StateAt>
  void refine_peaks(StateAt&& at) {
    const double dt = sc_.output_dt_s;
    step_peaks_.refine(sampled_peaks_, [&](std::size_t k, double a, double b) {
      detail::golden_max(a, b, 1e-3 * dt, [&](double t) {
        State x;
        at(t, x);
        const Observation o = loop_.observe(x, t, false);
        if (non_finite(x, o)) return -std::numeric_limits<double>::infinity();
        const detail::PeakValues v = peak_values(o);
        acc_.raise_peaks(v);
        return v[k];
      });
    });
    const detail::PeakValues b = step_peaks_.best();
    for (std::size_t k = 0; k < b.size(); ++k) sampled_peaks_[k] = std::max(sampled_peaks_[k], b[k]);
  }

  // the step end (t, x) and the grid points within tol of it: one observation for all of them.
  // A grid row is stamped with its grid time, or with t at a segment start (a breakpoint).
  bool at_step_end(const State& x, double t, const Observation& o, bool grid_here,
                   bool segment_start = false) {
    if (!record_step(x, t, o)) return false;
    while (grid_here && gi_ < n_grid_ && grid_time(gi_) <= t + tol_) {
      if (!record_grid(x, segment_start ? t : grid_time(gi_), o)) return false;
      ++gi_;
    }
    return true;
  }

  // grid points strictly inside the step (t_old, t_new - tol), from the dense output
  template <class StateAt>
  bool grid_inside(double t_new, StateAt&& at) {
    while (gi_ < n_grid_) {
      const double g = grid_time(gi_);
      if (g >= t_new - tol_) break;
      State xg;
      at(g, xg);
      // what depends on g alone, from an earlier run on this grid if one recorded it
      const TimeValues* known = grid_ref_.find(gi_, g, loop_.piece());
      const Observation o = loop_.observe(xg, g, opt_.record_trace, known);
      if (!known) grid_ref_.record(gi_, g, loop_.piece(), o);
      if (!record_grid(xg, g, o)) return false;
      ++gi_;
    }
    return true;
  }

  bool segment(State& x, double ta, double tb, bool last) {
    auto sys = [this](const State& s, State& ds, double t) {
      ++rhs_evals_;
      loop_.rhs(s, ds, t, &cache_obs_);
      cache_t_ = t;
      cache_s_ = s;
      cache_valid_ = true;
    };
    const IntervalOutcome r = integrate_interval(
        integ_, sys, x, ta, tb, budget_,
        [&](double t_old, double t_new, const State& xn, auto&& at) {
          // the step end first: the dense output (dop853) evaluates inside the step after it
          const Observation end = observe(xn, t_new);
          step_peaks_.start(t_old, last_end_peaks_);
          // a grid point at tb belongs to the next segment's start, unless this is the last
          const bool grid_here = last || t_new < tb - tol_;
          if (!grid_inside(t_new, at) || !at_step_end(xn, t_new, end, grid_here)) return false;
          refine_peaks(at);
          return true;
        },
        loop_.norm_size());
    steps_ += r.steps;
    dense_evals_ += r.dense_evals;
    if (r.kind == IntervalOutcome::kFailed) {
      status_ = Status::kStepLimit;
      message_ = r.message;
    }
    return r.kind == IntervalOutcome::kDone;
  }

  const Scenario& sc_;
  ClosedLoop loop_;
  const IntegratorOptions integ_ = resolved_integrator(sc_.integrator, loop_.reference().has_speed_profile());
  SimOptions opt_;
  SummaryAccumulator acc_;
  Trace trace_;
  long n_grid_ = 0;
  detail::GridReference grid_ref_;  // the reference and sin t, cos t at the grid times
  long gi_ = 0;
  double tol_ = 0.0;
  long steps_ = 0;
  // accepted steps against integrator.max_steps, projected to the run's end (integrator.hpp)
  StepBudget budget_{integ_.max_steps, sc_.duration_s};
  long rhs_evals_ = 0;
  long dense_evals_ = 0;
  Status status_ = Status::kOk;
  std::string message_;
  double t_last_ = 0.0;
  TrackingError last_error_;  // at the last recorded instant
  State last_state_{};
  // the stepper's most recent evaluation, reused for the step-end observation
  Observation cache_obs_;
  Observation obs_;
  detail::StepPeaks step_peaks_;
  detail::PeakValues last_end_peaks_{};  // at the last step end (the next step's start)
  detail::PeakValues sampled_peaks_{};   // largest samples so far, refinements not counted
  State cache_s_{};
  double cache_t_ = 0.0;
  bool cache_valid_ = false;
};

}  // namespace

SimResult simulate(const Scenario& sc_in, const SimOptions& opt) {
  // duration_s: auto is resolved on a copy (a scenario loaded from YAML already is)
  Scenario resolved;
  if (sc_in.duration_auto) {
    resolved = sc_in;
    resolved.resolve_duration();
  }
  const Scenario& sc = sc_in.duration_auto ? resolved : sc_in;
  SimResult r;
  if (sc.control.rate_hz > 0.0) {
    r = detail::simulate_sampled(sc, opt);
  } else {
    Run run(sc, opt);
    r = run.go();
  }
  r.summary.plant.wheel_radius_m = sc.robot.wheel_radius_m;
  r.summary.plant.half_track_m = sc.robot.half_track_m;
  if (sc.duration_auto) r.summary.duration_s_resolved = sc.duration_s;
  judge_outcome(sc, r.summary);
  return r;
}

}  // namespace nhtrack
