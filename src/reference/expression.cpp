// Expression references: evaluation of the compiled program, the theta_r table, the checks.
#include "nhtrack/reference/expression.hpp"

#include <algorithm>
#include <array>
#include <cstdint>
#include <cmath>
#include <limits>

#include "curve_kinematics.hpp"
#include "expression_ops.hpp"
#include "nhtrack/core/error.hpp"

namespace nhtrack {
namespace {

constexpr double kMaxStep = 0.25;      // s, longest theta table step
constexpr double kStepTurn = 0.5;      // rad, proposed turn per step
constexpr double kMaxHalfTurn = 0.75;  // rad, accepted turn per half step

double speed_of(const double d[8]) { return std::hypot(d[1], d[5]); }
// d|p'|^2/dt / 2
double speed_slope(const double d[8]) { return d[1] * d[2] + d[5] * d[6]; }
double turn_rate(const double d[8]) {
  return (d[1] * d[6] - d[5] * d[2]) / (d[1] * d[1] + d[5] * d[5]);
}

}  // namespace

void ExpressionCurve::derivatives(double tau, double out[8]) const {
  std::array<double, kMaxRegisters> r;
  r[0] = tau;
  const std::size_t n = code_.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Instr& in = code_[i];
    const double a = r[static_cast<std::size_t>(in.a)];
    const double b = r[static_cast<std::size_t>(in.b)];
    double& v = r[i + 1];
    switch (static_cast<detail::ExprOp>(in.op)) {
      case detail::ExprOp::kConst:
        v = in.c;
        break;
      case detail::ExprOp::kAdd:
        v = a + b;
        break;
      case detail::ExprOp::kSub:
        v = a - b;
        break;
      case detail::ExprOp::kMul:
        v = a * b;
        break;
      case detail::ExprOp::kDiv:
        v = a / b;
        break;
      case detail::ExprOp::kNeg:
        v = -a;
        break;
      case detail::ExprOp::kRecip:
        v = 1.0 / a;
        break;
      case detail::ExprOp::kSqrt:
        v = std::sqrt(a);
        break;
      case detail::ExprOp::kPowC:
        v = std::pow(a, in.c);
        break;
      case detail::ExprOp::kPow:
        v = std::pow(a, b);
        break;
      case detail::ExprOp::kSin:
        v = std::sin(a);
        break;
      case detail::ExprOp::kCos:
        v = std::cos(a);
        break;
      case detail::ExprOp::kTan:
        v = std::tan(a);
        break;
      case detail::ExprOp::kExp:
        v = std::exp(a);
        break;
      case detail::ExprOp::kLog:
        v = std::log(a);
        break;
      case detail::ExprOp::kAtan:
        v = std::atan(a);
        break;
      case detail::ExprOp::kAtan2:
        v = std::atan2(a, b);
        break;
      case detail::ExprOp::kSinh:
        v = std::sinh(a);
        break;
      case detail::ExprOp::kCosh:
        v = std::cosh(a);
        break;
      case detail::ExprOp::kTanh:
        v = std::tanh(a);
        break;
      case detail::ExprOp::kAddC:
        v = a + in.c;
        break;
      case detail::ExprOp::kMulC:
        v = a * in.c;
        break;
      case detail::ExprOp::kSinCos:
        v = std::sin(a);
        r[i + 2] = std::cos(a);
        break;
      case detail::ExprOp::kNop:
        break;
      default:
        v = std::numeric_limits<double>::quiet_NaN();
        break;
    }
  }
  for (int k = 0; k < 8; ++k) out[k] = r[static_cast<std::size_t>(out_[k])];
}

ReferenceSample ExpressionCurve::kinematics(const double d[8], double theta_ref) const {
  const detail::TangentJet j{d[1], d[5], d[2], d[6], d[3], d[7]};
  return detail::tangent_kinematics(d[0], d[4], j, 1.0, 0.0, sigma_, 1.0, 0.0, theta_ref);
}

ReferenceSample ExpressionCurve::sample(double tau) const {
  double d[8];
  double theta_ref;
  if (tau <= table_t_.back()) {
    // the bucket of width kMaxStep gives the last entry at or before its start
    const double b = std::max(0.0, tau / kMaxStep);
    std::size_t k = bucket_[std::min(bucket_.size() - 1, static_cast<std::size_t>(b))];
    while (k + 1 < table_t_.size() && table_t_[k + 1] <= tau) ++k;
    theta_ref = table_theta_[k];
  } else {
    // past the table: unwrap by stepping from its end (no allocation), a bounded distance
    if (!(tau - table_t_.back() <= kMaxPastTable_s))
      throw InvalidInput("t_s", format_number(tau),
                         "is past the expression's heading table, which ends at t = " +
                             format_number(table_t_.back()) + " s (at most " +
                             format_number(kMaxPastTable_s) +
                             " s further are followed); a run's duration_s extends the table");
    double t = table_t_.back();
    theta_ref = table_theta_.back();
    derivatives(t, d);
    while (t < tau) {
      const double w = std::abs(turn_rate(d));
      double h = std::min(kMaxStep, tau - t);
      if (w > 0.0) h = std::min(h, kStepTurn / w);
      if (!(h > 1e-9)) break;  // non-finite rates: leave it to the simulator's finiteness check
      t = std::min(tau, t + h);
      derivatives(t, d);
      theta_ref = detail::unwrap_near(std::atan2(sigma_ * d[5], sigma_ * d[1]), theta_ref);
    }
  }
  derivatives(tau, d);
  return kinematics(d, theta_ref);
}

