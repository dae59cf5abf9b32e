// The outcome of a run: converged, not converged or diverged, and its warnings.
#include <cmath>
#include <cstdio>

#include "nhtrack/sim/simulator.hpp"

namespace nhtrack {

const char* to_string(Outcome o) {
  switch (o) {
    case Outcome::kConverged: return "converged";
    case Outcome::kNotConverged: return "not_converged";
    case Outcome::kDiverged: return "diverged";
    case Outcome::kCollided: return "collided";
  }
  return "?";
}

std::string outcome_words(Outcome o) {
  std::string s = to_string(o);
  for (char& c : s)
    if (c == '_') c = ' ';
  return s;
}

namespace {
std::string num(double v, int prec = 3) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", prec, v);
  return buf;
}
}  // namespace

std::vector<RunWarning> scenario_warnings(const Scenario& sc) {
  std::vector<RunWarning> w;
  const AdaptiveTorqueParams& tc = sc.torque_controller;
  if (!tc.projection || !tc.adaptive) return w;
  const char* names[2] = {"mass_kg", "yaw_inertia_kg_m2"};
  const Vec2 boxes[2] = {tc.effective_projection_mass_kg(), tc.effective_projection_yaw_inertia_kg_m2()};
  const char* units[2] = {"kg", "kg m^2"};
  for (int i = 0; i < 2; ++i) {
    const Vec2& b = boxes[i];
    if (!b.allFinite()) continue;
    struct Given {
      std::string field;
      double v;
    };
    // (theta_hat0 outside its box is refused by validation)
    const Given given[2] = {
        {i == 0 ? "torque_controller.nominal_mass_kg" : "torque_controller.nominal_yaw_inertia_kg_m2",
         i == 0 ? tc.nominal_mass_kg : tc.nominal_yaw_inertia_kg_m2},
        {"torque_controller.robust.theta0[" + std::to_string(i) + "]", tc.robust.theta0(i)}};
    for (const Given& g : given) {
      if (std::isnan(g.v) || (g.v >= b(0) && g.v <= b(1))) continue;
      w.push_back({"nominal_outside_box", g.field + ": " + num(g.v) + " " + units[i] +
                                              " lies outside its own projection box torque_controller.projection." +
                                              names[i] + " [" + num(b(0)) + ", " + num(b(1)) +
                                              "]: the estimate is kept in the box, so a robot with this value "
                                              "could never be matched"});
    }
  }
  return w;
}

