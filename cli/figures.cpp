#include "figures.hpp"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>
#include "nhtrack/core/error.hpp"

namespace nhtrack::cli {
namespace fs = std::filesystem;

std::string find_gnuplot() {
  const char* path = std::getenv("PATH");
  if (!path) return "";
  std::stringstream ss(path);
  std::string dir;
  while (std::getline(ss, dir, ':')) {
    if (dir.empty()) continue;
    const fs::path p = fs::path(dir) / "gnuplot";
    if (::access(p.c_str(), X_OK) == 0) return p.string();
  }
  return "";
}

namespace {

std::string quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'') out += "''";
    else out += c;
  }
  return out + "'";
}

// runs gnuplot on a script; returns its stderr on failure
std::string run_gnuplot(const std::string& script) {
  const std::string gp = find_gnuplot();
  if (gp.empty()) return "gnuplot not found";
  char tmpl[] = "/tmp/nhtrack_gp_XXXXXX";
  const int fd = ::mkstemp(tmpl);
  if (fd < 0) return "cannot create a temporary script";
  ::close(fd);
  {
    std::ofstream f(tmpl);
    f << script;
  }
  const std::string err_path = std::string(tmpl) + ".err";
  const std::string cmd = quote(gp) + " " + quote(tmpl) + " 2> " + quote(err_path);
  const int rc = std::system(cmd.c_str());
  std::string err;
  {
    std::ifstream e(err_path);
    std::stringstream b;
    b << e.rdbuf();
    err = b.str();
  }
  std::remove(tmpl);
  std::remove(err_path.c_str());
  if (rc != 0) return err.empty() ? "gnuplot failed" : err;
  return "";
}

// columns of trace.csv (1-based for gnuplot), see trace_csv_header()
constexpr int kT = 1, kX = 2, kY = 3, kTh = 4, kXr = 5, kYr = 6, kThr = 7, kXe = 10, kYe = 11,
              kThe = 12, kTauR = 19, kTauL = 20, kMhat = 21, kIhat = 22;

// gnuplot commands that set the x tics of the current (equal-aspect) path panel so that the
// labels cannot collide on a narrow panel: about 6 tics across the wider axis, fewer across
// a narrow one, at a 1-2-5 step. Uses the stats of `files` (columns cx:cy).
std::string path_tics(const std::vector<std::pair<std::string, std::pair<int, int>>>& series) {
  std::ostringstream s;
  s << "nh_x0 = 1e300; nh_x1 = -1e300; nh_y0 = 1e300; nh_y1 = -1e300\n";
  for (const auto& [file, cols] : series)
    s << "stats " << file << " using " << cols.first << ":" << cols.second
      << " nooutput name 'NHS'\n"
      << "nh_x0 = (NHS_min_x < nh_x0) ? NHS_min_x : nh_x0; nh_x1 = (NHS_max_x > nh_x1) ? NHS_max_x : nh_x1\n"
      << "nh_y0 = (NHS_min_y < nh_y0) ? NHS_min_y : nh_y0; nh_y1 = (NHS_max_y > nh_y1) ? NHS_max_y : nh_y1\n";
  s << "nh_xs = nh_x1 - nh_x0; nh_ys = nh_y1 - nh_y0\n"
    << "if (nh_xs > 0) { nh_n = (nh_xs < nh_ys) ? floor(6.0 * nh_xs / nh_ys) : 6; "
       "if (nh_n < 2) { nh_n = 2 }; nh_raw = nh_xs / nh_n; nh_mag = 10.0**floor(log10(nh_raw)); "
       "nh_nrm = nh_raw / nh_mag; "
       "nh_step = ((nh_nrm < 1.5) ? 1 : (nh_nrm < 3.5) ? 2 : (nh_nrm < 7.5) ? 5 : 10) * nh_mag; "
       "set xtics nh_step } else { set xtics autofreq }\n"
    << "set format x '%g'\n";
  return s.str();
}

