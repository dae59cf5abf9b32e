// Issue 29 item 7 on MuJoCo: every parking built-in on tests/data/diffdrive_com_heavy.xml (twice
// the shipped robot's mass, centre of mass 0.2 m ahead of the axle), with the controller's
// centre-of-mass term on (torque_controller.com_offset_m = 0.2) and the file's nominals (12 kg,
// 6 kg m^2: the shipped robot's, not this one's), at 1 kHz as docs/parking.md runs them. Each run
// takes about 0.5 s in Release. The table beside the runs without the term, and the robot with twice the
// yaw inertia too, are in docs/parking.md (scripts/make_parking_com.py).
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "nhtrack/io/scenario_io.hpp"
#include "nhtrack/sim/simulator.hpp"
#include "test_util.hpp"

using namespace nhtrack;

TEST(ComOffsetMujoco, ParkingBuiltInsMeetTheTargetsOnAHeavyRobotWithItsCentreOfMassAhead) {
  const std::string model = std::string(NHTRACK_SOURCE_DIR) + "/tests/data/diffdrive_com_heavy.xml";
#ifdef NHTRACK_SANITIZED_BUILD
  // under ASan + UBSan one built-in: the same code paths; the Release run checks all six
  const std::vector<const char*> names = {"park_parallel"};
#else
  const std::vector<const char*> names = {"park_parallel", "park_garage", "park_slot", "park_bay", "dock", "field_park"};
#endif
  for (const char* name : names) {
    SCOPED_TRACE(name);
    const std::vector<Override> ov = {{"plant.type", "mujoco"},
                                      {"plant.model", model},
                                      {"control.rate_hz", "1000"},
                                      {"control.estimator_update", "euler"},
                                      {"torque_controller.com_offset_m", "0.2"}};
    const Summary s = simulate(load_scenario_file(test::scenario_path(name), ov), {false}).summary;
    ASSERT_EQ(s.status, Status::kOk) << s.message;
    const double pos = std::hypot(s.final_error.x_e, s.final_error.y_e);
    EXPECT_LE(s.corridor_max_path_distance_m, 0.05);
    EXPECT_LE(s.swing_max_heading_excursion_rad, 0.2);
    EXPECT_LE(pos, 0.01);
    EXPECT_LE(std::abs(s.final_error.theta_e), 0.01);
    EXPECT_TRUE(std::isnan(s.collided_at_s));
    EXPECT_EQ(s.plant.type, "mujoco");
  }
}
