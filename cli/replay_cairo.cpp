#include "replay_cairo.hpp"

#include <cairo.h>
#include <fontconfig/fontconfig.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include "footprint.hpp"
#include "replay_html.hpp"

namespace nhtrack::cli {
// named, not anonymous: ReplayFrames::Impl below holds these types (an anonymous namespace would
// give its members internal linkage inside a class with external linkage)
namespace replay_cairo_detail {

constexpr double kW = 1280, kH = 720;  // design size
struct Rect {
  double x, y, w, h;
};
const Rect kView{10, 64, 790, 440}, kClose{810, 64, 460, 300}, kReadout{810, 370, 460, 136};
Rect panel_rect(int i) { return {10 + i * 317.5, 514, 309.5, 198}; }

struct Rgb {
  double r, g, b;
};
Rgb rgb(const char* hex) {
  unsigned v = 0;
  std::sscanf(hex + 1, "%x", &v);
  return {((v >> 16) & 255) / 255.0, ((v >> 8) & 255) / 255.0, (v & 255) / 255.0};
}
void colour(cairo_t* c, Rgb k, double a = 1.0) { cairo_set_source_rgba(c, k.r, k.g, k.b, a); }

std::string num(double v) {
  char b[32];
  const double a = std::abs(v);
  if (a != 0 && (a < 1e-3 || a >= 1e5)) std::snprintf(b, sizeof b, "%.2e", v);
  else std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}
// a grid label: as many decimals as the step needs (1-2-5 steps)
std::string grid_label(double v, double step) {
  if (std::abs(v) < step * 1e-6) return "0";
  char b[48];
  std::snprintf(b, sizeof b, "%.*f", std::clamp(static_cast<int>(-std::floor(std::log10(step) + 1e-9)), 0, 10), v);
  return b;
}
// The multiples k step of a grid or axis from the first at or above lo up to hi, at most 64 of
// them, each computed as k step (never accumulated): a trace that spans 1e-20 s (a step of
// 2e-21 against a tolerance of 1e-9) or a view whose offset dwarfs the step (x + step == x)
// made the old loops run for ever.
template <class F>
void for_each_tick(double lo, double hi, double step, F&& f) {
  if (!(step > 0.0) || !std::isfinite(lo) || !std::isfinite(hi) || !std::isfinite(step)) return;
  const double k0 = std::ceil(lo / step);
  for (int i = 0; i < 64; ++i) {
    const double v = (k0 + i) * step;
    if (v > hi + 1e-9 * step) break;
    f(v);
  }
}
double nice(double x) {
  const double e = std::pow(10.0, std::floor(std::log10(x))), f = x / e;
  return (f < 1.5 ? 1 : f < 3.5 ? 2 : f < 7.5 ? 5 : 10) * e;
}
void text(cairo_t* c, double x, double y, const std::string& s, double size, bool bold = false) {
  cairo_select_font_face(c, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL,
                         bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(c, size);
  cairo_move_to(c, x, y);
  cairo_show_text(c, s.c_str());
}
double text_width(cairo_t* c, const std::string& s, double size, bool bold = false) {
  cairo_select_font_face(c, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL,
                         bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(c, size);
  cairo_text_extents_t e;
  cairo_text_extents(c, s.c_str(), &e);
  return e.x_advance;
}

std::size_t idx(const std::vector<double>& a, double t) {  // largest i with a[i] <= t
  if (t <= a.front()) return 0;
  if (t >= a.back()) return a.size() - 1;
  return static_cast<std::size_t>(std::upper_bound(a.begin(), a.end(), t) - a.begin()) - 1;
}
double at(const std::vector<double>& tt, const std::vector<double>& v, double t, bool angle = false) {
  const std::size_t i = idx(tt, t);
  if (i + 1 >= tt.size() || t <= tt.front()) return v[i];
  const double f = (t - tt[i]) / (tt[i + 1] - tt[i]);
  double d = v[i + 1] - v[i];
  if (angle) d = std::atan2(std::sin(d), std::cos(d));
  return v[i] + f * d;
}

// world -> design pixels: X = ox + s x, Y = oy - s y
struct Map {
  double s, ox, oy;
  double X(double x) const { return ox + s * x; }
  double Y(double y) const { return oy - s * y; }
};

struct Body {
  const std::vector<double>*t, *x, *y, *th;
  const ReplayTrack* tr;  // null for the reference
  Rgb col;
  bool ghost;
  std::string label;
};

}  // namespace replay_cairo_detail
using namespace replay_cairo_detail;

struct ReplayFrames::Impl {
  ReplayRun run;
  int w, h;
  double scale, offx, offy;
  std::vector<Body> bodies;  // robot, [ideal]; then the reference separately
  Body ref;
  Body believed;  // the pose the controller read (sensing on): a purple ghost; t null if none
  Footprint fp;
  double radius;
  std::vector<double> pe_robot, pe_ideal;  // sqrt(x_e^2 + y_e^2)
  Map view;
  double t0, t1;
  cairo_surface_t* bg = nullptr;
  cairo_surface_t* frame = nullptr;
  cairo_surface_t* layer = nullptr;  // bg with the overview's trails so far
  double layer_t = 1e300;  // > any t: the first frame starts the layer from bg
  std::vector<std::size_t> layer_to;  // rows of each body on the layer
  std::vector<double> layer_dash;     // dash offset [px] where each body's trail ends
  struct Panel {
    Rect r;
    std::vector<std::pair<const std::vector<double>*, const Body*>> series;
    bool log;
    double lo, hi;
    double X(double t, double t0, double t1) const { return r.x + 44 + (r.w - 52) * (t - t0) / (t1 - t0); }
    double Y(double v) const {
      const double q = log ? std::log10(std::max(v, 1e-300)) : v;
      return r.y + 20 + (r.h - 42) * (hi - q) / (hi - lo);
    }
  };
  std::vector<Panel> panels;

  void begin(cairo_t* c) const {
    cairo_translate(c, offx, offy);
    cairo_scale(c, scale, scale);
  }
  void path(cairo_t* c, const Map& m, const Body& b, std::size_t i1, double t_end, bool partial) const {
    cairo_move_to(c, m.X((*b.x)[0]), m.Y((*b.y)[0]));
    for (std::size_t i = 1; i <= i1; ++i) cairo_line_to(c, m.X((*b.x)[i]), m.Y((*b.y)[i]));
    if (partial) cairo_line_to(c, m.X(at(*b.t, *b.x, t_end)), m.Y(at(*b.t, *b.y, t_end)));
  }
  // the polyline of rows 0..i1 (then to t_end when partial) with only the segments whose
  // bounding box meets `clip`: long paths cost Cairo time even when clipped away
  void culled_path(cairo_t* c, const Map& m, const Body& b, std::size_t i1, double t_end, bool partial,
                   const Rect& clip) const {
    const double mg = 4;
    auto pt = [&](std::size_t i) { return std::pair<double, double>{m.X((*b.x)[i]), m.Y((*b.y)[i])}; };
    auto meets = [&](std::pair<double, double> p, std::pair<double, double> q) {
      return std::max(p.first, q.first) >= clip.x - mg && std::min(p.first, q.first) <= clip.x + clip.w + mg &&
             std::max(p.second, q.second) >= clip.y - mg && std::min(p.second, q.second) <= clip.y + clip.h + mg;
    };
    bool pen = false;
    auto prev = pt(0);
    auto seg = [&](std::pair<double, double> q) {
      if (meets(prev, q)) {
        if (!pen) cairo_move_to(c, prev.first, prev.second);
        cairo_line_to(c, q.first, q.second);
        pen = true;
      } else {
        pen = false;
      }
      prev = q;
    };
    for (std::size_t i = 1; i <= i1; ++i) seg(pt(i));
    if (partial) seg({m.X(at(*b.t, *b.x, t_end)), m.Y(at(*b.t, *b.y, t_end))});
  }
  void poly(cairo_t* c, const Map& m, const Polygon& p, double x, double y, double th) const {
    const double cs = std::cos(th), sn = std::sin(th);
    for (std::size_t k = 0; k < p.size(); ++k) {
      const double X = m.X(x + cs * p[k][0] - sn * p[k][1]), Y = m.Y(y + sn * p[k][0] + cs * p[k][1]);
      if (k) cairo_line_to(c, X, Y);
      else cairo_move_to(c, X, Y);
    }
    cairo_close_path(c);
  }
  void robot(cairo_t* c, const Map& m, const Body& b, double t) const {
    const double x = at(*b.t, *b.x, t), y = at(*b.t, *b.y, t), th = at(*b.t, *b.th, t, true);
    cairo_save(c);
    cairo_set_line_width(c, 1.5);
    const double dash[] = {4, 3};
    if (b.ghost) cairo_set_dash(c, dash, 2, 0);
    poly(c, m, fp.chassis, x, y, th);
    if (!b.ghost) {
      colour(c, b.col, 0.45);
      cairo_fill_preserve(c);
    }
    colour(c, b.col);
    cairo_stroke(c);
    for (const Polygon* wheel : {&fp.wheel_left, &fp.wheel_right}) {
      poly(c, m, *wheel, x, y, th);
      if (b.ghost) cairo_stroke(c);
      else {
        cairo_set_source_rgb(c, 0.13, 0.13, 0.13);
        cairo_fill(c);
        colour(c, b.col);
      }
    }
    poly(c, m, fp.nose, x, y, th);
    colour(c, b.col);
    cairo_fill(c);
    if (radius * m.s < 6) {  // too small to see: ring it
      cairo_arc(c, m.X(x), m.Y(y), 7, 0, 2 * M_PI);
      cairo_stroke(c);
    }
    cairo_restore(c);
  }
  // the scenario's obstacles, filled brown (#8d6e63) with a dark edge, as replay.html draws them
  void obstacles(cairo_t* c, const Map& mp) const {
    for (const auto& o : run.obstacles) {
      for (std::size_t k = 0; k < o.size(); ++k)
        k ? cairo_line_to(c, mp.X(o[k][0]), mp.Y(o[k][1])) : cairo_move_to(c, mp.X(o[k][0]), mp.Y(o[k][1]));
      cairo_close_path(c);
      colour(c, rgb("#8d6e63"));
      cairo_fill_preserve(c);
      colour(c, rgb("#4e342e"));
      cairo_set_line_width(c, 1);
      cairo_stroke(c);
    }
  }
  void grid(cairo_t* c, const Map& m, const Rect& r) const {
    const double step = nice(r.w / m.s / 8);
    cairo_save(c);
    cairo_set_line_width(c, 1);
    for_each_tick((r.x - m.ox) / m.s, (r.x + r.w - m.ox) / m.s, step, [&](double x) {
      cairo_set_source_rgb(c, 0.93, 0.93, 0.93);
      cairo_move_to(c, m.X(x), r.y);
      cairo_line_to(c, m.X(x), r.y + r.h);
      cairo_stroke(c);
      cairo_set_source_rgb(c, 0.47, 0.47, 0.47);
      text(c, m.X(x) + 2, r.y + r.h - 4, grid_label(x, step), 10);
    });
    for_each_tick((m.oy - r.y - r.h) / m.s, (m.oy - r.y) / m.s, step, [&](double y) {
      cairo_set_source_rgb(c, 0.93, 0.93, 0.93);
      cairo_move_to(c, r.x, m.Y(y));
      cairo_line_to(c, r.x + r.w, m.Y(y));
      cairo_stroke(c);
      cairo_set_source_rgb(c, 0.47, 0.47, 0.47);
      text(c, r.x + 3, m.Y(y) - 2, grid_label(y, step), 10);
    });
    text(c, r.x + r.w - 140, r.y + 14, "x, y [m]; grid " + num(step) + " m", 10);
    cairo_restore(c);
  }
  void frame_rect(cairo_t* c, const Rect& r) const {
    cairo_set_source_rgb(c, 0.8, 0.8, 0.8);
    cairo_set_line_width(c, 1);
    cairo_rectangle(c, r.x, r.y, r.w, r.h);
    cairo_stroke(c);
  }
  void trails(cairo_t* c, const Map& m, double t, const Rect& clip) const {
    cairo_save(c);
    cairo_set_line_width(c, 2);
    for (const Body& b : bodies) {
      const double dash[] = {5, 3};
      cairo_set_dash(c, dash, b.ghost ? 2 : 0, 0);
      colour(c, b.col);
      const double te = std::min(t, b.t->back());
      culled_path(c, m, b, idx(*b.t, te), te, true, clip);
      cairo_stroke(c);
    }
    if (believed.t) {  // dotted, close-up only (the overview keeps the robots' trails)
      const double dot[] = {2, 3};
      cairo_set_dash(c, dot, 2, 0);
      colour(c, believed.col);
      const double te = std::min(t, believed.t->back());
      culled_path(c, m, believed, idx(*believed.t, te), te, true, clip);
      cairo_stroke(c);
    }
    cairo_restore(c);
  }
  // the overview's trails, drawn incrementally onto `layer` (a copy of the background) while
  // t grows; returns with the layer holding rows up to idx(t) of every body
  void grow_trails(double t) {
    if (t < layer_t) {  // went back: start again from the background
      cairo_t* c = cairo_create(layer);
      cairo_set_source_surface(c, bg, 0, 0);
      cairo_set_operator(c, CAIRO_OPERATOR_SOURCE);
      cairo_paint(c);
      cairo_destroy(c);
      std::fill(layer_to.begin(), layer_to.end(), 0);
      std::fill(layer_dash.begin(), layer_dash.end(), 0.0);
    }
    layer_t = t;
    cairo_t* c = cairo_create(layer);
    begin(c);
    cairo_rectangle(c, kView.x, kView.y, kView.w, kView.h);
    cairo_clip(c);
    cairo_set_line_width(c, 2);
    cairo_set_line_cap(c, CAIRO_LINE_CAP_ROUND);  // chunks join without notches
    for (std::size_t k = 0; k < bodies.size(); ++k) {
      const Body& b = bodies[k];
      const std::size_t i1 = idx(*b.t, std::min(t, b.t->back()));
      if (i1 <= layer_to[k]) continue;
      const double dash[] = {5, 3};
      cairo_set_dash(c, dash, b.ghost ? 2 : 0, layer_dash[k]);
      if (b.ghost) cairo_set_line_cap(c, CAIRO_LINE_CAP_BUTT);
      colour(c, b.col);
      cairo_move_to(c, view.X((*b.x)[layer_to[k]]), view.Y((*b.y)[layer_to[k]]));
      for (std::size_t i = layer_to[k] + 1; i <= i1; ++i) {
        cairo_line_to(c, view.X((*b.x)[i]), view.Y((*b.y)[i]));
        layer_dash[k] += view.s * std::hypot((*b.x)[i] - (*b.x)[i - 1], (*b.y)[i] - (*b.y)[i - 1]);
      }
      cairo_stroke(c);
      cairo_set_line_cap(c, CAIRO_LINE_CAP_ROUND);
      layer_to[k] = i1;
    }
    cairo_destroy(c);
    cairo_surface_flush(layer);
  }
  // the overview's trails from the layer's rows to t
  void trail_tips(cairo_t* c, double t) const {
    cairo_save(c);
    cairo_set_line_width(c, 2);
    cairo_set_line_cap(c, CAIRO_LINE_CAP_ROUND);
    for (std::size_t k = 0; k < bodies.size(); ++k) {
      const Body& b = bodies[k];
      const double te = std::min(t, b.t->back());
      if (b.ghost) continue;  // a dashed tip of a few pixels would only flicker
      colour(c, b.col);
      cairo_move_to(c, view.X((*b.x)[layer_to[k]]), view.Y((*b.y)[layer_to[k]]));
      cairo_line_to(c, view.X(at(*b.t, *b.x, te)), view.Y(at(*b.t, *b.y, te)));
      cairo_stroke(c);
    }
    cairo_restore(c);
  }
  void robots(cairo_t* c, const Map& m, double t) const {
    robot(c, m, ref, t);
    for (std::size_t k = bodies.size(); k-- > 0;) robot(c, m, bodies[k], std::min(t, bodies[k].t->back()));
    if (believed.t) robot(c, m, believed, std::min(t, believed.t->back()));  // on top: it is near the robot
  }
  void reference_path(cairo_t* c, const Map& m, double lw, const Rect& clip) const {
    cairo_save(c);
    const double dash[] = {6, 4};
    cairo_set_dash(c, dash, 2, 0);
    cairo_set_line_width(c, lw);
    cairo_set_source_rgb(c, 0.67, 0.67, 0.67);
    culled_path(c, m, ref, ref.t->size() - 1, 0, false, clip);
    cairo_stroke(c);
    cairo_restore(c);
  }
  void make_panel(cairo_t* c, int i, const std::string& title, std::vector<std::pair<const std::vector<double>*, const Body*>> s,
                  bool log, std::vector<double> lines, double clip) {
    Panel p{panel_rect(i), std::move(s), log, 1e300, -1e300};
    for (const auto& [v, b] : p.series)
      for (double x : *v) p.lo = std::min(p.lo, x), p.hi = std::max(p.hi, x);
    for (double l : lines) p.lo = std::min(p.lo, l), p.hi = std::max(p.hi, l);
    if (clip > 0) p.lo = std::max(p.lo, -clip), p.hi = std::min(p.hi, clip);
    if (log) p.lo = std::log10(std::max(p.lo, 1e-300)), p.hi = std::log10(std::max(p.hi, 1e-300));
    if (!(p.hi > p.lo)) p.lo -= 0.5, p.hi += 0.5;
    const double mg = log ? 0.15 : 0.06 * (p.hi - p.lo);
    p.lo -= mg;
    p.hi += mg;
    const Rect& r = p.r;
    const Rect plot{r.x + 44, r.y + 20, r.w - 52, r.h - 42};
    frame_rect(c, r);
    cairo_set_source_rgb(c, 0.13, 0.13, 0.13);
    text(c, r.x + 4, r.y + 13, title, 10.5);
    cairo_set_source_rgb(c, 0.6, 0.6, 0.6);
    cairo_rectangle(c, plot.x, plot.y, plot.w, plot.h);
    cairo_stroke(c);
    std::vector<std::pair<double, std::string>> ticks;
    if (log) {
      for (int e = static_cast<int>(std::ceil(p.lo)); e <= std::floor(p.hi); ++e)
        ticks.emplace_back(std::pow(10.0, e), "1e" + std::to_string(e));
    } else {
      const double st = nice((p.hi - p.lo) / 4);
      for_each_tick(p.lo, p.hi, st, [&](double q) {
        ticks.emplace_back(q, num(std::abs(q) < st * 1e-6 ? 0 : q));
      });
    }
    for (const auto& [v, lab] : ticks) {
      cairo_set_source_rgb(c, 0.93, 0.93, 0.93);
      cairo_move_to(c, plot.x + 1, p.Y(v));
      cairo_line_to(c, plot.x + plot.w - 1, p.Y(v));
      cairo_stroke(c);
      cairo_set_source_rgb(c, 0.4, 0.4, 0.4);
      text(c, r.x + 2, p.Y(v) + 4, lab, 10);
    }
    const double ts = nice((t1 - t0) / 5);
    for_each_tick(t0, t1, ts, [&](double t) { text(c, p.X(t, t0, t1) - 6, r.y + r.h - 8, num(t), 10); });
    text(c, r.x + 4, r.y + r.h - 8, "t [s]", 10);
    cairo_save(c);
    cairo_rectangle(c, plot.x, plot.y, plot.w, plot.h);
    cairo_clip(c);
    const double dot[] = {2, 3}, dash[] = {6, 3}, gdash[] = {4, 2};
    for (double l : lines) {
      cairo_set_source_rgb(c, 0.27, 0.27, 0.27);
      if (log) cairo_set_source_rgb(c, 0.16, 0.49, 0.16);
      cairo_set_dash(c, dot, 2, 0);
      cairo_move_to(c, plot.x, p.Y(l));
      cairo_line_to(c, plot.x + plot.w, p.Y(l));
      cairo_stroke(c);
    }
    cairo_set_line_width(c, 1.3);
    for (std::size_t k = 0; k < p.series.size(); ++k) {
      const auto& [v, b] = p.series[k];
      const bool second = k >= p.series.size() / 2 && (i == 2 || i == 3);  // tau_l, I_hat dashed
      if (b->ghost) cairo_set_dash(c, gdash, 2, 0);
      else if (second) cairo_set_dash(c, dash, 2, 0);
      else cairo_set_dash(c, dash, 0, 0);
      colour(c, b->col);
      const bool wrap = i == 1;
      for (std::size_t j = 0; j < v->size(); ++j) {
        const double X = p.X((*b->t)[j], t0, t1), Y = p.Y((*v)[j]);
        if (j && !(wrap && std::abs((*v)[j] - (*v)[j - 1]) > M_PI)) cairo_line_to(c, X, Y);
        else cairo_move_to(c, X, Y);
      }
      cairo_stroke(c);
    }
    cairo_restore(c);
    panels.push_back(std::move(p));
  }
};

ReplayFrames::ReplayFrames(const ReplayRun& run, int width_px, int height_px) : impl_(new Impl) {
  Impl& m = *impl_;
  m.run = run;
  m.w = width_px;
  m.h = height_px;
  m.scale = std::min(width_px / kW, height_px / kH);
  m.offx = (width_px - kW * m.scale) / 2;
  m.offy = (height_px - kH * m.scale) / 2;
  const ReplayTrack& tr = m.run.track;
  m.fp = footprint(m.run.wheel_radius_m, m.run.half_track_m);
  m.radius = footprint_radius(m.run.wheel_radius_m, m.run.half_track_m);
  const bool mj = m.run.ideal.size() > 0;
  m.bodies.push_back({&tr.t_s, &tr.x_m, &tr.y_m, &tr.theta_rad, &tr, rgb(replay_colour(0)), false,
                      mj ? "MuJoCo robot" : "robot"});
  if (mj) {
    const ReplayTrack& id = m.run.ideal;
    m.bodies.push_back({&id.t_s, &id.x_m, &id.y_m, &id.theta_rad, &id, rgb("#d62728"), true, "ideal model"});
  }
  m.ref = {&tr.t_s, &tr.x_r_m, &tr.y_r_m, &tr.theta_r_rad, nullptr, rgb("#888888"), true, "reference"};
  m.believed = {nullptr, nullptr, nullptr, nullptr, nullptr, rgb("#7e57c2"), true, "believed"};
  if (tr.has_believed())
    m.believed = {&tr.t_s, &tr.x_believed_m, &tr.y_believed_m, &tr.theta_believed_rad, nullptr, rgb("#7e57c2"), true, "believed"};
  for (const Body& b : m.bodies) {
    auto& pe = b.tr == &tr ? m.pe_robot : m.pe_ideal;
    for (std::size_t i = 0; i < b.tr->size(); ++i)
      pe.push_back(std::max(std::hypot(b.tr->x_e_m[i], b.tr->y_e_m[i]), 1e-9));
  }
  m.t0 = tr.t_s.front();
  m.t1 = tr.t_s.back();
  if (mj) m.t1 = std::max(m.t1, m.run.ideal.t_s.back());
  if (!(m.t1 > m.t0)) m.t1 = m.t0 + 1e-9;
  // the overview's map: every path and the reference in view
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  for (const Body* b : {&m.bodies.front(), &m.bodies.back(), &m.ref})
    for (std::size_t i = 0; i < b->x->size(); ++i)
      x0 = std::min(x0, (*b->x)[i]), x1 = std::max(x1, (*b->x)[i]), y0 = std::min(y0, (*b->y)[i]),
      y1 = std::max(y1, (*b->y)[i]);
  for (const auto& o : m.run.obstacles)
    for (const auto& q : o) x0 = std::min(x0, q[0]), x1 = std::max(x1, q[0]), y0 = std::min(y0, q[1]), y1 = std::max(y1, q[1]);
  const double pad = std::max(1.5 * m.radius, 0.04 * std::max(x1 - x0, y1 - y0));
  x0 -= pad, x1 += pad, y0 -= pad, y1 += pad;
  const double s = std::min((kView.w - 56) / (x1 - x0), (kView.h - 56) / (y1 - y0));
  m.view = {s, kView.x + kView.w / 2 - s * (x0 + x1) / 2, kView.y + kView.h / 2 + s * (y0 + y1) / 2};

  m.bg = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, width_px, height_px);
  m.frame = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, width_px, height_px);
  if (cairo_surface_status(m.bg) != CAIRO_STATUS_SUCCESS || cairo_surface_status(m.frame) != CAIRO_STATUS_SUCCESS)
    throw std::runtime_error("Cairo could not allocate a " + std::to_string(width_px) + "x" +
                             std::to_string(height_px) + " frame");
  cairo_t* c = cairo_create(m.bg);
  cairo_set_source_rgb(c, 1, 1, 1);
  cairo_paint(c);
  m.begin(c);
  cairo_set_source_rgb(c, 0.13, 0.13, 0.13);
  text(c, 10, 24, m.run.scenario + (mj ? " on MuJoCo, with the ideal model as a ghost" : ""), 18, true);
  const Rgb oc = m.run.outcome == "converged" ? rgb("#2a7d2a") : m.run.outcome == "diverged" ? rgb("#c62828") : rgb("#b86b00");
  colour(c, oc);
  text(c, 10, 46, m.run.outcome_line, 13, true);
  m.frame_rect(c, kView);
  cairo_save(c);
  cairo_rectangle(c, kView.x, kView.y, kView.w, kView.h);
  cairo_clip(c);
  m.grid(c, m.view, kView);
  m.obstacles(c, m.view);
  m.reference_path(c, m.view, 2, kView);
  for (const Body& b : m.bodies) {
    colour(c, b.col, 0.2);
    cairo_set_line_width(c, 2);
    m.path(c, m.view, b, b.x->size() - 1, 0, false);
    cairo_stroke(c);
  }
  cairo_restore(c);
  m.frame_rect(c, kClose);
  m.frame_rect(c, kReadout);
  if (m.believed.t) {  // the ghost's legend entry, in the overview's free corner
    colour(c, m.believed.col);
    text(c, kView.x + 8, kView.y + 16, "believed (ghost): the pose the controller read", 11, true);
  }
  // the panels
  using S = std::vector<std::pair<const std::vector<double>*, const Body*>>;
  const Body* rb = &m.bodies[0];
  const Body* ib = mj ? &m.bodies[1] : nullptr;
  auto both = [&](const std::vector<double>& a, const std::vector<double>* b) {
    S out{{&a, rb}};
    if (ib) out.push_back({b, ib});
    return out;
  };
  m.make_panel(c, 0, "position error √(x_e²+y_e²) [m], log; dotted: goal", both(m.pe_robot, &m.pe_ideal), true,
               {m.run.position_tolerance_m}, 0);
  m.make_panel(c, 1, "heading error θ_e [rad]", both(tr.theta_e_rad, &m.run.ideal.theta_e_rad), false, {}, 0);
  std::vector<double> ta;
  for (const Body& b : m.bodies)
    for (const auto* v : {&b.tr->tau_right_n_m, &b.tr->tau_left_n_m})
      for (double x : *v) ta.push_back(std::abs(x));
  std::sort(ta.begin(), ta.end());
  const double p99 = ta[static_cast<std::size_t>(0.99 * static_cast<double>(ta.size() - 1))], peak = ta.back();
  const double clip = p99 > 0 && peak > 3 * p99 ? 1.2 * p99 : 0;
  S tq = both(tr.tau_right_n_m, &m.run.ideal.tau_right_n_m), tl = both(tr.tau_left_n_m, &m.run.ideal.tau_left_n_m);
  tq.insert(tq.end(), tl.begin(), tl.end());
  // the run's peak (summary.json, every integration step) can lie between two trace samples
  const bool hidden_peak = m.run.peak_abs_wheel_torque_n_m > peak * (1 + 1e-3);
  m.make_panel(c, 2,
               std::string("τ_r solid, τ_l dashed [N m]") + (clip > 0 ? "; axis shows ±" + num(clip) + " only, largest " + num(peak) + " off the axis" : "") +
                   (hidden_peak ? "; run peak " + num(m.run.peak_abs_wheel_torque_n_m) + " between samples" : ""),
               tq, false, {}, clip);
  S es = both(tr.m_hat_kg, &m.run.ideal.m_hat_kg), ei = both(tr.i_hat_kg_m2, &m.run.ideal.i_hat_kg_m2);
  es.insert(es.end(), ei.begin(), ei.end());
  m.make_panel(c, 3, "M̂ [kg] solid, Î [kg m²] dashed; dotted: plant", es, false,
               {m.run.true_mass_kg, m.run.true_inertia_kg_m2}, 0);
  cairo_destroy(c);
  cairo_surface_flush(m.bg);
  m.layer = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, width_px, height_px);
  if (cairo_surface_status(m.layer) != CAIRO_STATUS_SUCCESS) throw std::runtime_error("Cairo could not allocate a frame");
  m.layer_to.assign(m.bodies.size(), 0);
  m.layer_dash.assign(m.bodies.size(), 0.0);
}