std::string number(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

std::string panels(const FigureRequest& r, const std::string& term) {
  const std::string d = quote(r.trace_csv);
  const bool ov = !r.overlay_csv.empty();
  const std::string o = ov ? quote(r.overlay_csv) : "";
  const std::string lab = quote(r.label) + " noenhanced";
  std::ostringstream s;
  s << term << "\n";
  s << "set datafile separator ','\nset datafile columnheaders\nset grid\n";
  if (r.have_ends)
    s << "$NHENDS << EOD\nx,y\n" << r.end_x << "," << r.end_y << "\n" << r.goal_x << "," << r.goal_y
      << "\nEOD\n";
  if (!r.obstacles.empty()) {  // one closed polygon per block, blank lines between
    s << "$NHOBST << EOD\nx,y\n";
    for (const auto& poly : r.obstacles) {
      for (const auto& q : poly) s << format_number(q[0]) << "," << format_number(q[1]) << "\n";
      s << format_number(poly.front()[0]) << "," << format_number(poly.front()[1]) << "\n\n";
    }
    s << "EOD\n";
  }
  s << "set multiplot layout 2,2 title " << quote(r.title) << " noenhanced\n";
  // (a) path; the key sits below the panel, off the data
  s << "set title '(a) motion in the (x, y) plane; x [m] across'\nunset xlabel\nset ylabel 'y [m]'\n"
    << "set size ratio -1\nset key outside below center horizontal maxcols 3 box opaque\n";
  std::vector<std::pair<std::string, std::pair<int, int>>> series = {{d, {kX, kY}}, {d, {kXr, kYr}}};
  if (ov) series.push_back({o, {kX, kY}});
  s << path_tics(series);
  s << "plot ";
  if (!r.obstacles.empty())
    s << "$NHOBST using 1:2 with filledcurves closed fc rgb '#8d6e63' fs solid 1 border lc rgb "
         "'#4e342e' title 'obstacles', ";
  s << d << " using " << kXr << ":" << kYr
    << " with lines lw 2 dt 2 lc rgb '#888888' title 'reference', " << d << " using "
    << kX << ":" << kY << " with lines lw 2 lc rgb '#1f77b4' title " << lab;
  if (ov)
    s << ", " << o << " using " << kX << ":" << kY
      << " with lines lw 2 lc rgb '#d62728' title " << quote(r.overlay_label) << " noenhanced";
  s << ", " << d << " every " << r.heading_stride << " using " << kX << ":" << kY << ":(0.6*cos($" << kTh
    << ")):(0.6*sin($" << kTh << ")) with vectors head filled size 0.25,20 lc rgb '#1f77b4' "
    << "title 'heading (every 2 s)', " << d << " every " << r.heading_stride << " using " << kXr << ":" << kYr
    << ":(0.6*cos($" << kThr << ")):(0.6*sin($" << kThr
    << ")) with vectors head filled size 0.25,20 lc rgb '#888888' notitle, " << d
    << " every ::0::0 using " << kX << ":" << kY
    << " with points pt 7 ps 1.5 lc rgb '#1f77b4' title 'robot start', " << d
    << " every ::0::0 using " << kXr << ":" << kYr
    << " with points pt 5 ps 1.5 lc rgb '#555555' title 'reference start'";
  if (r.have_ends)
    s << ", $NHENDS every ::0::0 using 1:2 with points pt 9 ps 2 lc rgb '#1f77b4' title 'robot end'"
      << ", $NHENDS every ::1::1 using 1:2 with points pt 6 ps 2.5 lw 2 lc rgb 'black' "
         "title 'goal (reference at the end)'";
  s << "\n";
  s << "set size noratio\nset key inside top right vertical box opaque\nset xtics autofreq\n";
  // (b) errors
  s << "set title '(b) tracking error'\nset xlabel 't [s]'\nset ylabel 'error [m, rad]'\n";
  s << "plot " << d << " using " << kT << ":" << kXe << " with lines lw 2 title 'x_e [m]', " << d
    << " using " << kT << ":" << kYe << " with lines lw 2 dt 2 title 'y_e [m]', " << d
    << " using " << kT << ":" << kThe << " with lines lw 2 dt 4 title 'θ_e [rad]'";
  if (ov)
    s << ", " << o << " using " << kT << ":" << kXe << " with lines lw 1 title "
      << quote("x_e " + r.overlay_label) << ", " << o << " using " << kT << ":" << kYe
      << " with lines lw 1 dt 2 title " << quote("y_e " + r.overlay_label) << ", " << o
      << " using " << kT << ":" << kThe << " with lines lw 1 dt 4 title "
      << quote("θ_e " + r.overlay_label);
  s << "\n";
  // (c) wheel torques
  s << "set title '(c) wheel torques'\nset ylabel 'torque [N m]'\n";
  s << "plot " << d << " using " << kT << ":" << kTauR << " with lines lw 2 title 'τ_r', " << d
    << " using " << kT << ":" << kTauL << " with lines lw 2 dt 2 title 'τ_l'";
  if (ov)
    s << ", " << o << " using " << kT << ":" << kTauR << " with lines lw 1 title "
      << quote("τ_r " + r.overlay_label) << ", " << o << " using " << kT << ":" << kTauL
      << " with lines lw 1 dt 2 title " << quote("τ_l " + r.overlay_label);
  s << "\n";
  // (d) estimates, with headroom so that the dashed true values clear the frame
  s << "set title '(d) estimated parameters'\nset ylabel 'M [kg], I [kg m^2]'\n"
    << "set offsets 0, 0, graph 0.12, graph 0.06\n";
  s << "plot ";
  if (r.sd_mass_column > 0) {
    // +-2 sd where the sd is finite (an unexcited parameter's is inf: no band)
    auto band = [&](int value, int sd, const char* colour, const char* title) {
      const std::string ok = "($" + std::to_string(sd) + " < 1e30 ? ";
      s << d << " using " << kT << ":" << ok << "$" << value << " - 2*$" << sd << " : NaN):" << ok << "$" << value
        << " + 2*$" << sd << " : NaN) with filledcurves fc rgb '" << colour << "' fs transparent solid 0.3 noborder title '"
        << title << "', ";
    };
    band(kMhat, r.sd_mass_column, "#1f77b4", "M̂ ± 2 sd");
    band(kIhat, r.sd_mass_column + 1, "#ff7f0e", "Î ± 2 sd");
  }
  s << d << " using " << kT << ":" << kMhat << " with lines lw 2 lc rgb '#1f77b4' title 'M̂ [kg]', "
    << d << " using " << kT << ":" << kIhat << " with lines lw 2 lc rgb '#ff7f0e' title 'Î [kg m^2]', "
    << r.true_mass_kg << " with lines dt 2 lw 1 lc rgb 'black' title "
    << quote(r.true_label + " M = " + number(r.true_mass_kg) + " kg") << " noenhanced, "
    << r.true_inertia_kg_m2 << " with lines dt 3 lw 1 lc rgb 'black' title "
    << quote(r.true_label + " I = " + number(r.true_inertia_kg_m2) + " kg m²") << " noenhanced";
  if (ov)
    s << ", " << o << " using " << kT << ":" << kMhat << " with lines lw 1 title "
      << quote("M̂ " + r.overlay_label) << ", " << o << " using " << kT << ":" << kIhat
      << " with lines lw 1 title " << quote("Î " + r.overlay_label);
  s << "\nset offsets 0, 0, 0, 0\nunset multiplot\n";
  return s.str();
}

}  // namespace

