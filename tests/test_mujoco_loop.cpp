// The controller on MuJoCo: convergence on scaled paper cases, user models, broken models.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "nhtrack/core/error.hpp"
#include "nhtrack/io/scenario_io.hpp"
#include "nhtrack/sim/collision.hpp"
#include "nhtrack/sim/simulator.hpp"
#include "test_util.hpp"

using namespace nhtrack;
namespace fs = std::filesystem;

namespace {
// the paper's disturbance scaled by 1/10 to fit the model's +/-3 N m wheels
Scenario on_mujoco(const std::string& name, std::vector<Override> more = {}) {
  std::vector<Override> ov = {{"plant.type", "mujoco"},          {"control.rate_hz", "1000"},
                              {"disturbance.amplitude", "0.1"},  {"disturbance.offset", "1"},
                              {"disturbance.transient_gain", "1"}};
  ov.insert(ov.end(), more.begin(), more.end());
  return load_scenario_file(test::scenario_path(name), ov);
}
}  // namespace

// stated bound: within 0.1 m and 0.1 rad over the last 5 s
TEST(MujocoLoop, LineAt1MetrePerSecondConverges) {
  const Summary s = simulate(on_mujoco("line", {{"reference.speed_m_per_s", "1"}}), {false}).summary;
  ASSERT_EQ(s.status, Status::kOk) << s.message;
  EXPECT_LT(s.max_abs_error_last_5s.x_e, 0.1);
  EXPECT_LT(s.max_abs_error_last_5s.y_e, 0.1);
  EXPECT_LT(s.max_abs_error_last_5s.theta_e, 0.1);
  EXPECT_EQ(s.plant.type, "mujoco");
  EXPECT_NEAR(s.plant.effective_mass_kg, 10.5, 1e-6);
  EXPECT_LT(s.plant.max_tilt_rad, 0.05);
}

TEST(MujocoLoop, CircleConverges) {
  const Summary s = simulate(on_mujoco("circle"), {false}).summary;
  ASSERT_EQ(s.status, Status::kOk) << s.message;
  EXPECT_LT(s.max_abs_error_last_5s.x_e, 0.1);
  EXPECT_LT(s.max_abs_error_last_5s.y_e, 0.1);
  EXPECT_LT(s.max_abs_error_last_5s.theta_e, 0.1);
  EXPECT_LE(s.peak_abs_wheel_torque.right_n_m, 3.0 + 1e-9);  // the model's actuator limit
}

