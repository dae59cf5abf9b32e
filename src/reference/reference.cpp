#include "nhtrack/reference/reference.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "nhtrack/core/dual.hpp"
#include "nhtrack/core/error.hpp"
#include "nhtrack/core/types.hpp"
#include "nhtrack/reference/expression.hpp"
#include "nhtrack/reference/samples.hpp"
#include "nhtrack/reference/maneuver.hpp"
#include "nhtrack/reference/waypoints.hpp"

namespace nhtrack {
namespace {

template <class... F>
struct Overload : F... {
  using F::operator()...;
};
template <class... F>
Overload(F...) -> Overload<F...>;

// case 3 in local time; T = Dual gives exact rates of v_r and w_r
template <class T>
void parallel_eval(const ParallelPrimitive& p, T tau, T& x, T& y, T& theta, T& v, T& w,
                   double& sin_theta, double& cos_theta) {
  using std::atan;
  using std::sqrt;
  const double a = p.a_m, b = p.b_m, c = p.c_rad_per_s;
  const T phi = c * tau + kPi / 4.0;
  T sp, cp;
  sincos_of(phi, sp, cp);
  const T s2 = 2.0 * sp * cp, c2 = cp * cp - sp * sp;  // double angle
  x = 2.0 * a * cp;
  y = b * s2;
  theta = kPi - atan(b * c2 / (a * sp));
  const T q = a * a * sp * sp + b * b * c2 * c2;
  const T rq = sqrt(q);
  v = 2.0 * c * rq;
  w = a * b * c * (cp * c2 + 2.0 * sp * s2) / q;
  // theta = pi - atan(u), u = b c2 / (a sp): cos = -1/sqrt(1 + u^2), sin = u/sqrt(1 + u^2)
  const double r = 1.0 / value_of(rq), asp = a * value_of(sp);
  cos_theta = -std::abs(asp) * r;
  sin_theta = (asp < 0.0 ? -b : b) * value_of(c2) * r;
}

void require(bool ok, const std::string& field, double value, const char* rule) {
  if (!ok) throw InvalidInput(field, format_number(value), rule);
}

}  // namespace

double ParallelPrimitive::duration_s() const { return kPi / (2.0 * c_rad_per_s); }

const char* primitive_name(const Primitive& p) {
  return std::visit(Overload{[](const LinePrimitive&) { return "line"; },
                             [](const ArcPrimitive&) { return "arc"; },
                             [](const TurnPrimitive&) { return "turn"; },
                             [](const HoldPrimitive&) { return "hold"; },
                             [](const ParallelPrimitive&) { return "parallel"; },
                             [](const ExpressionPrimitive&) { return "expression"; },
                             [](const SamplesPrimitive&) { return "samples"; },
                             [](const WaypointsPrimitive&) { return "waypoints"; },
                             [](const ManeuverPrimitive&) { return "maneuver"; }},
                    p);
}

double primitive_span_s(const Primitive& p) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  if (const auto* pp = std::get_if<ParallelPrimitive>(&p)) return pp->duration_s();
  if (const auto* sp = std::get_if<SamplesPrimitive>(&p))
    return sp->curve ? sp->curve->part_duration_s(sp->part) : kInf;
  if (const auto* wp = std::get_if<WaypointsPrimitive>(&p))
    return wp->path ? wp->path->duration_s() : kInf;
  if (const auto* mp = std::get_if<ManeuverPrimitive>(&p)) {
    if (!mp->plan) return kInf;
    const auto& seg = mp->plan->stretches()[mp->stretch].segments[mp->segment];
    return seg.t1_s - seg.t0_s - mp->tau0_s;
  }
  return kInf;
}