std::string render_run_figure(const FigureRequest& r) {
  const std::string png = "set terminal pngcairo size 1400,1050 font 'Sans,10'\nset output " +
                          quote(r.png_out);
  const std::string svg = "set terminal svg size 1400,1050 dynamic font 'Sans,10'\nset output " +
                          quote(r.svg_out);
  return run_gnuplot(panels(r, png) + "set output\n" + panels(r, svg) + "set output\n");
}

std::string render_reference_figure(const std::string& csv, const std::string& title,
                                    const std::vector<std::vector<std::array<double, 2>>>& obstacles,
                                    const std::string& png_out, const std::string& svg_out) {
  // columns of reference.csv: t x y theta v w v_dot w_dot curvature
  const std::string d = quote(csv);
  auto body = [&](const std::string& term) {
    std::ostringstream s;
    s << term << "\nset datafile separator ','\nset datafile columnheaders\nset grid\n";
    if (!obstacles.empty()) {  // one closed polygon per block, blank lines between
      s << "$NHOBST << EOD\nx,y\n";
      for (const auto& o : obstacles) {
        for (const auto& q : o) s << format_number(q[0]) << "," << format_number(q[1]) << "\n";
        s << format_number(o.front()[0]) << "," << format_number(o.front()[1]) << "\n\n";
      }
      s << "EOD\n";
    }
    s << "set multiplot layout 2,2 title " << quote(title) << " noenhanced\n";
    s << "set title '(a) path; x [m] across'\nunset xlabel\nset ylabel 'y [m]'\nset size ratio -1\n"
      << "set key outside below center horizontal box opaque\n"
      << path_tics({{d, {2, 3}}}) << "stats " << d << " using 1 nooutput name 'NHR'\n"
      << "nh_every = (NHR_records > 20) ? int(NHR_records / 20) : 1\n"
      << "plot "
      << (obstacles.empty() ? ""
                            : "$NHOBST using 1:2 with filledcurves closed fc rgb '#8d6e63' fs solid 1 "
                              "border lc rgb '#4e342e' title 'obstacles', ")
      << d << " using 2:3 with lines lw 2 lc rgb '#1f77b4' title 'reference', " << d
      << " every nh_every using 2:3:(0.05*nh_xs*cos($4)):(0.05*nh_xs*sin($4)) with vectors head "
         "filled size screen 0.008,20 lc rgb '#1f77b4' title 'heading', "
      << d << " every ::0::0 using 2:3 with points pt 7 ps 1.5 lc rgb 'black' title 'start'\n";
    // the time panels keep 8 % of their range free above and below the data, so that a value on
    // a tic (the -1/m curvature of a 1 m reverse turn) is not drawn on the axis border
    s << "set size noratio\nset xtics autofreq\nset key inside top right vertical box opaque\n"
      << "set xlabel 't [s]'\nset offsets 0, 0, graph 0.08, graph 0.08\n";
    s << "set title '(b) speed'\nset ylabel 'v_r [m/s]'\nplot " << d
      << " using 1:5 with lines lw 2 title 'v_r'\n";
    s << "set title '(c) turn rate and curvature'\nset ylabel 'w_r [rad/s], κ [1/m]'\nplot " << d
      << " using 1:6 with lines lw 2 title 'w_r [rad/s]', " << d
      << " using 1:9 with lines lw 1 dt 2 title 'κ [1/m]'\n";
    s << "set title '(d) accelerations'\nset ylabel 'v̇_r [m/s²], ẇ_r [rad/s²]'\nplot " << d
      << " using 1:7 with lines lw 2 title 'v̇_r', " << d << " using 1:8 with lines lw 2 dt 2 title 'ẇ_r'\n";
    s << "unset multiplot\nset output\n";
    return s.str();
  };
  return run_gnuplot(
      body("set terminal pngcairo size 1400,1050 font 'Sans,10'\nset output " + quote(png_out)) +
      body("set terminal svg size 1400,1050 dynamic font 'Sans,10'\nset output " + quote(svg_out)));
}

