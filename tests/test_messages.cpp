// Messages of bad input (issue 29): bytes that would cut or garble a line are escaped, never
// dropped; a misspelt key is named (with the nearest valid key) before any "missing" message;
// the goal's off values survive a YAML 1.1 reader.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "nhtrack/core/error.hpp"
#include "nhtrack/io/scenario_io.hpp"
#include "test_util.hpp"

using namespace nhtrack;
namespace fs = std::filesystem;

namespace {

const std::string kStart =
    "name: t\n"
    "duration_s: 10\n"
    "initial_state: {x_m: 0, y_m: 0, theta_rad: 0, v_m_per_s: 0, w_rad_per_s: 0}\n";

// a fresh directory for files written by a test
fs::path scratch(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("nhtrack_messages_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string error_of_text(const std::string& text, const std::string& file = "s.yaml") {
  return test::invalid_input_of([&] { load_scenario_text(text, file, {}); });
}

}  // namespace

TEST(Messages, ControlBytesAreEscapedNotCut) {
  const InvalidInput e("t_s", std::string("0.5\0x", 5), "must be a number");
  EXPECT_EQ(std::string(e.what()), "t_s: 0.5\\x00x: must be a number");
  EXPECT_EQ(e.value(), std::string("0.5\0x", 5));  // the raw bytes are kept
  EXPECT_EQ(std::string(InvalidInput("a\nb", "\x1b[31m", "r\t").what()), "a\\x0ab: \\x1b[31m: r\\x09");
  EXPECT_EQ(std::string(InvalidInput("f", "\x7f", "r", {"x\x01.csv", 3, 4}).what()),
            "x\\x01.csv:3:4: f: \\x7f: r");
}

TEST(Messages, ValidUtf8IsKeptAndInvalidBytesAreEscaped) {
  // θ (2 bytes), ≤ (3 bytes), 𝜃 (4 bytes) stay; a lone continuation byte, a truncated lead,
  // an overlong form and a surrogate are escaped byte by byte
  EXPECT_EQ(std::string(InvalidInput("θ", "≤ 𝜃", "ok").what()), "θ: ≤ 𝜃: ok");
  EXPECT_EQ(std::string(InvalidInput("f", "\x80", "r").what()), "f: \\x80: r");
  EXPECT_EQ(std::string(InvalidInput("f", "a\xce", "r").what()), "f: a\\xce: r");
  EXPECT_EQ(std::string(InvalidInput("f", "\xc0\xaf", "r").what()), "f: \\xc0\\xaf: r");
  EXPECT_EQ(std::string(InvalidInput("f", "\xed\xa0\x80", "r").what()), "f: \\xed\\xa0\\x80: r");
  EXPECT_EQ(std::string(InvalidInput("f", "\xff\xfe", "r").what()), "f: \\xff\\xfe: r");
}

TEST(Messages, BinarySamplesFileGivesTheWholeMessage) {
  const fs::path d = scratch("binary");
  {
    std::ofstream f(d / "data.csv", std::ios::binary);
    const char bytes[] = {'\0', '\0', '\x01', '\x89', 'P', 'N', 'G', ',', '\x1a', '\n', '\0', '\0', '\r', 'I', 'H'};
    f.write(bytes, sizeof bytes);
  }
  const std::string msg =
      error_of_text(kStart + "reference: {type: samples, file: data.csv}\n", (d / "s.yaml").string());
  EXPECT_EQ(msg.find('\0'), std::string::npos);
  // the rule is there after the escaped header, whole
  EXPECT_EQ(msg.substr(msg.find("data.csv")),
            "data.csv:1:1: header: \\x00\\x00\\x01\\x89PNG: unknown column; the columns are t_s, x_m, "
            "y_m, theta_rad, v_m_per_s, w_rad_per_s (trace.csv's other columns are ignored)");
}

TEST(Messages, NulInsideANumberKeepsTheRule) {
  const fs::path d = scratch("nul");
  {
    std::ofstream f(d / "data.csv", std::ios::binary);
    f << "t_s,x_m,y_m\n0,0,0\n0.1,0.1,0\n0.2,0.2,0\n0.3,0.3,0\n0.4,0.4,0\n";
    f << std::string("0.5\0,0.5,0\n", 11);
  }
  const std::string msg =
      error_of_text(kStart + "reference: {type: samples, file: data.csv}\n", (d / "s.yaml").string());
  EXPECT_NE(msg.find("data.csv:7:1: t_s: 0.5\\x00: must be"), std::string::npos) << msg;
}

TEST(Messages, AMisspeltKeyIsNamedBeforeAMissingOne) {
  EXPECT_EQ(error_of_text("name: t\nduration_s: 10\nreference: {type: line}\n"
                          "initial_state: {x_mx: 0, y_m: 0, theta_rad: 0, v_m_per_s: 0, w_rad_per_s: 0}\n"),
            "s.yaml:4:17: initial_state.x_mx: x_mx: unknown key (did you mean 'x_m'?)");
  // a piece without its type, and one without its duration
  EXPECT_EQ(error_of_text(kStart + "reference: {type: piecewise, pieces: [{typ: line, duration_s: 1}, "
                                   "{type: hold}]}\n"),
            "s.yaml:4:40: reference.pieces[0].typ: typ: unknown key (did you mean 'type'?)");
  EXPECT_EQ(error_of_text(kStart + "reference: {type: piecewise, pieces: [{type: line, duraton_s: 1}, "
                                   "{type: hold}]}\n"),
            "s.yaml:4:52: reference.pieces[0].duraton_s: duraton_s: unknown key (did you mean "
            "'duration_s'?)");
  // a reference without its type
  EXPECT_EQ(error_of_text(kStart + "reference: {tpye: line}\n"),
            "s.yaml:4:13: reference.tpye: tpye: unknown key (did you mean 'type'?)");
  // a rectangle obstacle without its size
  EXPECT_EQ(error_of_text(kStart + "reference: {type: line}\nobstacles: [{center: [1, 1], sizes: [1, 1]}]\n"),
            "s.yaml:5:30: obstacles[0].sizes: sizes: unknown key (did you mean 'size'?)");
}

TEST(Messages, GoalOffIsReadFromFalseAndNullAndWrittenAsNull) {
  for (const char* off : {"off", "false", "null", "~", "", "False", "NULL"}) {
    const Scenario sc = load_scenario_text(
        kStart + "reference: {type: line}\ngoal: {corridor_m: " + off + ", max_swing_rad: " + off + "}\n",
        "s.yaml", {});
    EXPECT_TRUE(std::isnan(sc.goal.corridor_m)) << off;
    EXPECT_TRUE(std::isnan(sc.goal.max_swing_rad)) << off;
  }
  const Scenario sc = load_scenario_text(kStart + "reference: {type: line}\ngoal: {corridor_m: 0.05}\n",
                                         "s.yaml", {});
  EXPECT_DOUBLE_EQ(sc.goal.corridor_m, 0.05);
  const std::string yaml = scenario_to_yaml(sc);
  EXPECT_NE(yaml.find("corridor_m: 0.05"), std::string::npos);
  EXPECT_NE(yaml.find("max_swing_rad: ~"), std::string::npos) << yaml;
  EXPECT_EQ(yaml.find(": off"), std::string::npos) << yaml;
  // and `true` is not off: it is not a number either
  EXPECT_EQ(error_of_text(kStart + "reference: {type: line}\ngoal: {corridor_m: true}\n"),
            "s.yaml:5:20: goal.corridor_m: true: must be a number (digits, or a product/quotient with pi)");
}