TEST(MujocoLoop, UserModelWithOtherNamesLoadsThroughTheScenario) {
  std::ifstream in(std::string(NHTRACK_SOURCE_DIR) + "/models/diffdrive.xml");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string xml = ss.str();
  xml = std::regex_replace(xml, std::regex("\"chassis\""), "\"base\"");
  xml = std::regex_replace(xml, std::regex("\"right_motor\""), "\"rwheel_act\"");
  xml = std::regex_replace(xml, std::regex("\"left_motor\""), "\"lwheel_act\"");
  const fs::path dir = fs::temp_directory_path() / ("nhtrack_mjcf_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string path = (dir / "renamed.xml").string();
  std::ofstream(path) << xml;
  const Scenario sc = on_mujoco("circle", {{"plant.model", path},
                                           {"plant.chassis_body", "base"},
                                           {"plant.right_actuator", "rwheel_act"},
                                           {"plant.left_actuator", "lwheel_act"},
                                           {"duration_s", "2"}});
  const Summary s = simulate(sc, {false}).summary;
  EXPECT_EQ(s.status, Status::kOk);
  EXPECT_EQ(s.plant.model, path);
  // the shipped names are not in it
  Scenario wrong = sc;
  wrong.plant.chassis_body = "chassis";
  try {
    simulate(wrong);
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_EQ(e.field(), "plant.chassis_body");
    EXPECT_NE(std::string(e.what()).find("no body named 'chassis'"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

TEST(MujocoLoop, BrokenModelGivesAClearError) {
  const fs::path dir = fs::temp_directory_path() / ("nhtrack_bad_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string path = (dir / "broken.xml").string();
  std::ofstream(path) << "<mujoco><worldbody><body name='chassis'></worldbody></mujoco>";
  try {
    simulate(on_mujoco("circle", {{"plant.model", path}}));
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_EQ(e.field(), "plant.model");
    EXPECT_NE(std::string(e.what()).find("MuJoCo could not load the model: "), std::string::npos)
        << e.what();
  }
  try {
    load_scenario_file(test::scenario_path("circle"),
                       std::vector<Override>{{"plant.type", "mujoco"},
                                             {"control.rate_hz", "1000"},
                                             {"plant.model", "/nonexistent.xml"}});
    simulate(on_mujoco("circle", {{"plant.model", "/nonexistent.xml"}}));
    FAIL();
  } catch (const InvalidInput& e) {
    // checked when the scenario loads, located at the override that named the file
    EXPECT_STREQ(e.what(), "--set plant.model=/nonexistent.xml: plant.model: /nonexistent.xml: no such MJCF file");
  }
  fs::remove_all(dir);
}

TEST(MujocoLoop, WheelGeometryMustMatchTheScenario) {
  try {
    simulate(on_mujoco("circle", {{"robot.wheel_radius_m", "0.12"}}));
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_EQ(e.field(), "robot.wheel_radius_m");
  }
}

TEST(MujocoLoop, AnyRateFrom10HzTo10kHzRuns) {
  for (const char* rate : {"10", "333", "10000"}) {
    const Summary s =
        simulate(on_mujoco("circle", {{"control.rate_hz", rate}, {"duration_s", "0.5"}}), {false})
            .summary;
    EXPECT_EQ(s.status, Status::kOk) << rate << ": " << s.message;
    const double period = 1.0 / std::stod(rate);
    const double n = period / s.plant.timestep_s;
    EXPECT_NEAR(n, std::round(n), 1e-6) << rate;  // whole physics steps per period
    EXPECT_LE(s.plant.timestep_s, 0.001 + 1e-15) << rate;
  }
}

// A reference that drives through an obstacle is collided on MuJoCo too (issue 18), judged on
// the true pose: a straight line at 0.5 m/s along x into a box whose near face is at x = 2 m.
// The contact time is not assumed from the ideal model (3.6 s there): at the reported time,
// the footprint placed at the trace's pose (interpolated between its 10 ms rows) reaches the
// face, to the 1 mm the robot moves in 2 ms.
TEST(MujocoLoop, LineIntoABoxIsCollidedWhereTheFootprintReachesIt) {
  const Scenario sc = on_mujoco(
      "line", {{"reference", "{type: line, x0_m: 0, y0_m: 0, heading_rad: 0, speed_m_per_s: 0.5}"},
               {"initial_state", "{x_m: 0, y_m: 0, theta_rad: 0, v_m_per_s: 0.5, w_rad_per_s: 0}"},
               {"disturbance.enabled", "false"},
               {"duration_s", "6"},
               {"obstacles", "[{center: [2.5, 0], size: [1, 1], yaw_rad: 0}]"}});
  const SimResult r = simulate(sc);
  const Summary& s = r.summary;
  ASSERT_EQ(s.outcome, Outcome::kCollided) << s.message;
  EXPECT_EQ(s.plant.type, "mujoco");
  EXPECT_EQ(s.collided_with, 0);
  EXPECT_EQ(s.min_clearance_m, 0.0);
  ASSERT_GT(s.collided_at_s, 3.0);
  ASSERT_LT(s.collided_at_s, 4.5);
  // the trace's pose at collided_at_s
  std::size_t k = 1;
  while (k + 1 < r.trace.size() && r.trace[k].t < s.collided_at_s) ++k;
  const TraceRow& a = r.trace[k - 1];
  const TraceRow& b = r.trace[k];
  const double u = (s.collided_at_s - a.t) / (b.t - a.t);
  const Pose q{a.pose.x + u * (b.pose.x - a.pose.x), a.pose.y + u * (b.pose.y - a.pose.y),
               a.pose.theta + u * (b.pose.theta - a.pose.theta)};
  double front = -1e9;
  for (const Point2& p : place(sc.footprint_polygon(), q)) front = std::max(front, p[0]);
  EXPECT_NEAR(front, 2.0, 1e-3) << "t = " << s.collided_at_s << " s, pose " << q.x << ", " << q.y
                                << ", " << q.theta;
  EXPECT_EQ(outcome_line(s).rfind("line: collided: the footprint met obstacles[0] at t = ", 0), 0u)
      << outcome_line(s);
}
