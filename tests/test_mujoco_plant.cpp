#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "nhtrack/core/error.hpp"
#include "nhtrack/sim/mujoco_plant.hpp"

using namespace nhtrack;

namespace {

std::string shipped_model() { return std::string(NHTRACK_SOURCE_DIR) + "/models/diffdrive.xml"; }

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void replace_all(std::string& s, const std::string& from, const std::string& to) {
  for (size_t pos = s.find(from); pos != std::string::npos; pos = s.find(from, pos + to.size()))
    s.replace(pos, from.size(), to);
}

// a fresh directory for the files one test writes; removed at the end of the test
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::random_device rd;
    dir_ = std::filesystem::temp_directory_path() /
           ("nhtrack_mujoco_" + std::string(info->name()) + "_" + std::to_string(rd()));
    std::filesystem::create_directories(dir_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  std::string write(const std::string& name, const std::string& text) const {
    const std::string path = (dir_ / name).string();
    std::ofstream(path) << text;
    return path;
  }

 private:
  std::filesystem::path dir_;
};

// steps for a duration with constant inputs
void run(MujocoPlant& p, double seconds, const WheelTorques& tau, const Vec2& d = Vec2::Zero()) {
  const long n = std::lround(seconds / p.timestep_s());
  for (long i = 0; i < n; ++i) p.step(tau, d);
}

std::string message_of(const std::string& path, const MujocoNames& names = {}) {
  try {
    MujocoPlant p(path, names);
  } catch (const InvalidInput& e) {
    return e.what();
  }
  return "(no exception)";
}

}  // namespace

TEST(MujocoPlant, LoadsShippedModel) {
  MujocoPlant p(shipped_model());
  EXPECT_DOUBLE_EQ(p.timestep_s(), 0.001);
  EXPECT_DOUBLE_EQ(p.time_s(), 0.0);
  const Pose q = p.pose();
  EXPECT_DOUBLE_EQ(q.x, 0.0);
  EXPECT_DOUBLE_EQ(q.y, 0.0);
  EXPECT_DOUBLE_EQ(q.theta, 0.0);
  EXPECT_DOUBLE_EQ(p.height_m(), 0.1);
  EXPECT_FALSE(p.diverged());
}

TEST(MujocoPlant, EffectiveParamsMatchTheNotes) {
  const MujocoEffectiveParams e = MujocoPlant(shipped_model()).effective_params();
  EXPECT_NEAR(e.total_mass_kg, 10.0, 1e-9);
  EXPECT_NEAR(e.mass_kg, 10.5, 1e-6);               // 10 + 2 * 0.0025 / 0.1^2
  EXPECT_NEAR(e.yaw_inertia_kg_m2, 5.03125, 1e-6);  // 5 + 2 * 0.0025 * 0.25^2 / 0.1^2
  EXPECT_NEAR(e.wheel_radius_m, 0.1, 1e-12);        // collision cylinder, not the visual one
  EXPECT_NEAR(e.half_track_m, 0.25, 1e-12);
  EXPECT_DOUBLE_EQ(e.torque_limit_n_m.right_n_m, 3.0);
  EXPECT_DOUBLE_EQ(e.torque_limit_n_m.left_n_m, 3.0);
}

