// The CSS and JavaScript of replay.html and compare.html (replay_html.hpp). The page's data
// are in <script type="application/json" id="replay-data">: {meta: {kind, title, note, runs:
// [{label, colour, scenario, outcome, outcome_line, warnings, plant, tol [m], M [kg], I [kg m^2],
// radius [m], R [m], footprint: {chassis, wheels: [left, right], nose} (robot frame [m],
// footprint.hpp)}]}, tracks: [{robot: COLUMNS, ideal: COLUMNS or null}]} with COLUMNS the
// arrays t [s], x, y [m], th [rad], (first track only) xr, yr [m], thr [rad], xe, ye [m],
// the [rad], tr, tl [N m], M [kg], I [kg m^2], and, when the trace has the believed pose
// (sensing on), xb, yb [m], thb [rad]: drawn as the "believed" ghost (body data-believed = how
// many).
// Screen mapping of a view: X = ox + s x, Y = oy - s y (s in px/m, y up).
#include "replay_html.hpp"

namespace nhtrack::cli {

const char* const kReplayCss = R"CSS(
body { font: 14px/1.35 "DejaVu Sans", sans-serif; margin: 12px 16px; color: #222; background: #fff; width: 1250px; }
h1 { font-size: 20px; margin: 0 0 4px 0; }
#outcomes p { margin: 2px 0; }
#outcomes .converged b { color: #2a7d2a; } #outcomes .not_converged b { color: #b86b00; }
#outcomes .diverged b { color: #c62828; }
#note { color: #555; font-size: 12px; margin: 4px 0; }
#error { color: #fff; background: #c62828; padding: 4px 8px; }
#controls { display: flex; gap: 12px; align-items: center; margin: 6px 0; }
#controls button { width: 80px; font-size: 14px; }
#time { width: 640px; }
#clock { font-variant-numeric: tabular-nums; min-width: 160px; }
#main { display: flex; flex-wrap: wrap; gap: 12px; }
figure { margin: 0; }
figcaption { font-size: 12px; color: #555; }
canvas { border: 1px solid #ccc; background: #fff; display: block; }
#side { display: flex; flex-direction: column; gap: 6px; }
#legend span.sw { display: inline-block; width: 22px; height: 0; border-top: 3px solid; vertical-align: middle; margin: 0 4px 0 10px; }
#legend span.sw.ghost { border-top-style: dashed; }
#readout { margin-top: 4px; border-collapse: collapse; font-size: 12px; font-variant-numeric: tabular-nums; }
#readout td, #readout th { border: 1px solid #ddd; padding: 1px 4px; text-align: right; }
#readout th:first-child, #readout td:first-child { text-align: left; }
#panels { display: flex; flex-wrap: wrap; gap: 8px; margin-top: 8px; }
#warnings { font-size: 12px; color: #8a5a00; }
)CSS";

const char* const kReplayJs = R"JS('use strict';
(function () {
const body = document.body;
function fail(msg) {
  const e = document.getElementById('error');
  e.hidden = false; e.textContent = msg; body.dataset.error = msg;
}
window.addEventListener('error', function (ev) { fail('error: ' + ev.message); });
const D = JSON.parse(document.getElementById('replay-data').textContent);
const meta = D.meta, runs = meta.runs;
const $ = function (id) { return document.getElementById(id); };
const bodies = [];
D.tracks.forEach(function (tk, i) {
  const r = runs[i];
  const lab = meta.kind === 'run' ? (r.plant === 'mujoco' ? 'MuJoCo robot' : 'robot') : r.label;
  bodies.push({run: r, tr: tk.robot, label: lab, colour: r.colour, ghost: false});
  if (tk.ideal) bodies.push({run: r, tr: tk.ideal, label: 'ideal model', colour: '#d62728', ghost: true});
});
// the pose each run's controller believed (sensing on): a purple dashed ghost, not in the panels
const believed = [];
D.tracks.forEach(function (tk, i) {
  const r = tk.robot;
  if (r.xb) believed.push({run: runs[i], tr: {t: r.t, x: r.xb, y: r.yb, th: r.thb}, colour: '#7e57c2', ghost: true,
    label: meta.kind === 'run' ? 'believed' : 'believed by ' + runs[i].label});
});
body.dataset.believed = String(believed.length);
const ref = D.tracks[0].robot;
const refBody = {run: runs[0], tr: {t: ref.t, x: ref.xr, y: ref.yr, th: ref.thr}, colour: '#888888',
  label: meta.kind === 'run' ? 'reference' : 'reference of ' + runs[0].label};
bodies.forEach(function (b) {
  const n = b.tr.t.length, pe = new Array(n);
  for (let i = 0; i < n; ++i) pe[i] = Math.max(Math.hypot(b.tr.xe[i], b.tr.ye[i]), 1e-9);
  b.tr.pe = pe;
});
let t0 = Infinity, t1 = -Infinity;
bodies.forEach(function (b) { t0 = Math.min(t0, b.tr.t[0]); t1 = Math.max(t1, b.tr.t[b.tr.t.length - 1]); });
if (!(t1 > t0)) t1 = t0 + 1e-9;

// largest i with a[i] <= t, clamped to the array
function idx(a, t) {
  let lo = 0, hi = a.length - 1;
  if (t <= a[0]) return 0;
  if (t >= a[hi]) return hi;
  while (hi - lo > 1) { const m = (lo + hi) >> 1; if (a[m] <= t) lo = m; else hi = m; }
  return lo;
}
// linear interpolation in t; angles along the shorter way
function at(tr, key, t, angle) {
  const a = tr.t, v = tr[key], i = idx(a, t);
  if (i >= a.length - 1 || t <= a[0]) return v[i];
  const f = (t - a[i]) / (a[i + 1] - a[i]);
  let d = v[i + 1] - v[i];
  if (angle) d = Math.atan2(Math.sin(d), Math.cos(d));
  return v[i] + f * d;
}
function pose(b, t) { return [at(b.tr, 'x', t), at(b.tr, 'y', t), at(b.tr, 'th', t, true)]; }
// the multiples k*step from lo to hi, at most 64, each as k*step (a loop that adds the step
// never ends when lo + step == lo, or on a trace spanning 1e-20 s against a 1e-9 tolerance)
function ticks(lo, hi, step) {
  const out = [];
  if (!(step > 0) || !isFinite(lo) || !isFinite(hi) || !isFinite(step)) return out;
  const k0 = Math.ceil(lo / step);
  for (let i = 0; i < 64; ++i) { const v = (k0 + i) * step; if (v > hi + 1e-9 * step) break; out.push(v); }
  return out;
}
function nice(x) {
  const e = Math.pow(10, Math.floor(Math.log10(x))), f = x / e;
  return (f < 1.5 ? 1 : f < 3.5 ? 2 : f < 7.5 ? 5 : 10) * e;
}
function fmtv(v) {
  if (!isFinite(v)) return String(v);
  const a = Math.abs(v);
  return (a !== 0 && (a < 1e-3 || a >= 1e5)) ? v.toExponential(2) : v.toPrecision(4).replace(/\.?0+$/, '');
}
// a grid label: as many decimals as the step needs (1-2-5 steps)
function gridLabel(v, step) {
  if (Math.abs(v) < step * 1e-6) return '0';
  return v.toFixed(Math.min(10, Math.max(0, -Math.floor(Math.log10(step) + 1e-9))));
}
function canvas(id) {
  const c = $(id), w = c.width, h = c.height, r = window.devicePixelRatio || 1;
  c.style.width = w + 'px'; c.style.height = h + 'px';
  c.width = Math.round(w * r); c.height = Math.round(h * r);
  const ctx = c.getContext('2d'); ctx.setTransform(r, 0, 0, r, 0, 0);
  const off = document.createElement('canvas'); off.width = c.width; off.height = c.height;
  const octx = off.getContext('2d'); octx.setTransform(r, 0, 0, r, 0, 0);
  return {c: c, ctx: ctx, off: off, octx: octx, w: w, h: h};
}
function blit(v) { v.ctx.clearRect(0, 0, v.w, v.h); v.ctx.drawImage(v.off, 0, 0, v.w, v.h); }

// --- the (x, y) views -------------------------------------------------------------------
const view = canvas('view'), close = canvas('closeup');
let bx = {x0: Infinity, x1: -Infinity, y0: Infinity, y1: -Infinity}, rmax = 0;
function grow(x, y) { bx.x0 = Math.min(bx.x0, x); bx.x1 = Math.max(bx.x1, x); bx.y0 = Math.min(bx.y0, y); bx.y1 = Math.max(bx.y1, y); }
bodies.concat([refBody]).forEach(function (b) {
  for (let i = 0; i < b.tr.x.length; ++i) grow(b.tr.x[i], b.tr.y[i]);
  rmax = Math.max(rmax, b.run.radius);
});
// the scenarios' obstacles (world-frame polygons), drawn filled in both views
const obstacles = [];
runs.forEach(function (r) { (r.obstacles || []).forEach(function (o) { obstacles.push(o); }); });
obstacles.forEach(function (o) { o.forEach(function (q) { grow(q[0], q[1]); }); });
const pad = Math.max(1.5 * rmax, 0.04 * Math.max(bx.x1 - bx.x0, bx.y1 - bx.y0));
bx = {x0: bx.x0 - pad, x1: bx.x1 + pad, y0: bx.y0 - pad, y1: bx.y1 + pad};
function fit(v, b, m) {
  const s = Math.min((v.w - 2 * m) / (b.x1 - b.x0), (v.h - 2 * m) / (b.y1 - b.y0));
  return {s: s, ox: v.w / 2 - s * (b.x0 + b.x1) / 2, oy: v.h / 2 + s * (b.y0 + b.y1) / 2};
}
const TV = fit(view, bx, 28);
function X(T, x) { return T.ox + T.s * x; }
function Y(T, y) { return T.oy - T.s * y; }
function grid(ctx, T, w, h) {
  const step = nice(w / T.s / 8);
  ctx.save(); ctx.strokeStyle = '#eee'; ctx.fillStyle = '#777'; ctx.lineWidth = 1; ctx.font = '11px DejaVu Sans, sans-serif';
  ticks(-T.ox / T.s, (w - T.ox) / T.s, step).forEach(function (x) {
    ctx.beginPath(); ctx.moveTo(X(T, x), 0); ctx.lineTo(X(T, x), h); ctx.stroke();
    ctx.fillText(gridLabel(x, step), X(T, x) + 2, h - 4);
  });
  ticks((T.oy - h) / T.s, T.oy / T.s, step).forEach(function (y) {
    ctx.beginPath(); ctx.moveTo(0, Y(T, y)); ctx.lineTo(w, Y(T, y)); ctx.stroke();
    ctx.fillText(gridLabel(y, step), 3, Y(T, y) - 2);
  });
  ctx.fillText('x, y [m]; grid ' + fmtv(step) + ' m', w - 150, 14);
  ctx.restore();
}
function path(ctx, T, tr, i1, tEnd) {
  ctx.beginPath(); ctx.moveTo(X(T, tr.x[0]), Y(T, tr.y[0]));
  for (let i = 1; i <= i1; ++i) ctx.lineTo(X(T, tr.x[i]), Y(T, tr.y[i]));
  if (tEnd !== undefined) ctx.lineTo(X(T, at(tr, 'x', tEnd)), Y(T, at(tr, 'y', tEnd)));
  ctx.stroke();
}
function poly(ctx, T, pts, p) {
  const c = Math.cos(p[2]), s = Math.sin(p[2]);
  ctx.beginPath();
  pts.forEach(function (q, k) {
    const x = X(T, p[0] + c * q[0] - s * q[1]), y = Y(T, p[1] + s * q[0] + c * q[1]);
    if (k) ctx.lineTo(x, y); else ctx.moveTo(x, y);
  });
  ctx.closePath();
}
// solid robot: filled chassis, black wheels; ghost: dashed outline
function robot(ctx, T, b, p, ghost) {
  const fp = b.run.footprint;
  ctx.save(); ctx.lineWidth = 1.5; ctx.strokeStyle = b.colour;
  if (ghost) ctx.setLineDash([4, 3]);
  poly(ctx, T, fp.chassis, p);
  if (!ghost) { ctx.globalAlpha = 0.45; ctx.fillStyle = b.colour; ctx.fill(); ctx.globalAlpha = 1; }
  ctx.stroke();
  fp.wheels.forEach(function (w) {
    poly(ctx, T, w, p);
    if (!ghost) { ctx.fillStyle = '#222'; ctx.fill(); } else ctx.stroke();
  });
  poly(ctx, T, fp.nose, p); ctx.fillStyle = b.colour; ctx.fill();
  if (b.run.radius * T.s < 6) {  // too small to see at this scale: ring it
    ctx.setLineDash(ghost ? [3, 2] : []); ctx.beginPath();
    ctx.arc(X(T, p[0]), Y(T, p[1]), 7, 0, 2 * Math.PI); ctx.stroke();
  }
  ctx.restore();
}
function drawObstacles(ctx, T) {
  ctx.save(); ctx.fillStyle = '#8d6e63'; ctx.strokeStyle = '#4e342e'; ctx.lineWidth = 1;
  obstacles.forEach(function (o) {
    ctx.beginPath();
    o.forEach(function (q, k) { if (k) ctx.lineTo(X(T, q[0]), Y(T, q[1])); else ctx.moveTo(X(T, q[0]), Y(T, q[1])); });
    ctx.closePath(); ctx.fill(); ctx.stroke();
  });
  ctx.restore();
}
view.c.setAttribute('data-obstacles', String(obstacles.length));
// static layer of the overview: grid, obstacles, the reference's whole path, every path faintly
grid(view.octx, TV, view.w, view.h);
drawObstacles(view.octx, TV);
view.octx.save(); view.octx.lineWidth = 2; view.octx.setLineDash([6, 4]); view.octx.strokeStyle = '#aaa';
path(view.octx, TV, refBody.tr, refBody.tr.t.length - 1);
view.octx.setLineDash([]); view.octx.globalAlpha = 0.2;
bodies.forEach(function (b) { view.octx.strokeStyle = b.colour; path(view.octx, TV, b.tr, b.tr.t.length - 1); });
view.octx.restore();
const clearances = runs.filter(function (r) { return r.clearance !== null && r.clearance !== undefined; })
  .map(function (r) { return r.label + ' ' + fmtv(r.clearance) + ' m'; });
$('view-caption').textContent = 'the (x, y) plane, whole run in view; footprints to scale (1 m = ' +
  fmtv(TV.s) + ' px); faint: the whole path, solid: the trail so far' +
  (obstacles.length ? '; brown: obstacles, smallest clearance of the footprint ' + clearances.join(', ') : '');
// the close-up: 14 footprint radii across, but at most a third of the overview's width, so
// that on a small manoeuvre (park_slot: 4.7 m against an overview of a few metres) it zooms in
const spanClose = Math.max(4 * rmax, Math.min(14 * rmax, view.w / TV.s / 3));
$('closeup-caption').textContent = 'close-up following the ' + bodies[0].label + ', ' + fmtv(spanClose) +
  ' m across (1 m = ' + fmtv(close.w / spanClose) + ' px)';

function scene(ctx, T, t, w, h, trails) {
  ctx.save(); ctx.lineWidth = 2;
  if (trails) {
    bodies.forEach(function (b) {
      ctx.strokeStyle = b.colour; ctx.setLineDash(b.ghost ? [5, 3] : []);
      path(ctx, T, b.tr, idx(b.tr.t, t), Math.min(t, b.tr.t[b.tr.t.length - 1]));
    });
    believed.forEach(function (b) {
      ctx.strokeStyle = b.colour; ctx.setLineDash([2, 3]);
      path(ctx, T, b.tr, idx(b.tr.t, t), Math.min(t, b.tr.t[b.tr.t.length - 1]));
    });
  }
  ctx.restore();
  robot(ctx, T, refBody, pose(refBody, t), true);
  for (let k = bodies.length - 1; k >= 0; --k) robot(ctx, T, bodies[k], pose(bodies[k], t), bodies[k].ghost);
  believed.forEach(function (b) { robot(ctx, T, b, pose(b, t), true); });  // on top: it is near the robot
}
function drawClose(t) {
  const v = close, ctx = v.ctx, p = pose(bodies[0], t), s = v.w / spanClose;
  const T = {s: s, ox: v.w / 2 - s * p[0], oy: v.h / 2 + s * p[1]};
  ctx.clearRect(0, 0, v.w, v.h);
  grid(ctx, T, v.w, v.h);
  drawObstacles(ctx, T);
  ctx.save(); ctx.lineWidth = 1.5; ctx.setLineDash([6, 4]); ctx.strokeStyle = '#aaa';
  path(ctx, T, refBody.tr, refBody.tr.t.length - 1); ctx.restore();
  scene(ctx, T, t, v.w, v.h, true);
  const q = pose(refBody, t), sx = X(T, q[0]), sy = Y(T, q[1]);
  if (sx < 0 || sx > v.w || sy < 0 || sy > v.h) {  // the reference is off the close-up
    const a = Math.atan2(sy - v.h / 2, sx - v.w / 2), ex = v.w / 2 + Math.cos(a) * (v.w / 2 - 40), ey = v.h / 2 + Math.sin(a) * (v.h / 2 - 30);
    ctx.save(); ctx.strokeStyle = '#777'; ctx.fillStyle = '#555'; ctx.lineWidth = 1.5;
    ctx.beginPath(); ctx.moveTo(v.w / 2, v.h / 2); ctx.lineTo(ex, ey); ctx.stroke();
    ctx.font = '12px DejaVu Sans, sans-serif';
    ctx.fillText('reference ' + fmtv(Math.hypot(q[0] - p[0], q[1] - p[1])) + ' m', Math.min(ex, v.w - 120), Math.max(ey, 14));
    ctx.restore();
  }
}

// --- the four panels -------------------------------------------------------------------
function sortedAbs(key) {
  const a = [];
  bodies.forEach(function (b) { b.tr[key].forEach(function (v) { a.push(Math.abs(v)); }); });
  return a.sort(function (p, q) { return p - q; });
}
function panel(id, title, series, opt) {
  const v = canvas(id), L = 46, R = 8, Tp = 20, B = 22;
  let lo = Infinity, hi = -Infinity;
  series.forEach(function (s) { s.b.tr[s.key].forEach(function (x) { lo = Math.min(lo, x); hi = Math.max(hi, x); }); });
  (opt.lines || []).forEach(function (l) { lo = Math.min(lo, l.v); hi = Math.max(hi, l.v); });
  if (opt.clip) { lo = Math.max(lo, -opt.clip); hi = Math.min(hi, opt.clip); }
  const f = opt.log ? Math.log10 : function (x) { return x; };
  let a = f(lo), c = f(hi);
  if (!(c > a)) { a -= 0.5; c += 0.5; }
  const m = opt.log ? 0.15 : 0.06 * (c - a); a -= m; c += m;
  const P = {v: v, x: function (t) { return L + (v.w - L - R) * (t - t0) / (t1 - t0); },
    y: function (x) { const q = f(Math.max(Math.min(x, 1e300), opt.log ? 1e-300 : -1e300)); return Tp + (v.h - Tp - B) * (c - q) / (c - a); },
    series: series};
  const g = v.octx;
  g.font = '11px DejaVu Sans, sans-serif'; g.fillStyle = '#222'; g.fillText(title, 4, 13);
  g.strokeStyle = '#999'; g.strokeRect(L, Tp, v.w - L - R, v.h - Tp - B);
  g.fillStyle = '#666';
  const tks = [];
  if (opt.log) for (let e = Math.ceil(a); e <= Math.floor(c); ++e) tks.push([Math.pow(10, e), '1e' + e]);
  else { const st = nice((c - a) / 4); ticks(a, c, st).forEach(function (q) { tks.push([q, fmtv(Math.abs(q) < st * 1e-6 ? 0 : q)]); }); }
  tks.forEach(function (tk) {
    const y = P.y(tk[0]); g.strokeStyle = '#eee'; g.beginPath(); g.moveTo(L + 1, y); g.lineTo(v.w - R - 1, y); g.stroke();
    g.fillText(tk[1], 2, y + 4);
  });
  const ts = nice((t1 - t0) / 5);
  ticks(t0, t1, ts).forEach(function (t) { g.fillText(fmtv(t), P.x(t) - 6, v.h - 8); });
  g.fillText('t [s]', 4, v.h - 8);
  g.save(); g.beginPath(); g.rect(L, Tp, v.w - L - R, v.h - Tp - B); g.clip();
  (opt.bands || []).forEach(function (s) {  // value +- 2 sd where sd >= 0 (-1: not excited)
    const tr = s.b.tr, d = tr[s.key], sd = tr[s.sd];
    g.fillStyle = s.colour; g.globalAlpha = 0.2;
    let i = 0;
    while (i < d.length) {
      while (i < d.length && !(sd[i] >= 0)) ++i;
      let j = i;
      while (j < d.length && sd[j] >= 0) ++j;
      if (j - i >= 2) {
        g.beginPath(); g.moveTo(P.x(tr.t[i]), P.y(d[i] + 2 * sd[i]));
        for (let k = i + 1; k < j; ++k) g.lineTo(P.x(tr.t[k]), P.y(d[k] + 2 * sd[k]));
        for (let k = j - 1; k >= i; --k) g.lineTo(P.x(tr.t[k]), P.y(d[k] - 2 * sd[k]));
        g.closePath(); g.fill();
      }
      i = j;
    }
    g.globalAlpha = 1;
  });
  (opt.lines || []).forEach(function (l) {
    g.strokeStyle = l.colour; g.setLineDash([2, 3]); g.lineWidth = 1;
    g.beginPath(); g.moveTo(L, P.y(l.v)); g.lineTo(v.w - R, P.y(l.v)); g.stroke();
  });
  series.forEach(function (s) {
    const tr = s.b.tr, d = tr[s.key];
    g.strokeStyle = s.colour; g.lineWidth = 1.3; g.setLineDash(s.dash || []);
    g.beginPath();
    for (let i = 0; i < d.length; ++i) {  // a wrapped angle's jump by 2 pi is not drawn
      const x = P.x(tr.t[i]), y = P.y(d[i]);
      if (i && !(s.wrap && Math.abs(d[i] - d[i - 1]) > Math.PI)) g.lineTo(x, y); else g.moveTo(x, y);
    }
    g.stroke();
  });
  g.restore();
  v.c.setAttribute('data-note', opt.note || '');
  if (opt.note) { g.fillStyle = 'rgba(255,255,255,0.8)'; g.fillRect(L + 1, Tp + 1, g.measureText(opt.note).width + 6, 15); g.fillStyle = '#a33'; g.fillText(opt.note, L + 4, Tp + 12); }
  return P;
}
const panels = [];
const S = function (key, dash) { return bodies.map(function (b) { return {b: b, key: key, colour: b.colour, dash: b.ghost ? [4, 2] : dash}; }); };
const tols = []; runs.forEach(function (r) { if (tols.indexOf(r.tol) < 0) tols.push(r.tol); });
panels.push(panel('panel-position', 'position error √(x_e²+y_e²) [m], log; dotted: goal', S('pe'),
  {log: true, lines: tols.map(function (v) { return {v: v, colour: '#2a7d2a'}; })}));
panels.push(panel('panel-heading', 'heading error θ_e [rad], wrapped to (−π, π]', S('the').map(function (s) { s.wrap = true; return s; }), {}));
const ta = sortedAbs('tr').concat(sortedAbs('tl')).sort(function (p, q) { return p - q; });
const p99 = ta[Math.floor(0.99 * (ta.length - 1))], peak = ta[ta.length - 1];
const clip = (p99 > 0 && peak > 3 * p99) ? 1.2 * p99 : 0;
// the run's peak (summary.json, every integration step) can lie between two trace samples
const runPeak = Math.max.apply(null, runs.map(function (r) { return r.peak; }));
const notes = [];
if (clip) notes.push('axis shows ±' + fmtv(clip) + ' N m only; the largest torque, ' + fmtv(peak) + ' N m, is off the axis');
if (runPeak > peak * (1 + 1e-3)) notes.push('run peak ' + fmtv(runPeak) + ' N m, between trace samples (summary.json)');
panels.push(panel('panel-torque', 'wheel torques [N m]: τ_r solid, τ_l dashed',
  S('tr').concat(bodies.map(function (b) { return {b: b, key: 'tl', colour: b.colour, dash: [6, 3]}; })),
  {clip: clip, note: notes.join('; ')}));
const trueLines = [];
runs.forEach(function (r) { trueLines.push({v: r.M, colour: '#444'}, {v: r.I, colour: '#444'}); });
const bands = [];
bodies.forEach(function (b) { if (b.tr.sM) bands.push({b: b, key: 'M', sd: 'sM', colour: b.colour}, {b: b, key: 'I', sd: 'sI', colour: b.colour}); });
panels.push(panel('panel-estimates', (bands.length ? 'M̂ [kg] solid, Î [kg m²] dashed, ± 2 sd shaded' : 'M̂ [kg] solid, Î [kg m²] dashed; dotted: plant'),
  S('M').concat(bodies.map(function (b) { return {b: b, key: 'I', colour: b.colour, dash: [6, 3]}; })),
  {lines: trueLines, bands: bands}));
function drawPanel(P, t) {
  const v = P.v, ctx = v.ctx; blit(v);
  const x = P.x(t);
  ctx.save(); ctx.strokeStyle = '#000'; ctx.lineWidth = 1; ctx.beginPath(); ctx.moveTo(x, 20); ctx.lineTo(x, v.h - 22); ctx.stroke();
  P.series.forEach(function (s) {
    const y = P.y(at(s.b.tr, s.key, Math.min(t, s.b.tr.t[s.b.tr.t.length - 1])));
    if (y < 20 || y > v.h - 22) return;
    ctx.fillStyle = s.colour; ctx.beginPath(); ctx.arc(x, y, 3, 0, 2 * Math.PI); ctx.fill();
  });
  ctx.restore();
}

// --- text: title, outcomes, legend, readout ----------------------------------------------
$('title').textContent = meta.title;
$('note').textContent = meta.note;
runs.forEach(function (r) {
  const p = document.createElement('p'); p.className = r.outcome;
  const b = document.createElement('b'); b.textContent = (meta.kind === 'compare' ? r.label + ': ' : '') + r.outcome.replace('_', ' ');
  p.appendChild(b); p.appendChild(document.createTextNode(' — ' + r.outcome_line));
  $('outcomes').appendChild(p);
  r.warnings.forEach(function (w) {
    const li = document.createElement('li'); li.textContent = (meta.kind === 'compare' ? r.label + ': ' : '') + 'warning ' + w;
    $('warnings').appendChild(li);
  });
});
bodies.concat(believed, [refBody]).forEach(function (b) {
  const s = document.createElement('span'); s.className = 'sw' + (b.ghost || b === refBody ? ' ghost' : '');
  s.style.borderTopColor = b.colour; $('legend').appendChild(s);
  $('legend').appendChild(document.createTextNode(b.label + (b.ghost || b === refBody ? ' (ghost)' : '')));
});
const cols = [['x_e [m]', 'xe'], ['y_e [m]', 'ye'], ['θ_e [rad]', 'the'], ['|e| [m]', 'pe'], ['τ_r [N m]', 'tr'], ['τ_l [N m]', 'tl'], ['M̂ [kg]', 'M'], ['Î [kg m²]', 'I']];
const rt = $('readout'), hr = rt.insertRow();
['at t'].concat(bodies.map(function (b) { return b.label; })).forEach(function (h) { const th = document.createElement('th'); th.textContent = h; hr.appendChild(th); });
const cells = bodies.map(function () { return []; });
cols.forEach(function (c) {
  const row = rt.insertRow(); row.insertCell().textContent = c[0];
  bodies.forEach(function (b, k) { cells[k].push(row.insertCell()); });
});

// --- time, controls ----------------------------------------------------------------------
const slider = $('time'), speedSel = $('speed'), playBtn = $('play');
slider.min = t0; slider.max = t1; slider.step = Math.max((t1 - t0) / 4000, 1e-6);
let t = t0, playing = false, last = null;
function render() {
  blit(view); scene(view.ctx, TV, t, view.w, view.h, true);
  drawClose(t);
  panels.forEach(function (P) { drawPanel(P, t); });
  bodies.forEach(function (b, k) {
    const tt = Math.min(t, b.tr.t[b.tr.t.length - 1]);
    cols.forEach(function (c, j) { cells[k][j].textContent = fmtv(at(b.tr, c[1], tt, c[1] === 'the')); });
  });
  $('clock').textContent = 't = ' + t.toFixed(2) + ' s of ' + fmtv(t1) + ' s';
  slider.value = t;
  const p = pose(bodies[0], t), rc = view.c.getBoundingClientRect();
  body.dataset.t = String(t);
  body.dataset.robotPx = (rc.left + window.scrollX + 1 + X(TV, p[0])).toFixed(1) + ',' + (rc.top + window.scrollY + 1 + Y(TV, p[1])).toFixed(1);
}
function setPlaying(on) {
  playing = on; last = null; playBtn.textContent = on ? 'pause' : 'play';
  if (on) { if (t >= t1) t = t0; requestAnimationFrame(tick); }
}
function tick(now) {
  if (!playing) return;
  if (last !== null) t = Math.min(t1, t + (now - last) / 1000 * Number(speedSel.value));
  last = now; render();
  if (t >= t1) setPlaying(false); else requestAnimationFrame(tick);
}
playBtn.addEventListener('click', function () { setPlaying(!playing); });
slider.addEventListener('input', function () { t = Number(slider.value); render(); });
document.addEventListener('keydown', function (e) { if (e.code === 'Space' && e.target.tagName !== 'SELECT') { e.preventDefault(); setPlaying(!playing); } });
const q = new URLSearchParams(location.search).get('t');
if (q !== null) {
  const v = Number(q);
  if (q.trim() === '' || !isFinite(v)) $('note').textContent += ' ?t=' + q + ' is not a number of seconds; showing t = ' + fmtv(t0) + ' s.';
  else {
    t = Math.min(Math.max(v, t0), t1);
    if (t !== v) $('note').textContent += ' ?t=' + q + ' is outside [' + fmtv(t0) + ', ' + fmtv(t1) + '] s; showing t = ' + fmtv(t) + ' s.';
  }
  render();
} else if (new URLSearchParams(location.search).get('play') !== null) {
  render(); setPlaying(true);  // ?play: plays from the start
} else {
  // the end of the run, paused (a screenshot or a first look shows the whole run); play
  // replays it from the start
  t = t1; render();
}
// the page's width, for the test that it fits a 1280 px window without scrolling sideways
body.dataset.pageWidthPx = String(document.documentElement.scrollWidth);
body.dataset.ready = '1';
})();
)JS";

}  // namespace nhtrack::cli