ReferenceSample sample_primitive(const Primitive& p, double tau) {
  return std::visit(
      Overload{
          [tau](const LinePrimitive& l) {
            double s, c;
            sincos_of(l.heading_rad, s, c);
            const double d = l.speed_m_per_s * tau;
            return ReferenceSample{l.x0_m + d * c, l.y0_m + d * s, l.heading_rad,
                                   l.speed_m_per_s, 0.0, 0.0, 0.0, true, s, c};
          },
          [tau](const ArcPrimitive& a) {
            const double w = (a.ccw ? 1.0 : -1.0) * a.speed_m_per_s / a.radius_m;
            const double th = a.theta0_rad + w * tau;
            const double sgn = a.ccw ? 1.0 : -1.0;
            double s, c;
            sincos_of(th, s, c);
            return ReferenceSample{a.center_x_m + sgn * a.radius_m * s,
                                   a.center_y_m - sgn * a.radius_m * c,
                                   th,
                                   a.speed_m_per_s,
                                   w,
                                   0.0,
                                   0.0,
                                   true,
                                   s,
                                   c};
          },
          [tau](const TurnPrimitive& t) {
            return ReferenceSample{t.x0_m, t.y0_m, t.theta0_rad + t.rate_rad_per_s * tau, 0.0,
                                   t.rate_rad_per_s, 0.0, 0.0};
          },
          [](const HoldPrimitive& h) {
            return ReferenceSample{h.x_m, h.y_m, h.theta_rad, 0.0, 0.0, 0.0, 0.0};
          },
          [tau](const ParallelPrimitive& pp) {
            Dual x, y, th, v, w;
            double s, c;
            parallel_eval(pp, Dual(tau, 1.0), x, y, th, v, w, s, c);
            return ReferenceSample{x.val, y.val, th.val, v.val, w.val, v.der, w.der, true, s, c};
          },
          [tau](const ExpressionPrimitive& e) {
            ReferenceSample r = e.curve->sample(tau);
            r.theta += e.theta_offset_rad;
            return r;
          },
          [tau](const SamplesPrimitive& s) {
            ReferenceSample r = s.curve->sample(s.part, tau);
            r.theta += s.theta_offset_rad;
            return r;
          },
          [tau](const WaypointsPrimitive& w) {
            ReferenceSample r = w.path->sample(tau);
            r.theta += w.theta_offset_rad;
            return r;
          },
          [tau](const ManeuverPrimitive& m) {
            return m.plan->sample(m.stretch, m.segment, tau + m.tau0_s);
          }},
      p);
}

void primitive_position(const Primitive& p, double tau, double& x_m, double& y_m) {
  // the expressions of sample_primitive and parallel_eval, in the same order
  if (const auto* l = std::get_if<LinePrimitive>(&p)) {
    double s, c;
    sincos_of(l->heading_rad, s, c);
    const double d = l->speed_m_per_s * tau;
    x_m = l->x0_m + d * c;
    y_m = l->y0_m + d * s;
  } else if (const auto* a = std::get_if<ArcPrimitive>(&p)) {
    const double w = (a->ccw ? 1.0 : -1.0) * a->speed_m_per_s / a->radius_m;
    const double th = a->theta0_rad + w * tau;
    const double sgn = a->ccw ? 1.0 : -1.0;
    double s, c;
    sincos_of(th, s, c);
    x_m = a->center_x_m + sgn * a->radius_m * s;
    y_m = a->center_y_m - sgn * a->radius_m * c;
  } else if (const auto* t = std::get_if<TurnPrimitive>(&p)) {
    x_m = t->x0_m;
    y_m = t->y0_m;
  } else if (const auto* h = std::get_if<HoldPrimitive>(&p)) {
    x_m = h->x_m;
    y_m = h->y_m;
  } else if (const auto* pp = std::get_if<ParallelPrimitive>(&p)) {
    const double phi = pp->c_rad_per_s * tau + kPi / 4.0;
    double sp, cp;
    sincos_of(phi, sp, cp);
    x_m = 2.0 * pp->a_m * cp;
    y_m = pp->b_m * (2.0 * sp * cp);
  } else {
    const ReferenceSample r = sample_primitive(p, tau);
    x_m = r.x;
    y_m = r.y;
  }
}