TEST(MujocoPlant, ResetSetsPoseAndVelocity) {
  MujocoPlant p(shipped_model());
  p.reset(1.5, -2.0, 2.5, 0.0, 0.0);
  Pose q = p.pose();
  EXPECT_DOUBLE_EQ(q.x, 1.5);
  EXPECT_DOUBLE_EQ(q.y, -2.0);
  EXPECT_DOUBLE_EQ(q.theta, 2.5);
  EXPECT_DOUBLE_EQ(p.time_s(), 0.0);
  EXPECT_DOUBLE_EQ(p.height_m(), 0.1);
  EXPECT_DOUBLE_EQ(p.max_tilt_rad(), 0.0);

  // the unwrapped heading comes back as given, also after a step with no input
  const double th = 2.5 + 4.0 * kPi;
  p.reset(0.0, 0.0, th, 0.0, 0.0);
  EXPECT_DOUBLE_EQ(p.pose().theta, th);
  p.step({}, Vec2::Zero());
  EXPECT_NEAR(p.pose().theta, th, 1e-9);
  p.reset(0.0, 0.0, -th, 0.0, 0.0);
  EXPECT_DOUBLE_EQ(p.pose().theta, -th);

  // moving start: velocities read back, wheels roll, so coasting keeps (v, w) and follows the arc
  p.reset(0.5, 0.5, 1.0, 1.0, 0.5);
  Velocity x2 = p.velocity();
  EXPECT_NEAR(x2.v, 1.0, 1e-12);
  EXPECT_NEAR(x2.w, 0.5, 1e-12);
  run(p, 0.5, {});
  x2 = p.velocity();
  EXPECT_NEAR(x2.v, 1.0, 0.01);
  EXPECT_NEAR(x2.w, 0.5, 0.01);
  q = p.pose();
  const double th1 = 1.0 + 0.5 * 0.5;
  EXPECT_NEAR(q.theta, th1, 0.01);
  EXPECT_NEAR(q.x, 0.5 + 2.0 * (std::sin(th1) - std::sin(1.0)), 0.01);
  EXPECT_NEAR(q.y, 0.5 - 2.0 * (std::cos(th1) - std::cos(1.0)), 0.01);
  EXPECT_LT(p.max_tilt_rad(), 0.01);
  EXPECT_FALSE(p.diverged());
}

TEST(MujocoPlant, TorqueSigns) {
  MujocoPlant p(shipped_model());
  p.reset(0.0, 0.0, 0.0, 0.0, 0.0);
  run(p, 0.3, {1.0, 1.0});
  EXPECT_GT(p.velocity().v, 0.3);
  EXPECT_NEAR(p.velocity().w, 0.0, 1e-6);
  EXPECT_GT(p.pose().x, 0.0);
  EXPECT_NEAR(p.pose().y, 0.0, 1e-6);

  p.reset(0.0, 0.0, 0.0, 0.0, 0.0);
  run(p, 0.3, {1.0, -1.0});  // right > left turns counter-clockwise
  EXPECT_GT(p.velocity().w, 0.2);
  EXPECT_GT(p.pose().theta, 0.0);
  EXPECT_NEAR(p.velocity().v, 0.0, 1e-3);

  p.reset(0.0, 0.0, 0.0, 0.0, 0.0);
  run(p, 0.3, {0.5, 1.5});
  EXPECT_LT(p.velocity().w, -0.1);
  EXPECT_GT(p.velocity().v, 0.3);
}

TEST(MujocoPlant, AccelerationsMatchTheReducedModel) {
  MujocoPlant p(shipped_model());
  const MujocoEffectiveParams e = p.effective_params();
  const double r = e.wheel_radius_m, big_r = e.half_track_m;

  const WheelTorques fwd{1.2, 0.8};
  p.reset(0.0, 0.0, 0.7, 0.0, 0.0);
  run(p, 0.2, fwd);
  const double a_pred = (fwd.right_n_m + fwd.left_n_m) / r / e.mass_kg;
  EXPECT_NEAR(p.velocity().v / 0.2, a_pred, 0.02 * a_pred);

  const WheelTorques turn{1.0, -1.0};
  p.reset(0.0, 0.0, -0.3, 0.0, 0.0);
  run(p, 0.2, turn);
  const double alpha_pred = big_r * (turn.right_n_m - turn.left_n_m) / r / e.yaw_inertia_kg_m2;
  EXPECT_NEAR(p.velocity().w / 0.2, alpha_pred, 0.05 * alpha_pred);
}