void ExpressionCurve::build_table(double horizon_s, const std::string& field,
                                  const std::string& duration_field) {
  // an unbounded curve gets kDefaultHorizon, or as much of it as kMaxTableEntries allow
  const bool best_effort = !std::isfinite(horizon_s);
  const double end = best_effort ? kDefaultHorizon : horizon_s;
  const std::string both = "x = " + spec_.x + ", y = " + spec_.y;
  // the work budget, in evaluations of the program (refused steps count too)
  const double per_eval = static_cast<double>(code_.size() + 1);
  const double max_evals = kMaxTableWork / per_eval;
  double evals = 0.0;
  auto eval = [&](double t, double* d) {
    evals += 1.0;
    derivatives(t, d);
    for (int k = 0; k < 8; ++k) {
      if (std::isfinite(d[k])) continue;
      static const char* names[4] = {"value", "first derivative", "second derivative",
                                     "third derivative"};
      throw InvalidInput(field + (k < 4 ? ".x" : ".y"), k < 4 ? spec_.x : spec_.y,
                         std::string("its ") + names[k % 4] + " is not finite (" +
                             format_number(d[k]) + ") at t = " + format_number(t) + " s");
    }
    if (speed_of(d) < kMinSpeed)
      throw InvalidInput(field, both,
                         "the speed |dp/dt| is below 1e-9 m/s at t = " + format_number(t) +
                             " s, so the heading is undefined there; a stop belongs in a "
                             "piecewise reference, as a hold piece");
  };
  // the speed's local minimum between a and b (d|p'|^2/dt changes sign from - to +)
  auto check_minimum = [&](double a, double b) {
    double d[8];
    for (int i = 0; i < 60 && b - a > 1e-15 * std::max(1.0, b); ++i) {
      const double m = 0.5 * (a + b);
      evals += 1.0;
      derivatives(m, d);
      if (speed_slope(d) < 0.0)
        a = m;
      else
        b = m;
    }
    eval(0.5 * (a + b), d);
  };
  // the position must follow from the velocity over a step (Simpson's rule on p', exact to
  // O(h^5)); a pole or a jump between two samples breaks this however short the step is.
  // Returns 0 if it holds, else 1 (x) or 2 (y).
  auto inconsistent = [](const double* a, const double* m, const double* b, double h) {
    for (int c : {0, 4}) {
      const double chord = b[c] - a[c];
      const double simpson = h / 6.0 * (a[c + 1] + 4.0 * m[c + 1] + b[c + 1]);
      const double scale =
          h / 6.0 * (std::abs(a[c + 1]) + 4.0 * std::abs(m[c + 1]) + std::abs(b[c + 1]));
      if (!(std::abs(chord - simpson) <=
            0.1 * scale + 1e-9 * (1.0 + std::abs(a[c]) + std::abs(b[c]))))
        return c == 0 ? 1 : 2;
    }
    return 0;
  };
  double d0[8], dm[8], de[8];
  double t;
  double theta;
  if (table_t_.empty()) {
    eval(0.0, d0);
    t = 0.0;
    theta = std::atan2(sigma_ * d0[5], sigma_ * d0[1]);
    table_t_.assign(1, 0.0);
    table_theta_.assign(1, theta);
  } else {
    // extending: continue from the last entry
    t = table_t_.back();
    theta = table_theta_.back();
    eval(t, d0);
  }
  const std::size_t max_entries = static_cast<std::size_t>(
      std::min(static_cast<double>(kMaxTableEntries), max_evals / 2.0));
  auto over_budget = [&](double t_reached) {
    if (best_effort) return true;  // the table ends here; covering() may extend it later
    throw InvalidInput(duration_field, format_number(horizon_s),
                       "needs more than " + format_number(kMaxTableWork) +
                           " program operations for its heading table (the table reaches t = " +
                           format_number(t_reached) + " s with them, the heading turning fast); "
                           "at most 1e7 entries and 2e8 operations are supported");
  };
  // every step is at most kMaxStep: a horizon beyond max_entries of them is rejected at once
  if (!best_effort && (end - t) / kMaxStep > static_cast<double>(max_entries - table_t_.size()))
    throw InvalidInput(duration_field, format_number(horizon_s),
                       "needs more than " + format_number(double(max_entries)) +
                           " heading-table entries of " + std::to_string(code_.size()) +
                           " operations each (one per 0.25 s at least); at most 1e7 entries and "
                           "2e8 operations are supported");
  bool stop = false;
  while (t < end && !stop) {
    if (table_t_.size() >= max_entries) {
      if (best_effort) break;
      throw InvalidInput(duration_field, format_number(horizon_s),
                         "needs more than " + format_number(double(max_entries)) +
                             " heading-table entries of " + std::to_string(code_.size()) +
                             " operations each (the table reaches t = " + format_number(t) +
                             " s with them); at most 1e7 entries and 2e8 operations are "
                             "supported");
    }
    const double w = std::abs(turn_rate(d0));
    double h = std::min(kMaxStep, end - t);
    if (w > 0.0) h = std::min(h, kStepTurn / w);
    double theta_m = theta, theta_e = theta;
    for (;;) {
      if (evals + 2.0 > max_evals && over_budget(t)) {
        stop = true;
        break;
      }
      eval(t + 0.5 * h, dm);
      eval(h < end - t ? t + h : end, de);
      theta_m = detail::unwrap_near(std::atan2(sigma_ * dm[5], sigma_ * dm[1]), theta);
      theta_e = detail::unwrap_near(std::atan2(sigma_ * de[5], sigma_ * de[1]), theta_m);
      const int jump = inconsistent(d0, dm, de, h < end - t ? h : end - t);
      if (jump == 0 && std::abs(theta_m - theta) <= kMaxHalfTurn &&
          std::abs(theta_e - theta_m) <= kMaxHalfTurn &&
          std::abs(turn_rate(dm)) * h <= 2.0 * kMaxHalfTurn &&
          std::abs(turn_rate(de)) * h <= 2.0 * kMaxHalfTurn)
        break;
      h *= 0.5;
      if (h >= 1e-12 * std::max(1.0, t)) continue;
      if (jump != 0)
        throw InvalidInput(field + (jump == 1 ? ".x" : ".y"), jump == 1 ? spec_.x : spec_.y,
                           "has a pole or a jump near t = " + format_number(t) +
                               " s (the position does not follow from the velocity there); "
                               "it must be smooth and finite over the run");
      throw InvalidInput(
          field, both,
          "the heading turns faster than the table can follow near t = " + format_number(t) +
              " s (w_r = " + format_number(turn_rate(dm)) + " rad/s)");
    }
    if (stop) break;
    if (speed_slope(d0) < 0.0 && speed_slope(dm) >= 0.0) check_minimum(t, t + 0.5 * h);
    if (speed_slope(dm) < 0.0 && speed_slope(de) >= 0.0) check_minimum(t + 0.5 * h, t + h);
    t = h < end - t ? t + h : end;
    theta = theta_e;
    std::copy(de, de + 8, d0);
    table_t_.push_back(t);
    table_theta_.push_back(theta);
  }
  // bucket k: the last entry with t_i <= k kMaxStep
  const std::size_t nb = static_cast<std::size_t>(table_t_.back() / kMaxStep) + 1;
  bucket_.assign(nb, 0);
  std::size_t i = 0;
  for (std::size_t k = 0; k < nb; ++k) {
    while (i + 1 < table_t_.size() && table_t_[i + 1] <= static_cast<double>(k) * kMaxStep) ++i;
    bucket_[k] = static_cast<std::uint32_t>(i);
  }
}

