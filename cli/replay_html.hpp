// replay.html and compare.html: one self-contained page (inline CSS, JS and canvas; no
// network) that animates finished runs.
//
// The page shows
//   - the (x, y) plane with the whole path in view and a close-up that follows the first
//     robot; each robot's footprint to scale (footprint.hpp), its trail, the reference as a
//     grey ghost, for a MuJoCo run the ideal model's robot as a second (red, dashed) ghost,
//     and when the trace has the believed pose (sensing on) the pose the controller read as
//     the "believed" (purple, dashed) ghost;
//   - the current time, and per robot the errors x_e, y_e, theta_e and sqrt(x_e^2 + y_e^2),
//     the wheel torques, and the estimates M_hat, I_hat;
//   - four panels, each with a time cursor linked to the animation: position error (log
//     scale, with the goal tolerance), heading error, wheel torques, estimates (with the
//     plant's effective M and I);
//   - the outcome line of each run and its warnings.
// Controls: play/pause (id "play"; the space bar too), speed 0.25x to 8x (id "speed"), time
// slider (id "time"). The query ?t=12.5 renders that instant, paused; without it the page
// plays from the start. After rendering, <body> carries data-ready="1", data-t (the time shown),
// data-robot-px ("X,Y": the first robot's centre in page pixels in the (x, y) view) and
// data-believed (how many believed ghosts are drawn).
//
// Size: the data are at most kReplayMaxRows rows over all robots; a longer trace is
// decimated by a common stride k (rows 0, k, 2k, ... and the last), and the page says so.
// Times and positions keep 6 significant digits, the other quantities 5.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "replay_data.hpp"

namespace nhtrack::cli {

constexpr std::size_t kReplayMaxRows = 12000;

enum class ReplayKind {
  kRun,      // one run (with its ideal-model ghost when it has one)
  kCompare,  // several runs overlaid in distinct colours, with a legend
};

// The page. Runs are decimated in place when needed. `title` heads the page.
std::string replay_html(std::vector<ReplayRun> runs, ReplayKind kind, const std::string& title);

// `nhtrack replay RUN_DIR [--out FILE.html]`: the replay page of a finished run directory
// (one `nhtrack run` wrote, or one's own loop through nhtrack.write_run), written atomically to
// RUN_DIR/replay.html or FILE.html. Throws InvalidInput (RUN_DIR, --out); returns 0.
int cmd_replay(const std::string& run_dir, const std::string& out);

// The colour of robot i on the pages and in the video, "#rrggbb".
const char* replay_colour(std::size_t i);

// The page template's parts (replay_template.cpp).
extern const char* const kReplayCss;
extern const char* const kReplayJs;

}  // namespace nhtrack::cli
