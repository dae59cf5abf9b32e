#include "sweep_report.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>

#include "common.hpp"
#include "figures.hpp"
#include "nhtrack/core/error.hpp"

namespace nhtrack::cli {
namespace {

// the final position error of a run that reached its end [m], as runs.csv has it
double final_error(const SweepRow& r) {
  return std::stod(format_number(std::hypot(r.summary.final_error.x_e, r.summary.final_error.y_e)));
}
bool reached_end(const SweepRow& r) { return r.status == "ok"; }
// what the outcome was judged on, normalised: the worst of position error / its tolerance and
// heading error / its tolerance over the judgement window (converged: <= 1 and window reached)
double judged_ratio(const SweepRow& r) {
  const auto& c = r.summary.convergence;
  const double p = c.position_tolerance_m > 0 ? c.max_position_error_m / c.position_tolerance_m : 0.0;
  const double h = c.heading_tolerance_rad > 0 ? c.max_heading_error_rad / c.heading_tolerance_rad : 0.0;
  return std::stod(format_number(std::max(p, h)));
}
// a step of 1, 2 or 5 times a power of ten giving at most 8 ticks up to n (at least 1: counts)
long count_step(long n) {
  for (long step = 1;; step *= 10)
    for (long f : {1L, 2L, 5L})
      if (n <= 8 * f * step) return f * step;
}

std::string shell_word(const std::string& s) {
  const bool plain = !s.empty() && s.find_first_not_of(
                                       "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789"
                                       "._-+=/:,@%") == std::string::npos;
  if (plain) return s;
  std::string o = "'";
  for (char c : s) o += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return o + "'";
}

std::string html(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '<') o += "&lt;";
    else if (c == '>') o += "&gt;";
    else if (c == '&') o += "&amp;";
    else if (c == '"') o += "&quot;";
    else o += c;
  }
  return o;
}

std::string base64(const std::string& in) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string o;
  o.reserve((in.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const unsigned v = (static_cast<unsigned char>(in[i]) << 16) | (static_cast<unsigned char>(in[i + 1]) << 8) |
                       static_cast<unsigned char>(in[i + 2]);
    o += k[v >> 18], o += k[(v >> 12) & 63], o += k[(v >> 6) & 63], o += k[v & 63];
  }
  if (i + 1 == in.size()) {
    const unsigned v = static_cast<unsigned char>(in[i]) << 16;
    o += k[v >> 18], o += k[(v >> 12) & 63], o += "==";
  } else if (i + 2 == in.size()) {
    const unsigned v = (static_cast<unsigned char>(in[i]) << 16) | (static_cast<unsigned char>(in[i + 1]) << 8);
    o += k[v >> 18], o += k[(v >> 12) & 63], o += k[(v >> 6) & 63], o += '=';
  }
  return o;
}

std::string gp_quote(const std::string& s) {
  std::string o = "'";
  for (char c : s) o += c == '\'' ? std::string("''") : std::string(1, c);
  return o + "'";
}

}  // namespace

// report.html's order of the runs that did not converge: diverged and rejected first, then the
// largest final errors; ties in run order
namespace {
int worst_rank(const SweepRow& r) { return r.status == "ok" ? 2 : r.status == "invalid_input" ? 1 : 0; }
bool worse(const SweepRow& x, const SweepRow& y) {
  if (worst_rank(x) != worst_rank(y)) return worst_rank(x) < worst_rank(y);
  return worst_rank(x) == 2 && final_error(x) > final_error(y);
}
constexpr std::size_t kWorstShown = 100;
}  // namespace

void SweepDigest::add(const SweepRow& r) {
  ++rows;
  failed += r.status != "ok";
  any_diverged |= r.outcome == "diverged";
  any_not_converged |= r.outcome == "not_converged";
  any_collided |= r.outcome == "collided";
  any_warning |= !r.warnings.empty();
  if (r.status == "invalid_input") {
    if (invalid++ == 0) first_invalid_message = r.message;
    if (first_invalid.size() < 10) first_invalid.emplace_back(r.run, r.seed);
  } else {
    SweepPoint p;
    p.kind = !reached_end(r) ? 2 : r.outcome == "converged" ? 0 : 1;
    if (reached_end(r)) p.ratio = judged_ratio(r), p.final_error_m = final_error(r);
    points.push_back(p);
    values.insert(values.end(), r.values.begin(), r.values.begin() + static_cast<long>(n_specs_));
  }
  if (r.status != "ok" || r.outcome != "converged") {
    ++bad_;
    worst_.push_back(r);
    if (worst_.size() >= 2 * kWorstShown) trim();
  }
}

