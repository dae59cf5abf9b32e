#include "figures.hpp"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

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

std::string panels(const FigureRequest& r, const std::string& term) {
  const std::string d = quote(r.trace_csv);
  const bool ov = !r.overlay_csv.empty();
  const std::string o = ov ? quote(r.overlay_csv) : "";
  const std::string lab = r.label;
  std::ostringstream s;
  s << term << "\n";
  s << "set datafile separator ','\nset datafile columnheaders\nset grid\n";
  s << "set multiplot layout 2,2 title " << quote(r.title) << "\n";
  // (a) path
  s << "set title '(a) motion in the (x, y) plane'\nset xlabel 'x [m]'\nset ylabel 'y [m]'\n"
    << "set size ratio -1\nset key top left box opaque\n";
  s << "plot " << d << " using " << kXr << ":" << kYr
    << " with lines lw 2 dt 2 lc rgb '#888888' title 'reference', " << d << " using "
    << kX << ":" << kY << " with lines lw 2 lc rgb '#1f77b4' title " << quote(lab);
  if (ov)
    s << ", " << o << " using " << kX << ":" << kY
      << " with lines lw 2 lc rgb '#d62728' title " << quote(r.overlay_label);
  s << ", " << d << " every " << r.heading_stride << " using " << kX << ":" << kY << ":(0.6*cos($" << kTh
    << ")):(0.6*sin($" << kTh << ")) with vectors head filled size 0.25,20 lc rgb '#1f77b4' "
    << "title 'heading (every 2 s)', " << d << " every " << r.heading_stride << " using " << kXr << ":" << kYr
    << ":(0.6*cos($" << kThr << ")):(0.6*sin($" << kThr
    << ")) with vectors head filled size 0.25,20 lc rgb '#888888' notitle, " << d
    << " every ::0::0 using " << kX << ":" << kY
    << " with points pt 7 ps 1.5 lc rgb '#1f77b4' title 'robot start', " << d
    << " every ::0::0 using " << kXr << ":" << kYr
    << " with points pt 5 ps 1.5 lc rgb '#555555' title 'reference start'\n";
  s << "set size noratio\nset key top right box opaque\n";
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
  // (d) estimates
  s << "set title '(d) estimated parameters'\nset ylabel 'M [kg], I [kg m^2]'\n";
  s << "plot " << d << " using " << kT << ":" << kMhat << " with lines lw 2 title 'M̂ [kg]', "
    << d << " using " << kT << ":" << kIhat << " with lines lw 2 title 'Î [kg m^2]', "
    << r.true_mass_kg << " with lines dt 2 lw 1 lc rgb 'black' title "
    << quote("true M = " + std::to_string(r.true_mass_kg).substr(0, 6)) << ", "
    << r.true_inertia_kg_m2 << " with lines dt 3 lw 1 lc rgb 'black' title "
    << quote("true I = " + std::to_string(r.true_inertia_kg_m2).substr(0, 6));
  if (ov)
    s << ", " << o << " using " << kT << ":" << kMhat << " with lines lw 1 title "
      << quote("M̂ " + r.overlay_label) << ", " << o << " using " << kT << ":" << kIhat
      << " with lines lw 1 title " << quote("Î " + r.overlay_label);
  s << "\nunset multiplot\n";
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

std::string render_compare_figure(const std::vector<CompareRun>& runs, const std::string& png_out,
                                  const std::string& svg_out) {
  auto body = [&](const std::string& term) {
    std::ostringstream s;
    s << term << "\nset datafile separator ','\nset datafile columnheaders\nset grid\nset key top right box opaque\n";
    s << "set multiplot layout 2,2 title 'comparison'\nset xlabel 't [s]'\n";
    struct P {
      const char* title;
      const char* ylabel;
      int col;
    };
    const P ps[] = {{"x_e", "x_e [m]", kXe}, {"y_e", "y_e [m]", kYe}, {"θ_e", "θ_e [rad]", kThe}};
    for (const P& p : ps) {
      s << "set title " << quote(p.title) << "\nset ylabel " << quote(p.ylabel) << "\nplot ";
      for (std::size_t i = 0; i < runs.size(); ++i)
        s << (i ? ", " : "") << quote(runs[i].trace_csv) << " using " << kT << ":"
          << p.col << " with lines lw 2 title " << quote(runs[i].label);
      s << "\n";
    }
    s << "set title 'wheel torques (solid τ_r, dashed τ_l)'\nset ylabel 'torque [N m]'\nplot ";
    for (std::size_t i = 0; i < runs.size(); ++i)
      s << (i ? ", " : "") << quote(runs[i].trace_csv) << " using " << kT << ":" << kTauR
        << " with lines lw 2 lc " << (i + 1) << " title " << quote(runs[i].label + " τ_r") << ", "
        << quote(runs[i].trace_csv) << " using " << kT << ":" << kTauL
        << " with lines lw 1 dt 2 lc " << (i + 1) << " title " << quote(runs[i].label + " τ_l");
    s << "\nunset multiplot\nset output\n";
    return s.str();
  };
  return run_gnuplot(
      body("set terminal pngcairo size 1400,1050 font 'Sans,10'\nset output " + quote(png_out)) +
      body("set terminal svg size 1400,1050 dynamic font 'Sans,10'\nset output " + quote(svg_out)));
}

}  // namespace nhtrack::cli
