#include <gtest/gtest.h>

#include "nhtrack/core/error.hpp"
#include "nhtrack/io/scenario_io.hpp"
#include "nhtrack/sim/simulator.hpp"
#include "test_util.hpp"

using namespace nhtrack;

namespace {

const std::string kBase =
    "name: t\n"
    "duration_s: 10\n"
    "reference: {type: circle}\n"
    "initial_state: {x_m: 0, y_m: 0, theta_rad: 0, v_m_per_s: 0, w_rad_per_s: 0}\n";

std::string error_of(const std::string& text, std::vector<Override> ov = {}) {
  return test::invalid_input_of([&] { load_scenario_text(text, "s.yaml", ov); });
}

}  // namespace

TEST(ScenarioIo, UnknownKeySuggestsTheNearest) {
  EXPECT_EQ(error_of(kBase + "robot:\n  mass: 10\n"),
            "s.yaml:6:3: robot.mass: mass: unknown key (did you mean 'mass_kg'?)");
  EXPECT_EQ(error_of(kBase + "integrater: {}\n"),
            "s.yaml:5:1: integrater: integrater: unknown key (did you mean 'integrator'?)");
  EXPECT_EQ(error_of(kBase + "velocity_controller: {type: kanayama, k0_per_s: 1}\n"),
            "s.yaml:5:39: velocity_controller.k0_per_s: k0_per_s: unknown key (did you mean "
            "'kx_per_s'?)");
}

TEST(ScenarioIo, WrongTypeAndBadChoice) {
  EXPECT_EQ(error_of(kBase + "robot:\n  mass_kg: heavy\n"),
            "s.yaml:6:12: robot.mass_kg: heavy: must be a number (digits, or a product/quotient "
            "with pi)");
  EXPECT_EQ(error_of(kBase + "torque_controller: {adaptive: maybe}\n"),
            "s.yaml:5:31: torque_controller.adaptive: maybe: must be true or false");
  EXPECT_EQ(error_of(kBase + "integrator: {method: rk45}\n"),
            "s.yaml:5:22: integrator.method: rk45: must be one of auto, dopri5, dop853, rk4 (did you "
            "mean 'rk4'?)");
  EXPECT_EQ(error_of(kBase + "torque_controller: {kp: [10, 8, 3]}\n"),
            "s.yaml:5:25: torque_controller.kp: [10, 8, 3]: must have 2 entries (has 3)");
}

TEST(ScenarioIo, MissingRequiredFields) {
  EXPECT_EQ(error_of("name: t\nreference: {type: circle}\n"
                     "initial_state: {x_m: 0, y_m: 0, theta_rad: 0, v_m_per_s: 0, w_rad_per_s: 0}\n"),
            "s.yaml:1:1: duration_s: (missing): is required");
  EXPECT_EQ(error_of("name: t\nduration_s: 3\nreference: {type: circle}\n"
                     "initial_state: {x_m: 0, y_m: 0, theta_rad: 0, v_m_per_s: 0}\n"),
            "s.yaml:4:16: initial_state.w_rad_per_s: (missing): is required");
  EXPECT_EQ(error_of("name: t\nduration_s: 3\nreference: {a_m: 3}\n"
                     "initial_state: {x_m: 0, y_m: 0, theta_rad: 0, v_m_per_s: 0, w_rad_per_s: 0}\n"),
            "s.yaml:3:12: reference.type: (missing): is required");
  // a reference that is not a mapping (a subscript on a scalar threw yaml-cpp's BadSubscript
  // past the loader; found by fuzz_scenario in CI)
  const std::string state =
      "initial_state: {x_m: 0, y_m: 0, theta_rad: 0, v_m_per_s: 0, w_rad_per_s: 0}\n";
  EXPECT_EQ(error_of("duration_s: 3\nreference: circle\n" + state),
            "s.yaml:2:12: reference: circle: must be a mapping with a type key");
  EXPECT_EQ(error_of("duration_s: 3\nreference: [circle]\n" + state),
            "s.yaml:2:12: reference: [circle]: must be a mapping with a type key");
}

