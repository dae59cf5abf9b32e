// Internal: the segments of OMPL's shortest Reeds-Shepp (Dubins) path between two states, and
// the pose along one segment (maneuver.hpp has the formulas).
#pragma once

#include <ompl/base/StateSpace.h>
#include <vector>

#include "nhtrack/reference/maneuver.hpp"
#include "nhtrack/reference/obstacle_planner.hpp"

namespace nhtrack {

// `space` is a ReedsSheppStateSpace (planner kReedsShepp) or DubinsStateSpace (kDubins) of
// radius rho [m]; lengths in metres, signed (< 0: reverse).
std::vector<ManeuverPiece> rs_pieces(const ompl::base::StateSpace& space, ManeuverPlanner planner,
                                     double rho, const ompl::base::State* s1,
                                     const ompl::base::State* s2);

// pose after signed distance d [m] along a segment of kind k from (x0, y0, th0)
void advance_pose(int kind, double rho, double x0, double y0, double th0, double d, double& x,
                  double& y, double& th);

}  // namespace nhtrack
