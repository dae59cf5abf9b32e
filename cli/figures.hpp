// Figures rendered by gnuplot (found on PATH at run time), headless: pngcairo and svg.
#pragma once

#include <array>
#include <string>
#include <vector>

namespace nhtrack::cli {

// Path of gnuplot, or "" if it is not installed.
std::string find_gnuplot();

struct FigureRequest {
  std::string title;
  std::string trace_csv;   // data file (may be a staged temporary)
  std::string png_out;
  std::string svg_out;
  int num_params = 2;
  // the 1-based columns of sd_M_hat_kg and sd_I_hat_kg_m2 (0: none): panel (d) shades the
  // estimates' +-2 sd band where it is finite (composite, least_squares)
  int sd_mass_column = 0;
  double true_mass_kg = 0.0;
  double true_inertia_kg_m2 = 0.0;
  // optional second run overlaid in every panel (e.g. the ideal model beside MuJoCo)
  std::string overlay_csv;
  std::string label = "robot";
  std::string overlay_label;
  int heading_stride = 200;  // rows between heading markers
  // the dashed lines of panel (d): "true" (the scenario's robot) or "MuJoCo effective"
  std::string true_label = "true";
  // the robot's last position and the reference's (the goal when the reference stops) [m]
  bool have_ends = false;
  double end_x = 0.0, end_y = 0.0, goal_x = 0.0, goal_y = 0.0;
  // the scenario's obstacles, world-frame polygons [m], filled in panel (a)
  std::vector<std::vector<std::array<double, 2>>> obstacles;
};

// The paper's four panels: (a) x-y path, (b) errors, (c) wheel torques, (d) M_hat, I_hat.
// Returns "" on success, or gnuplot's error text.
std::string render_run_figure(const FigureRequest& req);

// reference.csv (reference_output.hpp): (a) the path with headings and the obstacles
// (world-frame polygons [m], filled), (b) v_r, (c) w_r, (d) v_r dot and w_r dot.
std::string render_reference_figure(const std::string& csv, const std::string& title,
                                    const std::vector<std::vector<std::array<double, 2>>>& obstacles,
                                    const std::string& png_out, const std::string& svg_out);

struct CompareRun {
  std::string label;
  std::string trace_csv;
};
struct CompareOptions {
  double torque_clip_n_m = 0.0;  // > 0: the torque axis is [-clip, clip]
  std::string torque_note;       // says what the clip cut off (in the panel title)
};
// Overlays the (x, y) paths, x_e, y_e, theta_e and wheel torques of several runs.
std::string render_compare_figure(const std::vector<CompareRun>& runs, const CompareOptions& opt,
                                  const std::string& png_out, const std::string& svg_out);

// Runs gnuplot on a script (headless). Returns "" on success, or gnuplot's error text.
std::string run_gnuplot_script(const std::string& script);

}  // namespace nhtrack::cli