// a stable sort keeps run order among ties, so dropping all but the first 100 as rows come
// keeps the first 100 of the whole sorted list
void SweepDigest::trim() const {
  std::stable_sort(worst_.begin(), worst_.end(), worse);
  if (worst_.size() > kWorstShown) worst_.resize(kWorstShown);
  sorted_ = worst_.size();
}

const std::vector<SweepRow>& SweepDigest::worst() const {
  if (sorted_ != worst_.size()) trim();
  return worst_;
}

std::string rerun_command(const SweepReportInput& in, const SweepRow& row) {
  std::string c = "nhtrack run " + shell_word(in.scenario_arg);
  if (!in.plant.empty()) c += " --plant " + shell_word(in.plant);
  for (const auto& s : in.sets) c += " --set " + shell_word(s);
  for (std::size_t j = 0; j < in.specs->size(); ++j)
    c += " --set " + shell_word((*in.specs)[j].key + "=" + format_number(row.values[j]));
  return c;
}

namespace {
// the goal; a varied tolerance or window is shown as its distribution
std::string goal_text(const SweepReportInput& in) {
  auto value = [&](const char* key, double base) {
    for (const auto& sp : *in.specs)
      if (sp.key == key) return sp.text.substr(sp.text.find('=') + 1);
    return fmt(base);
  };
  return "position within " + value("goal.position_tolerance_m", in.position_tolerance_m) +
         " m and heading within " + value("goal.heading_tolerance_rad", in.heading_tolerance_rad) +
         " rad over the last " + value("goal.window_s", in.window_s) + " s";
}
}  // namespace