void judge_outcome(const Scenario& sc, Summary& s) {
  const GoalSpec& g = sc.goal;
  Convergence& c = s.convergence;
  c.position_tolerance_m = g.position_tolerance_m;
  c.heading_tolerance_rad = g.heading_tolerance_rad;
  if (s.status != Status::kOk) s.outcome = Outcome::kDiverged;
  else if (!std::isnan(s.collided_at_s)) s.outcome = Outcome::kCollided;
  else if (c.window_reached && c.max_position_error_m <= g.position_tolerance_m &&
           c.max_heading_error_rad <= g.heading_tolerance_rad)
    s.outcome = Outcome::kConverged;
  else
    s.outcome = Outcome::kNotConverged;

  s.warnings = scenario_warnings(sc);
  if (s.saturated_fraction > g.max_saturated_fraction)
    s.warnings.push_back({"saturated", "wheel torques saturated " + num(100 * s.saturated_fraction) +
                                           " % of the time (at " + num(s.plant.torque_limit_n_m) +
                                           " N m; warned above " +
                                           num(100 * g.max_saturated_fraction) + " %)"});
  if (!std::isnan(s.plant.tipped_at_s))
    s.warnings.push_back({"tipped", "the chassis tipped: roll or pitch above " + num(g.max_tilt_rad) +
                                        " rad first at t = " + num(s.plant.tipped_at_s, 4) +
                                        " s (max " + num(s.plant.max_tilt_rad) + " rad)"});
  const double peak = std::max(s.peak_abs_wheel_torque.right_n_m, s.peak_abs_wheel_torque.left_n_m);
  const double limit = s.plant.torque_limit_n_m;
  if (std::isfinite(limit)) {
    if (peak > 10.0 * limit)
      s.warnings.push_back({"implausible_torque", "peak wheel torque " + num(peak) +
                                                      " N m is above 10 x the actuator limit " +
                                                      num(limit) + " N m"});
  } else {
    const double bound = g.plausible_torque_bound_n_m(sc.robot.mass_kg, sc.robot.wheel_radius_m);
    if (peak > bound)
      s.warnings.push_back(
          {"implausible_torque",
           "peak wheel torque " + num(peak) + " N m is above the plausible bound " + num(bound) +
               " N m (" +
               (g.plausible_wheel_torque_n_m > 0 ? std::string("goal.plausible_wheel_torque_n_m")
                                                 : std::string("100 M g r / 2")) +
               "; the actuators are unlimited)"});
  }
  // With projection onto a box [lo, hi] the estimate can pass lo only by the integrator's
  // overshoot of the projected rate (park_parallel: M_hat = -1.34e-6 kg on [0, 30]); a value
  // within 1e-6 (hi - lo) below lo counts as on the box. Without projection, a value within
  // 1e-9 of the plant's M (I) below 0 is rounding (an unexcited run's estimates stay at 0 to
  // 1e-19: a line tracked exactly from its own start); anything further below is reported.
  const auto& tc = sc.torque_controller;
  auto negative = [&](int i) {
    const double v = s.min_theta_hat(i);
    if (!(v < 0.0)) return false;
    const double scale = i == 0 ? sc.robot.mass_kg : sc.robot.yaw_inertia_kg_m2;
    if (!tc.projection) return !(v >= -1e-9 * scale);
    const Vec2 box = i == 0 ? tc.effective_projection_mass_kg() : tc.effective_projection_yaw_inertia_kg_m2();
    return !(v >= box(0) - 1e-6 * (box(1) - box(0)));
  };
  const bool neg_m = negative(0), neg_i = negative(1);
  if (neg_m || neg_i) {
    std::string m = "the estimates went negative:";
    if (neg_m) m += " min M_hat = " + num(s.min_theta_hat(0)) + " kg";
    if (neg_m && neg_i) m += ",";
    if (neg_i) m += " min I_hat = " + num(s.min_theta_hat(1)) + " kg m^2";
    s.warnings.push_back({"estimate_negative", m});
  }
  // corridor and swing: judged when the goal sets them and the reference stops
  if (std::isfinite(g.corridor_m) && std::isfinite(s.corridor_max_path_distance_m) &&
      s.corridor_max_path_distance_m > g.corridor_m)
    s.warnings.push_back({"left_corridor", "the robot was " + num(s.corridor_max_path_distance_m) +
                                               " m from the planned path while the reference "
                                               "moved (goal.corridor_m = " +
                                               num(g.corridor_m) + " m)"});
  if (std::isfinite(g.max_swing_rad) && std::isfinite(s.swing_max_heading_excursion_rad) &&
      s.swing_max_heading_excursion_rad > g.max_swing_rad)
    s.warnings.push_back({"swing", "after the reference stopped the heading turned " +
                                       num(s.swing_max_heading_excursion_rad) +
                                       " rad away from the goal heading (goal.max_swing_rad = " +
                                       num(g.max_swing_rad) + " rad)"});
  // the Euler update of the internal model below 1 kHz (issue 30: it was the default)
  if (sc.control.rate_hz > 0.0 && sc.control.rate_hz < 1000.0 &&
      sc.control.estimator_update == EstimatorUpdate::kEuler && sc.torque_controller.adaptive)
    s.warnings.push_back(
        {"euler_estimator", "control.estimator_update: euler at " + num(sc.control.rate_hz) +
                                " Hz advances the internal model by forward Euler, which is not "
                                "exact below 1 kHz (the circle at 100 Hz diverges within 400 s); "
                                "exact_hold, the default, is exact at any rate"});
  // not_excited: a parameter excited in less than half of the control samples
  if (s.identification.available && s.status == Status::kOk) {
    std::string names, fractions;
    for (int i = 0; i < s.num_params; ++i)
      if (s.identification.excited_fraction(i) < 0.5) {
        names += (names.empty() ? "" : ", ") + std::string(theta_name(s, i));
        fractions += (fractions.empty() ? "" : ", ") + num(100 * s.identification.excited_fraction(i)) + " %";
      }
    if (!names.empty())
      s.warnings.push_back(
          {"not_excited", "this reference does not excite " + names + " (excited in " + fractions +
                              " of the control samples, under 50 %; torque_controller.estimator.min_excitation = " +
                              num(s.identification.min_excitation) + "): " +
                              (s.identification.hold_unexcited
                                   ? "their estimates were held where the data says nothing"
                                   : "their estimates are not determined by the data")});
  }
  // drift: over the last W = min(drift_window_s, t_end / 2) of runs of at least
  // kMinDriftRun_s (the first half is the start-up transient, which is not drift); the
  // accumulator's slope is over the same window (SummaryAccumulator::drift_from_)
  const double window = std::min(g.drift_window_s, 0.5 * s.t_end);
  if (s.status == Status::kOk && s.t_end >= GoalSpec::kMinDriftRun_s - 1e-9) {
    const double ref_m = s.plant.effective_mass_kg > 0 ? s.plant.effective_mass_kg : sc.robot.mass_kg;
    const double ref_i = s.plant.effective_yaw_inertia_kg_m2 > 0 ? s.plant.effective_yaw_inertia_kg_m2
                                                                 : sc.robot.yaw_inertia_kg_m2;
    const double lim_m = g.max_estimate_drift_per_h * ref_m, lim_i = g.max_estimate_drift_per_h * ref_i;
    const double dm = s.estimate_drift_per_h(0), di = s.estimate_drift_per_h(1);
    if (std::abs(dm) > lim_m || std::abs(di) > lim_i)
      s.warnings.push_back(
          {"estimate_drift", "over the last " + num(window) + " s the estimates moved " +
                                 num(dm) + " kg/h (M_hat) and " + num(di) +
                                 " kg m^2/h (I_hat); warned above " + num(lim_m) + " kg/h and " +
                                 num(lim_i) + " kg m^2/h (" +
                                 num(100 * g.max_estimate_drift_per_h) + " % of M and I per hour)"});
  }
}

std::string outcome_line(const Summary& s) {
  std::string l = s.scenario + ": " + outcome_words(s.outcome) + ": ";
  if (s.outcome == Outcome::kDiverged) return l + s.message;
  if (s.outcome == Outcome::kCollided)
    return l + "the footprint met obstacles[" + std::to_string(s.collided_with) + "] at t = " +
           num(s.collided_at_s, 6) + " s";
  return l + num(s.convergence.final_position_error_m) + " m and " +
         num(std::abs(s.final_error.theta_e)) + " rad from the reference at t = " + num(s.t_end, 6) +
         " s";
}

}  // namespace nhtrack