void validate_primitive(const Primitive& p, const std::string& prefix) {
  auto fin = [&](const char* name, double v) {
    require(std::isfinite(v), prefix + "." + name, v, "must be finite");
  };
  auto pos = [&](const char* name, double v) {
    require(std::isfinite(v) && v > 0.0, prefix + "." + name, v, "must be finite and > 0");
  };
  std::visit(Overload{[&](const LinePrimitive& l) {
                        fin("x0_m", l.x0_m);
                        fin("y0_m", l.y0_m);
                        fin("heading_rad", l.heading_rad);
                        fin("speed_m_per_s", l.speed_m_per_s);
                      },
                      [&](const ArcPrimitive& a) {
                        fin("center_x_m", a.center_x_m);
                        fin("center_y_m", a.center_y_m);
                        pos("radius_m", a.radius_m);
                        fin("speed_m_per_s", a.speed_m_per_s);
                        fin("theta0_rad", a.theta0_rad);
                      },
                      [&](const TurnPrimitive& t) {
                        fin("x0_m", t.x0_m);
                        fin("y0_m", t.y0_m);
                        fin("theta0_rad", t.theta0_rad);
                        fin("rate_rad_per_s", t.rate_rad_per_s);
                      },
                      [&](const HoldPrimitive& h) {
                        fin("x_m", h.x_m);
                        fin("y_m", h.y_m);
                        fin("theta_rad", h.theta_rad);
                      },
                      [&](const ParallelPrimitive& pp) {
                        pos("a_m", pp.a_m);
                        pos("b_m", pp.b_m);
                        pos("c_rad_per_s", pp.c_rad_per_s);
                      },
                      [&](const ExpressionPrimitive& e) {
                        if (!e.curve) throw InvalidInput(prefix, "expression", "is not compiled");
                      },
                      [&](const SamplesPrimitive& sp) {
                        if (!sp.curve || sp.part >= sp.curve->num_parts())
                          throw InvalidInput(prefix, "samples", "is not fitted (or no such part)");
                      },
                      [&](const WaypointsPrimitive& w) {
                        if (!w.path) throw InvalidInput(prefix, "waypoints", "is not built");
                      },
                      [&](const ManeuverPrimitive& m) {
                        if (!m.plan || m.stretch >= m.plan->stretches().size() ||
                            m.segment >= m.plan->stretches()[m.stretch].segments.size())
                          throw InvalidInput(prefix, "maneuver", "is not planned (or no such segment)");
                      }},
             p);
}

void chain_headings(std::vector<Piece>& pieces) {
  // the offset field of a user curve with its data, or null
  auto offset_of = [](Primitive& p) {
    return std::visit(
        Overload{[](ExpressionPrimitive& e) { return e.curve ? &e.theta_offset_rad : nullptr; },
                 [](SamplesPrimitive& s) { return s.curve ? &s.theta_offset_rad : nullptr; },
                 [](WaypointsPrimitive& w) { return w.path ? &w.theta_offset_rad : nullptr; },
                 [](auto&) -> double* { return nullptr; }},
        p);
  };
  for (std::size_t k = 1; k < pieces.size(); ++k) {
    double* offset = offset_of(pieces[k].shape);
    if (!offset) continue;
    const bool prev_curve = pieces[k - 1].shape.index() >= 5;
    if (prev_curve && !offset_of(pieces[k - 1].shape)) continue;  // validation reports it
    *offset = 0.0;
    const double end = sample_primitive(pieces[k - 1].shape, pieces[k - 1].duration_s).theta;
    const double start = sample_primitive(pieces[k].shape, 0.0).theta;
    *offset = 2.0 * kPi * std::round((end - start) / (2.0 * kPi));
  }
}