std::string render_compare_figure(const std::vector<CompareRun>& runs, const CompareOptions& opt,
                                  const std::string& png_out, const std::string& svg_out) {
  auto body = [&](const std::string& term) {
    std::ostringstream s;
    s << term << "\nset datafile separator ','\nset datafile columnheaders\nset grid\n";
    s << "set multiplot layout 2,3 title 'comparison'\n";
    // the overlaid paths, with the first run's reference
    s << "set title '(x, y) paths; x [m] across'\nunset xlabel\nset ylabel 'y [m]'\nset size ratio -1\n"
      << "set key outside below center horizontal box opaque\n";
    std::vector<std::pair<std::string, std::pair<int, int>>> series;
    for (const auto& r : runs) series.push_back({quote(r.trace_csv), {kX, kY}});
    series.push_back({quote(runs.front().trace_csv), {kXr, kYr}});
    s << path_tics(series) << "plot " << quote(runs.front().trace_csv) << " using " << kXr << ":"
      << kYr << " with lines lw 2 dt 2 lc rgb '#888888' title "
      << quote("reference (" + runs.front().label + ")") << " noenhanced";
    for (std::size_t i = 0; i < runs.size(); ++i)
      s << ", " << quote(runs[i].trace_csv) << " using " << kX << ":" << kY << " with lines lw 2 lc "
        << (i + 1) << " title " << quote(runs[i].label) << " noenhanced";
    s << "\nset size noratio\nset xtics autofreq\nset key inside top right vertical box opaque\n"
      << "set xlabel 't [s]'\n";
    struct P {
      const char* title;
      const char* ylabel;
      int col;
    };
    const P ps[] = {{"x_e", "x_e [m]", kXe}, {"y_e", "y_e [m]", kYe}, {"θ_e", "θ_e [rad]", kThe}};
    for (const P& p : ps) {
      s << "set title " << quote(p.title) << "\nset ylabel " << quote(p.ylabel) << "\nplot ";
      for (std::size_t i = 0; i < runs.size(); ++i)
        s << (i ? ", " : "") << quote(runs[i].trace_csv) << " using " << kT << ":" << p.col
          << " with lines lw 2 lc " << (i + 1) << " title " << quote(runs[i].label) << " noenhanced";
      s << "\n";
    }
    s << "set title " << quote(opt.torque_note.empty() ? "wheel torques (solid τ_r, dashed τ_l)"
                                                       : "wheel torques (solid τ_r, dashed τ_l); " +
                                                             opt.torque_note)
      << " noenhanced\nset ylabel 'torque [N m]'\n";
    if (opt.torque_clip_n_m > 0)
      s << "set yrange [" << -opt.torque_clip_n_m << ":" << opt.torque_clip_n_m << "]\n";
    s << "plot ";
    for (std::size_t i = 0; i < runs.size(); ++i)
      s << (i ? ", " : "") << quote(runs[i].trace_csv) << " using " << kT << ":" << kTauR
        << " with lines lw 2 lc " << (i + 1) << " title " << quote(runs[i].label + " τ_r")
        << " noenhanced, " << quote(runs[i].trace_csv) << " using " << kT << ":" << kTauL
        << " with lines lw 1 dt 2 lc " << (i + 1) << " title " << quote(runs[i].label + " τ_l")
        << " noenhanced";
    s << "\nset yrange [*:*]\nunset multiplot\nset output\n";
    return s.str();
  };
  return run_gnuplot(
      body("set terminal pngcairo size 2100,1050 font 'Sans,10'\nset output " + quote(png_out)) +
      body("set terminal svg size 2100,1050 dynamic font 'Sans,10'\nset output " + quote(svg_out)));
}

std::string run_gnuplot_script(const std::string& script) { return run_gnuplot(script); }

}  // namespace nhtrack::cli