std::shared_ptr<const ExpressionCurve> ExpressionCurve::covering(
    double horizon_s, const std::string& field, const std::string& duration_field) const {
  if (!(horizon_s > table_t_.back())) return nullptr;
  if (!std::isfinite(horizon_s))
    throw InvalidInput(duration_field, format_number(horizon_s), "must be finite");
  std::shared_ptr<ExpressionCurve> c(new ExpressionCurve(*this));
  c->build_table(horizon_s, field, duration_field);
  return c;
}

std::shared_ptr<const ExpressionCurve> ExpressionCurve::compile(const ExpressionSpec& spec,
                                                                double horizon_s,
                                                                const std::string& field) {
  if (!(horizon_s > 0.0))
    throw InvalidInput(field + ".duration_s", format_number(horizon_s), "must be > 0");
  std::shared_ptr<ExpressionCurve> c(new ExpressionCurve());
  c->spec_ = spec;
  c->sigma_ = spec.reverse ? -1.0 : 1.0;
  detail::compile_expression_program(spec, field, c->code_, c->out_);
  // GiNaC's reading must agree with muparser's (operator precedence, unary minus)
  for (double t : {0.1, 0.7, 1.9, 3.3, 6.1}) {
    double d[8];
    c->derivatives(t, d);
    for (int k = 0; k < 2; ++k) {
      const std::string& text = k == 0 ? spec.x : spec.y;
      const double mine = d[4 * k], theirs = detail::muparser_value(spec, text, t);
      if (std::isfinite(mine) && std::isfinite(theirs) &&
          std::abs(mine - theirs) > 1e-9 * (1.0 + std::abs(theirs)))
        throw InvalidInput(field + (k == 0 ? ".x" : ".y"), text,
                           "is read two ways (" + format_number(mine) + " or " +
                               format_number(theirs) + " at t = " + format_number(t) +
                               " s); add parentheses, e.g. 2^(-1) or (-t)^2");
    }
  }
  c->build_table(horizon_s, field, field + ".duration_s");
  return c;
}

}  // namespace nhtrack