CairoCachesRelease::~CairoCachesRelease() {
  cairo_debug_reset_static_data();
  FcFini();  // the patterns fontconfig keeps for Cairo's font options
}

ReplayFrames::~ReplayFrames() {
  if (impl_->bg) cairo_surface_destroy(impl_->bg);
  if (impl_->frame) cairo_surface_destroy(impl_->frame);
  if (impl_->layer) cairo_surface_destroy(impl_->layer);
}

double ReplayFrames::t_begin_s() const { return impl_->t0; }
double ReplayFrames::t_end_s() const { return impl_->t1; }

const unsigned char* ReplayFrames::draw(double t, const std::string& caption) {
  Impl& m = *impl_;
  t = std::clamp(t, m.t0, m.t1);
  m.grow_trails(t);
  cairo_t* c = cairo_create(m.frame);
  cairo_set_source_surface(c, m.layer, 0, 0);
  cairo_set_operator(c, CAIRO_OPERATOR_SOURCE);
  cairo_paint(c);
  cairo_set_operator(c, CAIRO_OPERATOR_OVER);
  m.begin(c);
  // clock
  char clock[96];
  std::snprintf(clock, sizeof clock, "t = %.2f s of %s s", t, num(m.t1).c_str());
  cairo_set_source_rgb(c, 0.13, 0.13, 0.13);
  text(c, kW - 12 - text_width(c, clock, 16, true), 24, clock, 16, true);
  cairo_set_source_rgb(c, 0.4, 0.4, 0.4);
  text(c, kW - 12 - text_width(c, caption, 12), 46, caption, 12);
  // overview
  cairo_save(c);
  cairo_rectangle(c, kView.x, kView.y, kView.w, kView.h);
  cairo_clip(c);
  m.trail_tips(c, t);
  m.robots(c, m.view, t);
  cairo_restore(c);
  // close-up, following the robot
  const Body& rb = m.bodies[0];
  const double px = at(*rb.t, *rb.x, std::min(t, rb.t->back())), py = at(*rb.t, *rb.y, std::min(t, rb.t->back()));
  // 14 footprint radii across, at most a third of the overview's width (as replay.html)
  const double span = std::max(4 * m.radius, std::min(14 * m.radius, kView.w / m.view.s / 3));
  const double s = kClose.w / span;
  const Map cm{s, kClose.x + kClose.w / 2 - s * px, kClose.y + kClose.h / 2 + s * py};
  cairo_save(c);
  cairo_rectangle(c, kClose.x + 0.5, kClose.y + 0.5, kClose.w - 1, kClose.h - 1);
  cairo_clip(c);
  m.grid(c, cm, kClose);
  m.obstacles(c, cm);
  m.reference_path(c, cm, 1.5, kClose);
  m.trails(c, cm, t, kClose);
  m.robots(c, cm, t);
  const double qx = at(*m.ref.t, *m.ref.x, t), qy = at(*m.ref.t, *m.ref.y, t);
  const double sx = cm.X(qx), sy = cm.Y(qy), cx = kClose.x + kClose.w / 2, cy = kClose.y + kClose.h / 2;
  if (sx < kClose.x || sx > kClose.x + kClose.w || sy < kClose.y || sy > kClose.y + kClose.h) {
    const double a = std::atan2(sy - cy, sx - cx);
    const double ex = cx + std::cos(a) * (kClose.w / 2 - 40), ey = cy + std::sin(a) * (kClose.h / 2 - 30);
    cairo_set_source_rgb(c, 0.47, 0.47, 0.47);
    cairo_set_line_width(c, 1.5);
    cairo_move_to(c, cx, cy);
    cairo_line_to(c, ex, ey);
    cairo_stroke(c);
    text(c, std::min(ex, kClose.x + kClose.w - 120), std::max(ey, kClose.y + 14),
         "reference " + num(std::hypot(qx - px, qy - py)) + " m", 11);
  }
  cairo_restore(c);
  cairo_set_source_rgb(c, 0.33, 0.33, 0.33);
  text(c, kClose.x + 44, kClose.y + 14, "close-up, " + num(span) + " m across", 10);
  // readout: one column per robot
  const char* rows[] = {"x_e [m]", "y_e [m]", "θ_e [rad]", "|e| [m]", "τ_r [N m]", "τ_l [N m]", "M̂ [kg]", "Î [kg m²]"};
  cairo_set_source_rgb(c, 0.13, 0.13, 0.13);
  for (std::size_t k = 0; k < m.bodies.size(); ++k) {
    const Body& b = m.bodies[k];
    const ReplayTrack& r = *b.tr;
    const double tt = std::min(t, b.t->back());
    const double v[] = {at(r.t_s, r.x_e_m, tt), at(r.t_s, r.y_e_m, tt), at(r.t_s, r.theta_e_rad, tt, true),
                        at(r.t_s, k ? m.pe_ideal : m.pe_robot, tt), at(r.t_s, r.tau_right_n_m, tt),
                        at(r.t_s, r.tau_left_n_m, tt), at(r.t_s, r.m_hat_kg, tt), at(r.t_s, r.i_hat_kg_m2, tt)};
    const double x = kReadout.x + 100 + 180 * static_cast<double>(k);
    colour(c, b.col);
    text(c, x, kReadout.y + 16, b.label + (b.ghost ? " (ghost)" : ""), 11, true);
    cairo_set_source_rgb(c, 0.13, 0.13, 0.13);
    for (int j = 0; j < 8; ++j) {
      if (k == 0) text(c, kReadout.x + 8, kReadout.y + 31 + 14 * j, rows[j], 11);
      text(c, x, kReadout.y + 31 + 14 * j, num(v[j]), 11);
    }
  }
  // panel cursors
  for (std::size_t i = 0; i < m.panels.size(); ++i) {
    const auto& p = m.panels[i];
    const double x = p.X(t, m.t0, m.t1);
    cairo_set_source_rgb(c, 0, 0, 0);
    cairo_set_line_width(c, 1);
    cairo_move_to(c, x, p.r.y + 20);
    cairo_line_to(c, x, p.r.y + p.r.h - 22);
    cairo_stroke(c);
    for (const auto& [v, b] : p.series) {
      const double y = p.Y(at(*b->t, *v, std::min(t, b->t->back())));
      if (y < p.r.y + 20 || y > p.r.y + p.r.h - 22) continue;
      colour(c, b->col);
      cairo_arc(c, x, y, 3, 0, 2 * M_PI);
      cairo_fill(c);
    }
  }
  cairo_destroy(c);
  cairo_surface_flush(m.frame);
  return cairo_image_surface_get_data(m.frame);
}

}  // namespace nhtrack::cli