TEST(MujocoPlant, DisturbanceForceAlongHeadingAndTorqueAboutZ) {
  MujocoPlant p(shipped_model());
  const MujocoEffectiveParams e = p.effective_params();

  const double th = 2.0;
  p.reset(1.0, 1.0, th, 0.0, 0.0);
  run(p, 0.2, {}, Vec2(10.0, 0.0));
  EXPECT_NEAR(p.velocity().v / 0.2, 10.0 / e.mass_kg, 0.02 * 10.0 / e.mass_kg);
  EXPECT_NEAR(p.velocity().w, 0.0, 1e-6);
  const Pose q = p.pose();
  const double dx = q.x - 1.0, dy = q.y - 1.0;
  EXPECT_GT(std::hypot(dx, dy), 0.015);
  EXPECT_NEAR(std::atan2(dy, dx), th, 1e-3);  // moved along the heading

  p.reset(0.0, 0.0, th, 0.0, 0.0);
  run(p, 0.2, {}, Vec2(0.0, 2.0));
  EXPECT_NEAR(p.velocity().w / 0.2, 2.0 / e.yaw_inertia_kg_m2, 0.05 * 2.0 / e.yaw_inertia_kg_m2);
  EXPECT_GT(p.pose().theta, th);
  EXPECT_NEAR(p.velocity().v, 0.0, 1e-3);
}

TEST(MujocoPlant, HeadingUnwrapsOverSeveralTurns) {
  MujocoPlant p(shipped_model());
  for (const double sign : {1.0, -1.0}) {
    p.reset(0.0, 0.0, -1.0, 0.0, 0.0);
    double prev = p.pose().theta, max_jump = 0.0, integral = prev;
    const long n = std::lround(5.0 / p.timestep_s());
    for (long i = 0; i < n; ++i) {
      p.step({2.0 * sign, -2.0 * sign}, Vec2::Zero());
      const double th = p.pose().theta;
      max_jump = std::max(max_jump, std::abs(th - prev));
      prev = th;
      integral += p.velocity().w * p.timestep_s();
    }
    EXPECT_LT(max_jump, 0.1);
    EXPECT_GT(sign * (prev + 1.0), 3.0 * 2.0 * kPi);  // at least three full turns
    EXPECT_NEAR(prev, integral, 0.05 * std::abs(prev + 1.0));
    EXPECT_LT(p.max_tilt_rad(), 0.05);
    EXPECT_FALSE(p.diverged());
  }
}

TEST(MujocoPlant, UserModelWithOtherNames) {
  TempDir tmp;
  std::string xml = read_text(shipped_model());
  replace_all(xml, "name=\"chassis\"", "name=\"base\"");
  replace_all(xml, "name=\"right_motor\"", "name=\"rwheel_act\"");
  replace_all(xml, "name=\"left_motor\"", "name=\"lwheel_act\"");
  const std::string path = tmp.write("renamed.xml", xml);

  MujocoNames names;
  names.chassis_body = "base";
  names.right_actuator = "rwheel_act";
  names.left_actuator = "lwheel_act";
  MujocoPlant p(path, names);
  EXPECT_NEAR(p.effective_params().mass_kg, 10.5, 1e-6);
  EXPECT_NEAR(p.effective_params().yaw_inertia_kg_m2, 5.03125, 1e-6);
  p.reset(0.0, 0.0, 0.0, 0.0, 0.0);
  run(p, 0.2, {1.0, -1.0});
  EXPECT_GT(p.velocity().w, 0.1);

  // the default names are not in this file
  EXPECT_STREQ(message_of(path).c_str(),
               ("plant.chassis_body: chassis: no body named 'chassis' in " + path +
                "; available: world, base, left_wheel, right_wheel")
                   .c_str());
}

TEST(MujocoPlant, MissingNamesGiveExactMessages) {
  const std::string path = shipped_model();
  MujocoNames names;
  names.chassis_body = "base";
  EXPECT_STREQ(message_of(path, names).c_str(),
               ("plant.chassis_body: base: no body named 'base' in " + path +
                "; available: world, chassis, left_wheel, right_wheel")
                   .c_str());
  names = {};
  names.right_actuator = "rwheel_act";
  EXPECT_STREQ(message_of(path, names).c_str(),
               ("plant.right_actuator: rwheel_act: no actuator named 'rwheel_act' in " + path +
                "; available: right_motor, left_motor")
                   .c_str());
  names = {};
  names.left_actuator = "lwheel_act";
  EXPECT_STREQ(message_of(path, names).c_str(),
               ("plant.left_actuator: lwheel_act: no actuator named 'lwheel_act' in " + path +
                "; available: right_motor, left_motor")
                   .c_str());
  names = {};
  names.left_actuator = "right_motor";
  EXPECT_STREQ(message_of(path, names).c_str(),
               "plant.left_actuator: right_motor: must name a different actuator than "
               "plant.right_actuator");
}