std::string sweep_png_script(const SweepReportInput& in, const std::string& png_path) {
  const SweepDigest& dg = *in.digest;
  const auto& pts = dg.points;
  const auto& specs = *in.specs;
  double lo = 1e300, hi = -1e300;
  long n_ok = 0, n_div = 0;
  const long n_bad = dg.invalid;
  for (const auto& p : pts) {
    if (p.kind == 2) ++n_div;
    else lo = std::min(lo, p.ratio), hi = std::max(hi, p.ratio), ++n_ok;
  }
  // the tolerance is 1 on this axis
  const double tol = 1.0;
  if (n_ok == 0) lo = hi = tol;
  lo = std::min(lo, tol), hi = std::max(hi, tol);
  const bool log = lo > 0 && hi / lo > 20;
  // axis range with headroom; diverged runs are drawn at y_top
  double a = log ? std::log10(lo) : lo, b = log ? std::log10(hi) : hi;
  if (!(b > a)) a -= log ? 0.5 : std::max(0.5 * std::abs(a), 1e-3), b += log ? 0.5 : std::max(0.5 * std::abs(b), 1e-3);
  const double pad = 0.08 * (b - a);
  const double y0 = a - pad, y1 = b + 2 * pad, ytop = b + pad;
  auto unlog = [&](double v) { return log ? std::pow(10.0, v) : v; };
  const int bins = 20;
  std::vector<long> conv(bins, 0), notc(bins, 0);
  for (const auto& p : pts) {
    if (p.kind == 2) continue;
    const double e = p.ratio, q = log ? std::log10(std::max(e, 1e-300)) : e;
    const int k = std::clamp(static_cast<int>((q - a) / (b - a) * bins), 0, bins - 1);
    (p.kind == 0 ? conv : notc)[static_cast<std::size_t>(k)]++;
  }
  long tallest = 1;
  for (int k = 0; k < bins; ++k)
    tallest = std::max(tallest, conv[static_cast<std::size_t>(k)] + notc[static_cast<std::size_t>(k)]);
  const int panels = 1 + static_cast<int>(specs.size());
  const int cols = std::min(3, panels), nrows = (panels + cols - 1) / cols;
  std::ostringstream s;
  // the legend below each panel, never over the bars; plain number labels (0.1, 1e-05)
  s << "set terminal pngcairo size " << 520 * cols << "," << 430 * nrows + 60 << " font 'Sans,10'\n"
    << "set output " << gp_quote(png_path) << "\nset grid\nset key below horizontal\n"
    << "set format x '%g'\nset format y '%g'\n";
  s << "$H << EOD\n";
  for (int k = 0; k < bins; ++k)
    s << format_number(unlog(a + (b - a) * k / bins)) << " " << format_number(unlog(a + (b - a) * (k + 1) / bins))
      << " " << conv[static_cast<std::size_t>(k)] << " " << conv[static_cast<std::size_t>(k)] + notc[static_cast<std::size_t>(k)] << "\n";
  s << "EOD\n";
  for (std::size_t j = 0; j < specs.size(); ++j) {
    s << "$S" << j << " << EOD\n";
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const int o = pts[i].kind;
      s << format_number(dg.values[i * specs.size() + j]) << " "
        << (o == 2 ? format_number(unlog(ytop)) : format_number(pts[i].ratio)) << " " << o << "\n";
    }
    s << "EOD\n";
  }
  std::string title = std::to_string(dg.rows) + " runs: " + std::to_string(n_ok) + " reached their end";
  if (n_div) title += ", " + std::to_string(n_div) + " diverged (red crosses at the top)";
  if (n_bad) title += ", " + std::to_string(n_bad) + " rejected as bad input (not shown)";
  title += "\\ngoal: " + goal_text(in) + "; error / tolerance is the worse of the two ratios";
  s << "set multiplot layout " << nrows << "," << cols << " title \"" << title << "\" noenhanced\n";
  const std::string ax = log ? "set logscale x\n" : "unset logscale x\n";
  const std::string xname = "error / tolerance over the judgement window";
  s << "set style fill solid 0.85 border rgb '#444444'\n" << ax << "set xrange [" << unlog(a - 0.02 * (b - a)) << ":"
    << unlog(b + 0.02 * (b - a)) << "]\nset yrange [0:" << tallest + count_step(tallest) << "]\n"
    << "set ytics 0, " << count_step(tallest) << "\nset format y '%.0f'\n"
    << "set title " << gp_quote(xname + (log ? " (log bins)" : "")) << " noenhanced\n"
    << "set xlabel " << gp_quote("worst of position, heading error / tolerance") << " noenhanced\n"
    << "set ylabel 'runs'\n"
    << "set arrow 1 from " << tol << ", graph 0 to " << tol << ", graph 1 nohead dt 2 lw 2 lc rgb '#2a7d2a'\n"
    << "plot $H using (($1+$2)/2):($4/2):1:2:(0):4 with boxxyerror lc rgb '#e69500' title 'not converged', "
    << "$H using (($1+$2)/2):($3/2):1:2:(0):3 with boxxyerror lc rgb '#2ca02c' title 'converged', "
    << "NaN with lines dt 2 lw 2 lc rgb '#2a7d2a' title 'tolerance (1)'\n";
  s << "unset arrow 1\nunset logscale x\nset autoscale x\nset ytics autofreq\nset format y '%g'\n"
    << (log ? "set logscale y\n" : "unset logscale y\n")
    << "set yrange [" << unlog(y0) << ":" << unlog(y1) << "]\nset ylabel " << gp_quote("error / tolerance") << "\n";
  for (std::size_t j = 0; j < specs.size(); ++j) {
    const std::string dist = specs[j].text.substr(specs[j].text.find('=') + 1);
    s << "set title " << gp_quote("error / tolerance against " + specs[j].key) << " noenhanced\n"
      << "set xlabel " << gp_quote(specs[j].key + " drawn from " + dist) << " noenhanced\n"
      << "plot $S" << j << " using 1:($3==0 ? $2 : NaN) with points pt 7 ps 0.8 lc rgb '#2ca02c' title 'converged', "
      << "$S" << j << " using 1:($3==1 ? $2 : NaN) with points pt 7 ps 0.8 lc rgb '#e69500' title 'not converged', "
      << "$S" << j << " using 1:($3==2 ? $2 : NaN) with points pt 2 ps 1.2 lw 2 lc rgb '#d62728' "
      << (n_div ? "title 'diverged (no final error)', " : "notitle, ")
      << tol << " with lines dt 2 lw 2 lc rgb '#2a7d2a' title 'tolerance (1)'\n";
  }
  s << "unset multiplot\nset output\n";
  return s.str();
}

std::string render_sweep_png(const SweepReportInput& in, const std::string& png_path) {
  return run_gnuplot_script(sweep_png_script(in, png_path));
}

