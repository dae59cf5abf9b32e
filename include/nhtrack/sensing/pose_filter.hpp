// The fused pose filter moved to the controller library (a robot runs it): this header, its
// place before, keeps code that includes it compiling. See nhtrack/control/pose_filter.hpp.
#pragma once

#include "nhtrack/control/pose_filter.hpp"