TEST(MujocoPlant, ChassisWithoutFreeJointIsRejected) {
  TempDir tmp;
  std::string xml = read_text(shipped_model());
  replace_all(xml, "<freejoint name=\"chassis_root\"/>", "");
  const std::string path = tmp.write("welded.xml", xml);
  try {
    MujocoPlant p(path);
    FAIL() << "no exception";
  } catch (const InvalidInput& e) {
    EXPECT_EQ(e.field(), "plant.chassis_body");
    EXPECT_EQ(e.value(), "chassis");
    EXPECT_NE(e.rule().find("<freejoint/>"), std::string::npos) << e.what();
  }

  // a wheel body name is a body, but not one with a free joint
  MujocoNames names;
  names.chassis_body = "left_wheel";
  try {
    MujocoPlant p(shipped_model(), names);
    FAIL() << "no exception";
  } catch (const InvalidInput& e) {
    EXPECT_EQ(e.field(), "plant.chassis_body");
    EXPECT_EQ(e.value(), "left_wheel");
  }
}

TEST(MujocoPlant, BrokenModelsGiveMujocosErrorText) {
  TempDir tmp;
  const std::string bad_xml =
      tmp.write("bad.xml", "<mujoco><worldbody><body></worldbody></mujoco>");
  try {
    MujocoPlant p(bad_xml);
    FAIL() << "no exception";
  } catch (const InvalidInput& e) {
    EXPECT_EQ(e.field(), "plant.model");
    EXPECT_EQ(e.value(), bad_xml);
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("plant.model: " + bad_xml + ": MuJoCo could not load the model: ", 0), 0u)
        << what;
    EXPECT_NE(what.find("XML_ERROR_MISMATCHED_ELEMENT"), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }

  const std::string missing = tmp.write("unused.txt", "") + ".does_not_exist.xml";
  try {
    MujocoPlant p(missing);
    FAIL() << "no exception";
  } catch (const InvalidInput& e) {
    EXPECT_EQ(e.field(), "plant.model");
    EXPECT_EQ(e.value(), missing);
    EXPECT_NE(std::string(e.what()).find("XML_ERROR_FILE_NOT_FOUND"), std::string::npos)
        << e.what();
  }

  // well-formed XML that the MJCF compiler rejects
  std::string xml = read_text(shipped_model());
  replace_all(xml, "<freejoint name=\"chassis_root\"/>",
              "<freejoint name=\"chassis_root\" bogus=\"1\"/>");
  const std::string schema = tmp.write("schema.xml", xml);
  try {
    MujocoPlant p(schema);
    FAIL() << "no exception";
  } catch (const InvalidInput& e) {
    EXPECT_EQ(e.field(), "plant.model");
    EXPECT_NE(std::string(e.what()).find("Schema violation"), std::string::npos) << e.what();
  }
}

TEST(MujocoPlant, NonFiniteTorqueIsFlagged) {
  MujocoPlant p(shipped_model());
  p.reset(0.0, 0.0, 0.0, 0.0, 0.0);
  // keep MuJoCo's warning off stdout and out of MUJOCO_LOG.TXT (single-threaded here)
  static int warnings = 0;
  warnings = 0;
  void (*saved)(const char*) = mju_user_warning;
  mju_user_warning = [](const char*) { ++warnings; };
  p.step({std::nan(""), 0.0}, Vec2::Zero());
  mju_user_warning = saved;
  EXPECT_EQ(warnings, 1);
  EXPECT_TRUE(p.diverged());
  p.reset(0.0, 0.0, 0.0, 0.0, 0.0);
  EXPECT_FALSE(p.diverged());
  EXPECT_THROW(p.reset(std::nan(""), 0.0, 0.0, 0.0, 0.0), InvalidInput);
}