Reference::Reference(std::vector<Piece> pieces, const std::string& field)
    : pieces_(std::move(pieces)) {
  if (pieces_.empty()) throw InvalidInput(field + ".pieces", "[]", "must list at least one piece");
  chain_headings(pieces_);
  starts_.reserve(pieces_.size());
  double t = 0.0;
  for (std::size_t k = 0; k < pieces_.size(); ++k) {
    const std::string pf = field + ".pieces[" + std::to_string(k) + "]";
    validate_primitive(pieces_[k].shape, pf);
    starts_.push_back(t);
    if (const auto* pp = std::get_if<ParallelPrimitive>(&pieces_[k].shape)) {
      // the formula turns back on itself after pi/(2c): it is valid only on [0, pi/(2c)]
      const double d = pieces_[k].duration_s, dmax = pp->duration_s();
      if (k + 1 == pieces_.size() || !(d <= dmax * (1.0 + 1e-12)))
        throw InvalidInput(pf + ".duration_s",
                           k + 1 == pieces_.size() ? std::string("unbounded (last piece)")
                                                   : format_number(d),
                           "a parallel piece must end by pi/(2c) = " + format_number(dmax) +
                               " s; follow it with a hold piece");
    } else if (std::isfinite(primitive_span_s(pieces_[k].shape))) {
      // samples and waypoints end at their last sample / at rest
      const double d = pieces_[k].duration_s, dmax = primitive_span_s(pieces_[k].shape);
      if (k + 1 == pieces_.size() || !(d <= dmax * (1.0 + 1e-12)))
        throw InvalidInput(pf + ".duration_s",
                           k + 1 == pieces_.size() ? std::string("unbounded (last piece)")
                                                   : format_number(d),
                           std::string("a ") + primitive_name(pieces_[k].shape) +
                               " piece must end by its own end, " + format_number(dmax) +
                               " s; follow it with a hold piece");
    }
    if (k + 1 == pieces_.size()) {
      pieces_[k].duration_s = std::numeric_limits<double>::infinity();
      break;
    }
    const double d = pieces_[k].duration_s;
    require(std::isfinite(d) && d > 0.0, pf + ".duration_s", d,
            "must be finite and > 0 (only the last piece is unbounded)");
    // pose continuity at the junction
    const ReferenceSample end = sample_primitive(pieces_[k].shape, d);
    const ReferenceSample next = sample_primitive(pieces_[k + 1].shape, 0.0);
    const double jump = std::max({std::abs(end.x - next.x), std::abs(end.y - next.y),
                                  std::abs(end.theta - next.theta)});
    if (!(jump <= kContinuityTol * (1.0 + std::abs(end.x) + std::abs(end.y) +
                                    std::abs(end.theta)))) {
      throw InvalidInput(
          field + ".pieces[" + std::to_string(k + 1) + "]", primitive_name(pieces_[k + 1].shape),
          "pose must continue from the previous piece's end (" + format_number(end.x) + ", " +
              format_number(end.y) + ", " + format_number(end.theta) + "); it starts at (" +
              format_number(next.x) + ", " + format_number(next.y) + ", " +
              format_number(next.theta) + ")");
    }
    t += d;
  }
}

std::size_t Reference::piece_at(double t) const {
  // last start <= t
  auto it = std::upper_bound(starts_.begin() + 1, starts_.end(), t);
  return static_cast<std::size_t>(it - starts_.begin()) - 1;
}

void Reference::bad_piece(std::size_t piece) const {
  throw InvalidInput("piece", std::to_string(piece),
                     "must be < " + std::to_string(pieces_.size()) + " (the number of pieces)");
}

Reference Reference::covering(double t_end_s, const std::string& duration_field) const {
  Reference out = *this;
  for (std::size_t k = 0; k < out.pieces_.size(); ++k) {
    auto* e = std::get_if<ExpressionPrimitive>(&out.pieces_[k].shape);
    if (!e || !e->curve) continue;
    const double need = std::min(out.pieces_[k].duration_s, t_end_s - out.starts_[k]);
    if (!(need > 0.0)) continue;
    const std::string field =
        pieces_.size() == 1 ? "reference" : "reference.pieces[" + std::to_string(k) + "]";
    if (auto c = e->curve->covering(need, field, duration_field)) e->curve = std::move(c);
  }
  return out;
}

bool Reference::has_speed_profile() const {
  for (const Piece& p : pieces_)
    if (std::holds_alternative<WaypointsPrimitive>(p.shape) ||
        std::holds_alternative<ManeuverPrimitive>(p.shape))
      return true;
  return false;
}

double Reference::rest_time_s() const {
  if (std::holds_alternative<HoldPrimitive>(pieces_.back().shape)) return starts_.back();
  return std::numeric_limits<double>::infinity();
}

Reference Reference::paper_line() { return line({0.0, 0.0, kPi / 4.0, 10.0}); }

Reference Reference::line(const LinePrimitive& p) {
  validate_primitive(p, "reference");
  return Reference({Piece{p, std::numeric_limits<double>::infinity()}});
}

Reference Reference::circle(const ArcPrimitive& p) {
  validate_primitive(p, "reference");
  return Reference({Piece{p, std::numeric_limits<double>::infinity()}});
}

