// Frames of `nhtrack animate`: the view of replay.html (replay_html.hpp) drawn with Cairo.
//
// Layout, on a 1280 x 720 design scaled uniformly to the frame (and centred): a header with
// the scenario, the outcome line and the time; the (x, y) plane with the whole run in view
// (trails so far, the reference's path dashed, footprints to scale, footprint.hpp); a
// close-up following the robot, 14 footprint radii across; a readout of the errors, wheel
// torques and estimates; four panels with a time cursor: position error (log scale, with the
// goal tolerance), heading error, wheel torques, estimates (with the plant's M and I).
// Robots: the run's robot (filled), the reference (grey ghost) and, for a MuJoCo run, the
// ideal model (red dashed ghost); when the trace has the believed pose (sensing on), the pose
// the controller read (purple dashed ghost, with a dotted trail in the close-up). Between output-grid points the pose is interpolated
// linearly (the heading along the shorter way).
#pragma once

#include <memory>

#include "replay_data.hpp"

namespace nhtrack::cli {

class ReplayFrames {
 public:
  // width_px, height_px >= 16. The static parts are drawn once here.
  ReplayFrames(const ReplayRun& run, int width_px, int height_px);
  ~ReplayFrames();
  ReplayFrames(const ReplayFrames&) = delete;
  ReplayFrames& operator=(const ReplayFrames&) = delete;

  double t_begin_s() const;  // the first row's time
  double t_end_s() const;    // the last row's time (over the robot and its ghost)
  // Draws the instant t [s] (clamped to the run) with `caption` beside the clock (e.g. "2x")
  // and returns the frame: height rows of width pixels, 4 bytes each in Cairo's ARGB32
  // order, which is B, G, R, A in memory on a little-endian machine; rows are 4 width bytes
  // apart. Valid until the next call.
  const unsigned char* draw(double t_s, const std::string& caption);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Releases Cairo's static caches (its font faces, which hold fontconfig patterns) and
// fontconfig's when destroyed; declare it before any ReplayFrames so that a leak checker sees a clean exit.
struct CairoCachesRelease {
  CairoCachesRelease() = default;
  CairoCachesRelease(const CairoCachesRelease&) = delete;
  CairoCachesRelease& operator=(const CairoCachesRelease&) = delete;
  ~CairoCachesRelease();
};

}  // namespace nhtrack::cli