TEST(MujocoPlant, MujocoErrorInStepThrowsAndNeedsReset) {
  // a stack too small for the contacts: loads, falls from 0.3 m, overflows at touchdown
  TempDir tmp;
  std::string xml = read_text(shipped_model());
  replace_all(xml, "<size njmax=\"200\" nconmax=\"50\"/>",
              "<size njmax=\"200\" nconmax=\"50\" nstack=\"250\"/>");
  replace_all(xml, "<body name=\"chassis\" pos=\"0 0 0.1\">",
              "<body name=\"chassis\" pos=\"0 0 0.3\">");
  MujocoPlant p(tmp.write("small_stack.xml", xml));
  p.reset(0.0, 0.0, 0.0, 0.0, 0.0);
  try {
    run(p, 1.0, {});
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("MuJoCo error: Stack overflow"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(p.step({}, Vec2::Zero()), std::logic_error);
  p.reset(0.0, 0.0, 0.0, 0.0, 0.0);
  run(p, 0.1, {});  // still in the air
  EXPECT_LT(p.height_m(), 0.3);
}

TEST(MujocoPlant, MovesKeepTheState) {
  MujocoPlant a(shipped_model());
  a.reset(0.0, 0.0, 1.0, 0.5, 0.0);
  run(a, 0.1, {1.0, 1.0});
  const Pose qa = a.pose();
  MujocoPlant b(std::move(a));
  EXPECT_DOUBLE_EQ(b.pose().x, qa.x);
  EXPECT_DOUBLE_EQ(b.pose().theta, qa.theta);
  MujocoPlant c(shipped_model());
  c = std::move(b);
  EXPECT_DOUBLE_EQ(c.pose().y, qa.y);
  run(c, 0.1, {1.0, 1.0});
  EXPECT_GT(c.pose().x, qa.x);
}

TEST(MujocoPlant, ParallelPlantsAreIndependentAndDeterministic) {
  TempDir tmp;
  const std::string bad = tmp.write("bad.xml", "<mujoco><worldbody>");
  constexpr int kThreads = 4;
  std::vector<Pose> end(kThreads);
  std::vector<int> errors(kThreads, 0);
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      for (int rep = 0; rep < 3; ++rep) {
        try {
          MujocoPlant broken(bad);
        } catch (const InvalidInput&) {
          ++errors[t];
        }
        MujocoPlant p(shipped_model());
        p.reset(0.0, 0.0, 0.0, 0.0, 0.0);
        run(p, 0.5, {1.0, 0.5});
        end[t] = p.pose();
      }
    });
  }
  for (auto& th : threads) th.join();
  for (int t = 0; t < kThreads; ++t) {
    EXPECT_EQ(errors[t], 3);
    EXPECT_EQ(end[t].x, end[0].x);
    EXPECT_EQ(end[t].y, end[0].y);
    EXPECT_EQ(end[t].theta, end[0].theta);
  }
  EXPECT_GT(end[0].x, 0.0);
  EXPECT_GT(end[0].theta, 0.0);
}

// The second robot, models/tug.xml: its reduced-model parameters, derived by hand from the XML
// (chassis 22 kg with its CoM 5 cm ahead of the axle, wheels 1 kg, armature 0.002 kg m^2).
TEST(MujocoPlant, TugEffectiveParamsMatchTheHandDerivation) {
  const std::string path = std::string(NHTRACK_SOURCE_DIR) + "/models/tug.xml";
  const MujocoNames names{"tug_base", "tug_drive_right", "tug_drive_left"};
  MujocoPlant p(path, names);
  const MujocoEffectiveParams e = p.effective_params();
  const double m_chassis = 22.0, m_wheel = 1.0, d = 0.05, r = 0.1, big_r = 0.25;
  const double i_axis = 0.5 * m_wheel * r * r + 0.002;                   // spin + armature
  const double i_diam = m_wheel * (3 * r * r + 0.05 * 0.05) / 12.0;      // about a diameter
  const double i_z = 1.03125 + m_chassis * d * d + 2 * (i_diam + m_wheel * big_r * big_r);
  EXPECT_NEAR(e.total_mass_kg, 24.0, 1e-9);
  EXPECT_NEAR(e.mass_kg, 24.0 + 2 * i_axis / (r * r), 1e-6);                    // 25.4
  EXPECT_NEAR(e.yaw_inertia_kg_m2, i_z + 2 * i_axis * big_r * big_r / (r * r), 1e-6);  // 1.30417
  EXPECT_NEAR(e.mass_kg, 25.4, 1e-6);
  EXPECT_NEAR(e.yaw_inertia_kg_m2, 1.3041666667, 1e-6);
  EXPECT_NEAR(e.wheel_radius_m, 0.1, 1e-12);
  EXPECT_NEAR(e.half_track_m, 0.25, 1e-12);
  EXPECT_DOUBLE_EQ(e.torque_limit_n_m.right_n_m, 6.0);
  EXPECT_DOUBLE_EQ(e.torque_limit_n_m.left_n_m, 6.0);
  // the shipped names are not in this file
  EXPECT_THROW(MujocoPlant{path}, InvalidInput);
  // rests level on its casters despite the CoM offset
  p.reset(0.0, 0.0, 0.0, 0.0, 0.0);
  run(p, 1.0, {0.0, 0.0});
  EXPECT_LT(p.max_tilt_rad(), 0.01);
  EXPECT_LT(std::abs(p.velocity().v), 1e-3);
  // asymmetric damping: the same torque on both wheels turns it towards the draggier left wheel
  run(p, 1.0, {2.0, 2.0});
  EXPECT_GT(p.velocity().v, 0.1);
  EXPECT_GT(p.velocity().w, 0.0);
  EXPECT_FALSE(p.diverged());
}

