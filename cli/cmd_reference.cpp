// nhtrack reference: the scenario's reference sampled on the output grid, without simulating,
// and a figure of the path, the speed and the turn rate.
#include <array>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "common.hpp"
#include "figures.hpp"
#include "nhtrack/io/output.hpp"
#include "nhtrack/io/reference_output.hpp"

namespace nhtrack::cli {

int cmd_reference(const ReferenceArgs& a) {
  const Scenario sc = load_with_plant(a.scenario, a.sets, "");
  const std::string out = a.out.empty() ? "out/" + sc.name : a.out;
  AtomicFileSet files(out);
  const Reference ref = sc.build_reference();
  files.write("reference.csv", reference_csv(ref, sc.duration_s, sc.output_dt_s));
  std::string note;
  if (a.no_figure) {
    note = "figure skipped (--no-figure)";
  } else if (find_gnuplot().empty()) {
    note = "figure skipped: gnuplot not found on PATH (install it with `apt-get install gnuplot-nox`)";
  } else {
    // the figure reads the staged csv, so commit order does not matter
    const std::string csv = files.temp_path("reference.csv.plot");
    {
      std::FILE* f = std::fopen(csv.c_str(), "wb");
      const std::string text = reference_csv(ref, sc.duration_s, sc.output_dt_s);
      if (!f || std::fwrite(text.data(), 1, text.size(), f) != text.size())
        throw InvalidInput("--out", out, "cannot write the figure's data");
      std::fclose(f);
    }
    const std::string png = files.temp_path("reference.png"), svg = files.temp_path("reference.svg");
    // the breakpoints in the title: all of them up to 8, else their count and range (a
    // manoeuvre around obstacles has dozens, which ran off the figure)
    std::vector<double> bps;
    for (double b : ref.breakpoints())
      if (b < sc.duration_s) bps.push_back(b);
    std::string bp;
    if (bps.size() <= 8) {
      for (double b : bps) bp += (bp.empty() ? "" : ", ") + fmt(b, 4);
      if (!bp.empty()) bp = "; breakpoints at t = " + bp + " s";
    } else {
      bp = "; " + std::to_string(bps.size()) + " breakpoints from t = " + fmt(bps.front(), 4) +
           " to " + fmt(bps.back(), 4) + " s";
    }
    const std::string title = sc.name + ": reference " + to_string(sc.reference.kind) + ", " +
                              fmt(sc.duration_s, 6) + " s" + bp;
    std::vector<std::vector<std::array<double, 2>>> obstacles;
    for (const ObstacleSpec& o : sc.obstacles) obstacles.push_back(o.polygon());
    const std::string err = render_reference_figure(csv, title, obstacles, png, svg);
    std::remove(csv.c_str());
    if (!err.empty()) {
      std::cerr << "nhtrack: warning: figure failed: " << err << "\n";
      note = "figure failed (see above)";
      std::remove(png.c_str());
      std::remove(svg.c_str());
    }
  }
  if (!note.empty()) {
    files.remove_on_commit("reference.png");
    files.remove_on_commit("reference.svg");
  }
  files.commit();
  std::cout << sc.name << ": reference " << to_string(sc.reference.kind) << ", "
            << ref.num_pieces() << " piece(s), "
            << (std::isfinite(ref.rest_time_s()) ? "at rest from t = " + fmt(ref.rest_time_s(), 6) + " s"
                                                 : std::string("never at rest"))
            << "\n  wrote " << out << "/{reference.csv" << (note.empty() ? ", reference.png, reference.svg" : "")
            << "}\n";
  if (!note.empty()) std::cout << "  " << note << "\n";
  return kExitOk;
}

}  // namespace nhtrack::cli
