// The footprint the replays draw: the library's definition (nhtrack/model/footprint.hpp), under
// the names the CLI uses.
#pragma once

#include "nhtrack/model/footprint.hpp"

namespace nhtrack::cli {

using Polygon = Polygon2;
using Footprint = DrawnFootprint;

inline Footprint footprint(double r, double R) { return drawn_footprint(r, R); }
inline double footprint_radius(double r, double R) { return drawn_footprint_radius(r, R); }

}  // namespace nhtrack::cli