TEST(ScenarioIo, NonFiniteAndOutOfRangeNumbers) {
  EXPECT_EQ(error_of(kBase + "robot:\n  mass_kg: .nan\n"),
            "s.yaml:6:12: robot.mass_kg: nan: must be finite and > 0");
  EXPECT_EQ(error_of(kBase + "robot: {wheel_radius_m: -0.1}\n"),
            "s.yaml:5:25: robot.wheel_radius_m: -0.1: must be finite and > 0");
  EXPECT_EQ(error_of(kBase + "velocity_controller: {epsilon: 0.6}\n"),
            "s.yaml:5:32: velocity_controller.epsilon: 0.6: epsilon * (1 + gamma) = "
            "0.8999999999999999 must be < 8/9 so that alpha stays > 0");
  EXPECT_EQ(error_of(kBase + "velocity_controller: {k1_per_s: 0}\n"),
            "s.yaml:5:33: velocity_controller.k1_per_s: 0: must be finite and > 0");
  EXPECT_EQ(error_of("name: t\nduration_s: -1\nreference: {type: circle}\n"
                     "initial_state: {x_m: 0, y_m: 0, theta_rad: 0, v_m_per_s: 0, w_rad_per_s: 0}\n"),
            "s.yaml:2:13: duration_s: -1: must be finite and > 0");
  EXPECT_EQ(error_of(kBase + "torque_controller: {gamma: [1, -1]}\n"),
            "s.yaml:5:28: torque_controller.gamma: [[1, 0], [0, -1]]: must be positive definite "
            "(smallest eigenvalue -1)");
}

TEST(ScenarioIo, MalformedYamlAndDuplicates) {
  EXPECT_EQ(error_of("a: b: c\n"), "s.yaml:1:5: (document): a: b: c: malformed YAML: illegal map value");
  EXPECT_EQ(error_of(kBase + "duration_s: 4\n"), "s.yaml:5:1: duration_s: duration_s: duplicate key");
  EXPECT_EQ(error_of("[1, 2]\n"),
            "s.yaml:1:1: (top level): [1, 2]: must be a mapping of scenario keys");
}

TEST(ScenarioIo, MissingFileIsReported) {
  try {
    load_scenario_file("/nonexistent/x.yaml");
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_STREQ(e.what(),
                 "/nonexistent/x.yaml: scenario: /nonexistent/x.yaml: cannot read file (missing or "
                 "not a regular file)");
  }
}

TEST(ScenarioIo, OverridesApplyAfterTheFileAndNameTheirSource) {
  const Scenario sc = load_scenario_text(kBase + "robot: {mass_kg: 4}\n", "s.yaml",
                                         std::vector<Override>{{"robot.mass_kg", "12"},
                                                               {"torque_controller.kp", "[30, 7]"}});
  EXPECT_DOUBLE_EQ(sc.robot.mass_kg, 12.0);
  EXPECT_DOUBLE_EQ(sc.torque_controller.kp(0, 0), 30.0);
  EXPECT_DOUBLE_EQ(sc.torque_controller.kp(1, 1), 7.0);
  EXPECT_EQ(error_of(kBase, {{"robot.mass_kg", "-3"}}),
            "--set robot.mass_kg=-3: robot.mass_kg: -3: must be finite and > 0");
  EXPECT_EQ(error_of(kBase, {{"robot.mas_kg", "3"}}),
            "--set robot.mas_kg=3: robot.mas_kg: mas_kg: unknown key (did you mean 'mass_kg'?)");
  try {
    parse_override("robotmass");
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_STREQ(e.what(), "--set: robotmass: must have the form KEY=VALUE (e.g. robot.mass_kg=12)");
  }
}

TEST(ScenarioIo, PiExpressionsAndFractions) {
  const Scenario sc = load_scenario_text(
      "name: t\nduration_s: 10\nreference: {type: line, heading_rad: 3*pi/4}\n"
      "initial_state: {x_m: 0, y_m: 0, theta_rad: -pi, v_m_per_s: 0, w_rad_per_s: 0}\n"
      "velocity_controller: {epsilon: 1/3}\n",
      "s.yaml");
  EXPECT_DOUBLE_EQ(sc.reference.line.heading_rad, 3 * kPi / 4);
  EXPECT_DOUBLE_EQ(sc.initial_state.theta_rad, -kPi);
  EXPECT_DOUBLE_EQ(sc.velocity_controller.paper.epsilon, 1.0 / 3.0);
  EXPECT_EQ(error_of(kBase + "robot: {mass_kg: 2*}\n"),
            "s.yaml:5:18: robot.mass_kg: 2*: must be a number (digits, or a product/quotient with "
            "pi)");
}