// The actuator keys mean the same on both plants: viscous wheel friction b gives the steady
// speed v = tau r / b of the reduced model; Coulomb friction c holds the robot below breakaway
// and moves it above (MuJoCo's frictionloss is a soft constraint: creep is bounded, not zero).
TEST(MujocoPlant, WheelFrictionKeysMatchTheReducedModel) {
  MujocoPlant plant(shipped_model());
  const MujocoEffectiveParams e = plant.effective_params();
  const double b = 0.05, tau = 0.1;
  plant.add_wheel_friction(0.0, b);
  plant.reset(0, 0, 0, 0, 0);
  const int n = static_cast<int>(20.0 / plant.timestep_s());
  for (int i = 0; i < n; ++i) plant.step({tau, tau}, Vec2::Zero());
  const double v_ideal = tau * e.wheel_radius_m / b;  // 0.2 m/s
  EXPECT_NEAR(plant.velocity().v, v_ideal, 0.05 * v_ideal);
  // encoders read the hinges: forward rolling is positive on both wheels
  const Vec2 phi = plant.wheel_angles();
  EXPECT_GT(phi(0), 0.0);
  EXPECT_NEAR(phi(0), phi(1), 1e-3 * std::abs(phi(0)));
  EXPECT_NEAR(phi(0) * e.wheel_radius_m, plant.pose().x, 0.02 * plant.pose().x);

  MujocoPlant dry(shipped_model());
  dry.add_wheel_friction(0.2, 0.0);
  dry.reset(0, 0, 0, 0, 0);
  for (int i = 0; i < static_cast<int>(2.0 / dry.timestep_s()); ++i) dry.step({0.15, 0.15}, Vec2::Zero());
  // below breakaway: held, to MuJoCo's soft constraint: 1.25 cm creep over 2 s at 0.75 x the
  // breakaway torque was measured, against 0.57 m without friction (docs/sensing.md)
  const double free_x = 0.5 * 2.0 * 0.15 / (e.wheel_radius_m * e.mass_kg) * 4.0;
  EXPECT_LT(std::abs(dry.pose().x), 0.05 * free_x);
  MujocoPlant slip(shipped_model());
  slip.add_wheel_friction(0.2, 0.0);
  slip.reset(0, 0, 0, 0, 0);
  for (int i = 0; i < static_cast<int>(2.0 / slip.timestep_s()); ++i) slip.step({0.3, 0.3}, Vec2::Zero());
  // above: M v' = 2 (tau - c) / r, within 10 % (contacts, casters)
  const double v_above = 2.0 * (0.3 - 0.2) / (e.wheel_radius_m * e.mass_kg) * 2.0;
  EXPECT_NEAR(slip.velocity().v, v_above, 0.1 * v_above);
  EXPECT_THROW(slip.add_wheel_friction(-1.0, 0.0), InvalidInput);
}