std::string sweep_report_html(const SweepReportInput& in, const std::string& png_bytes, const std::string& png_note) {
  const auto j = nlohmann::json::parse(in.sweep_json);
  const auto& specs = *in.specs;
  std::ostringstream h;
  h << "<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>sweep " << html(j["scenario"].get<std::string>())
    << "</title>\n<style>\nbody { font: 14px/1.4 \"DejaVu Sans\", sans-serif; margin: 16px; color: #222; max-width: 1600px; }\n"
       "table { border-collapse: collapse; margin: 8px 0; font-variant-numeric: tabular-nums; }\n"
       "td, th { border: 1px solid #ccc; padding: 2px 6px; text-align: right; vertical-align: top; }\n"
       "td.l, th.l { text-align: left; } code { font-size: 12px; white-space: pre-wrap; overflow-wrap: anywhere; }\n"
       ".converged { color: #2a7d2a; } .not_converged { color: #b86b00; } .diverged, .invalid_input { color: #c62828; }\n"
       "img { max-width: 100%; border: 1px solid #ddd; }\n</style></head>\n<body>\n";
  h << "<h1>sweep of " << html(j["scenario"].get<std::string>()) << ": " << j["runs"].get<long>() << " runs</h1>\n";
  h << "<p>made by <code id=\"sweep-command\">" << html(in.command) << "</code></p>\n";
  const auto& oc = j["outcomes"];
  h << "<p id=\"outcomes\"><b class=\"converged\">" << oc["converged"].get<long>() << " converged</b>, <b class=\"not_converged\">"
    << oc["not_converged"].get<long>() << " not converged</b>, <b class=\"diverged\">"
    << (oc.contains("collided") ? oc["collided"].get<long>() : 0L) << " collided</b>, <b class=\"diverged\">" << oc["diverged"].get<long>()
    << " diverged</b>, <b class=\"invalid_input\">" << oc["invalid_input"].get<long>()
    << " rejected as bad input</b> (goal: " << html(goal_text(in)) << "; see summary.json's convergence)</p>\n";
  h << "<h2>Percentiles</h2>\n<p>Over the " << j["ok_runs"].get<long>()
    << " runs that reached their end (nearest rank; sweep.json).</p>\n<table id=\"percentiles\"><tr><th class=\"l\">metric</th>"
       "<th>p50</th><th>p90</th><th>p99</th><th>max</th></tr>\n";
  for (const auto& [name, p] : j["percentiles"].items())
    h << "<tr><td class=\"l\">" << html(name) << "</td><td>" << fmt(p["p50"].get<double>()) << "</td><td>"
      << fmt(p["p90"].get<double>()) << "</td><td>" << fmt(p["p99"].get<double>()) << "</td><td>"
      << fmt(p["max"].get<double>()) << "</td></tr>\n";
  h << "</table>\n<h2>Plots</h2>\n";
  if (png_bytes.empty()) h << "<p id=\"plots-missing\">" << html(png_note) << "</p>\n";
  else
    h << "<p>Histogram of the judged error over the tolerance (the worse of position and heading over the judgement "
         "window; 1 is the tolerance) and that ratio against each varied key; colours by outcome "
         "(sweep.png).</p>\n<img id=\"plots\" alt=\"sweep.png\" src=\"data:image/png;base64,"
      << base64(png_bytes) << "\">\n";
  // the runs that did not converge: diverged and rejected first, then the largest errors
  const std::vector<SweepRow>& bad = in.digest->worst();
  const std::size_t shown = bad.size();
  const long n_bad = in.digest->not_converged();
  h << "<h2>Runs that did not converge</h2>\n<p>" << n_bad << " of " << in.digest->rows << " runs"
    << (static_cast<long>(shown) < n_bad ? "; the " + std::to_string(shown) + " worst are listed, all are in runs.csv" : std::string())
    << ". Each command re-runs that run alone, with its drawn values, and writes its trace, figure and replay.</p>\n";
  if (shown) {
    h << "<table id=\"failures\"><tr><th>run</th><th>seed</th>";
    for (const auto& sp : specs) h << "<th>" << html(sp.key) << "</th>";
    h << "<th class=\"l\">outcome</th><th>final position error [m]</th><th class=\"l\">warnings, message</th>"
         "<th class=\"l\">re-run with</th></tr>\n";
    for (std::size_t i = 0; i < shown; ++i) {
      const SweepRow& r = bad[i];
      const std::string oc_name = r.status == "invalid_input" ? "invalid_input" : r.outcome;
      h << "<tr><td>" << r.run << "</td><td>" << r.seed << "</td>";
      for (double v : r.values) h << "<td>" << format_number(v) << "</td>";
      h << "<td class=\"l " << oc_name << "\">" << html(oc_name) << (r.status != "ok" && r.status != "invalid_input" ? " (" + html(r.status) + ")" : "")
        << "</td><td>" << (r.status == "ok" ? fmt(final_error(r)) : std::string("n/a")) << "</td><td class=\"l\">"
        << html(r.warnings) << (r.warnings.empty() || r.message.empty() ? "" : "; ") << html(r.message)
        << "</td><td class=\"l\"><code class=\"cmd\">" << html(rerun_command(in, r)) << "</code></td></tr>\n";
    }
    h << "</table>\n";
  }
  h << "</body></html>\n";
  return h.str();
}

}  // namespace nhtrack::cli