TEST(ScenarioIo, ShowOutputIsAValidScenarioThatLoadsToTheSameOne) {
  std::vector<std::string> texts;
  for (const auto& n : builtin_scenario_names()) texts.push_back(scenario_to_yaml(test::builtin(n)));
  Scenario pw = test::builtin("circle");
  pw.reference.kind = ReferenceKind::kPiecewise;
  pw.reference.pieces = {{LinePrimitive{0, 0, 0, 1}, 3.0}, {TurnPrimitive{3, 0, 0, 0.5}, 2.0},
                         {HoldPrimitive{3, 0, 1.0}, 0.0}};
  pw.velocity_controller.kind = VelocityControllerKind::kKanayama;
  pw.torque_controller.model_friction = true;
  pw.torque_controller.theta_hat0 = Vec4(1, 2, 3, 4);
  pw.plant_mode = PlantMode::kKinematic;
  texts.push_back(scenario_to_yaml(pw));
  for (const auto& t : texts) {
    const Scenario back = load_scenario_text(t, "show.yaml");
    EXPECT_EQ(scenario_to_yaml(back), t);
  }
  // and it simulates identically
  const Scenario p = test::builtin("parallel");
  const Scenario q = load_scenario_text(scenario_to_yaml(p), "show.yaml");
  EXPECT_EQ(simulate(p, {false}).summary.final_state, simulate(q, {false}).summary.final_state);
}

TEST(ScenarioIo, ShippedScenariosMatchTheIssueTable) {
  struct Row {
    const char* name;
    double x, y, th, k0, k1, k2, k3, dur;
  };
  const Row rows[] = {{"line", 2, 0, kPi, 4, 4, 10, 8, 30},
                      {"garage", 17, 7, 0, 4, 4, 20, 10, 40},
                      {"parallel", 10, 8, kPi, 0.4, 1.5, 20, 5, 40},
                      {"circle", 0, 0, 0, 4, 4, 10, 8, 30},
                      {"regulation", 3, 2, 0, 4, 4, 10, 8, 30}};
  for (const Row& r : rows) {
    const Scenario sc = test::builtin(r.name);
    EXPECT_EQ(sc.name, r.name);
    EXPECT_DOUBLE_EQ(sc.initial_state.x_m, r.x);
    EXPECT_DOUBLE_EQ(sc.initial_state.y_m, r.y);
    EXPECT_DOUBLE_EQ(sc.initial_state.theta_rad, r.th);
    EXPECT_DOUBLE_EQ(sc.velocity_controller.paper.k0_per_s, r.k0);
    EXPECT_DOUBLE_EQ(sc.velocity_controller.paper.k1_per_s, r.k1);
    EXPECT_DOUBLE_EQ(sc.torque_controller.kp(0, 0), r.k2);
    EXPECT_DOUBLE_EQ(sc.torque_controller.kp(1, 1), r.k3);
    EXPECT_DOUBLE_EQ(sc.duration_s, r.dur);
    EXPECT_DOUBLE_EQ(sc.velocity_controller.paper.epsilon, 1.0 / 3.0);
    EXPECT_DOUBLE_EQ(sc.velocity_controller.paper.gamma, 0.5);
    EXPECT_DOUBLE_EQ(sc.robot.mass_kg, 10.0);
    EXPECT_DOUBLE_EQ(sc.robot.yaw_inertia_kg_m2, 5.0);
    EXPECT_EQ(sc.torque_controller.theta_hat0, Vec4::Zero());
    EXPECT_EQ(sc.torque_controller.tau_m_hat0, Vec4::Zero());
    EXPECT_TRUE(sc.disturbance.enabled);
  }
}