Reference Reference::garage() {
  return Reference({Piece{LinePrimitive{15.0, 4.0, kPi, 3.0}, 5.0},
                    Piece{TurnPrimitive{0.0, 4.0, kPi, kPi / 10.0}, 5.0},
                    Piece{LinePrimitive{0.0, 4.0, 1.5 * kPi, 1.0}, 4.0},
                    Piece{HoldPrimitive{0.0, 0.0, 1.5 * kPi}, 0.0}});
}

Reference Reference::parallel_parking(double a_m, double b_m, double c_rad_per_s) {
  ParallelPrimitive p{a_m, b_m, c_rad_per_s};
  validate_primitive(p, "reference");
  return Reference({Piece{p, p.duration_s()},
                    Piece{HoldPrimitive{-a_m * std::sqrt(2.0), -b_m, kPi}, 0.0}});
}

Reference Reference::expression(std::shared_ptr<const ExpressionCurve> curve) {
  return Reference({Piece{ExpressionPrimitive{std::move(curve)},
                          std::numeric_limits<double>::infinity()}});
}

std::vector<Piece> samples_pieces(const std::shared_ptr<const SampledCurve>& curve) {
  std::vector<Piece> out;
  for (std::size_t k = 0; k < curve->num_parts(); ++k)
    out.push_back(Piece{SamplesPrimitive{curve, k}, curve->part_duration_s(k)});
  return out;
}

Piece hold_after(const Piece& last) {
  const ReferenceSample e = sample_primitive(last.shape, last.duration_s);
  return Piece{HoldPrimitive{e.x, e.y, e.theta}, std::numeric_limits<double>::infinity()};
}

Reference Reference::samples(std::shared_ptr<const SampledCurve> curve) {
  std::vector<Piece> pieces = samples_pieces(curve);
  pieces.push_back(hold_after(pieces.back()));
  return Reference(std::move(pieces));
}

Reference Reference::waypoints(std::shared_ptr<const WaypointPath> path) {
  const double d = path->duration_s();
  // built in place (an initializer list then a push_back drew a false -Wstringop-overflow)
  std::vector<Piece> pieces;
  pieces.reserve(2);
  pieces.push_back(Piece{WaypointsPrimitive{std::move(path)}, d});
  Piece hold = hold_after(pieces.front());
  pieces.push_back(std::move(hold));
  return Reference(std::move(pieces));
}

Reference Reference::maneuver(std::shared_ptr<const ManeuverPlan> plan) {
  std::vector<Piece> pieces;
  const auto& sts = plan->stretches();
  for (std::size_t st = 0; st < sts.size(); ++st) {
    // each segment is a piece (w_r jumps between them), cut further where the speed profile's
    // fourth derivative jumps (SpeedProfile::kinks_s), so that no integrator step spans one
    const std::vector<double> kinks = sts[st].profile.kinks_s();
    for (std::size_t k = 0; k < sts[st].segments.size(); ++k) {
      const auto& seg = sts[st].segments[k];
      double from = seg.t0_s;
      for (double t : kinks)
        if (t > from + 1e-9 && t < seg.t1_s - 1e-9) {
          pieces.push_back(Piece{ManeuverPrimitive{plan, st, k, from - seg.t0_s}, t - from});
          from = t;
        }
      pieces.push_back(Piece{ManeuverPrimitive{plan, st, k, from - seg.t0_s}, seg.t1_s - from});
    }
  }
  const auto e = plan->end_pose();
  pieces.push_back(Piece{HoldPrimitive{e[0], e[1], e[2]}, std::numeric_limits<double>::infinity()});
  try {
    return Reference(std::move(pieces), "reference");
  } catch (const InvalidInput& err) {
    // the pieces are ours, not the user's: name the keys that shape them
    throw InvalidInput("reference", "maneuver " + plan->word(),
                       "the planned path does not join up where its pieces meet (" + err.rule() +
                           "); turning_radius_m, goal or the speed, acceleration and jerk "
                           "limits are outside what the planner resolves");
  }
}

Reference Reference::fixed_pose(const HoldPrimitive& p) {
  validate_primitive(p, "reference");
  return Reference({Piece{p, std::numeric_limits<double>::infinity()}});
}

}  // namespace nhtrack
