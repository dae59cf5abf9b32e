// Cross-check against the independent SciPy implementation in bench/peer/ (DOP853), run live.
#include <gtest/gtest.h>

#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include "nhtrack/sim/simulator.hpp"
#include "test_util.hpp"

using namespace nhtrack;

namespace {
bool have_scipy() {
  return std::system("/usr/bin/python3 -c 'import scipy' > /dev/null 2>&1") == 0;
}
std::string run(const std::string& cmd) {
  std::string out;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return out;
  char buf[4096];
  while (std::fgets(buf, sizeof buf, p)) out += buf;
  ::pclose(p);
  return out;
}
}  // namespace

TEST(Peer, FinalStatesAgreeWithScipyTo1e6) {
  if (!have_scipy()) GTEST_SKIP() << "python3-scipy is not installed";
  const std::string script = std::string(NHTRACK_SOURCE_DIR) + "/bench/peer/closed_loop.py";
  const std::string out =
      run("/usr/bin/python3 " + script + " --scenario all --rtol 1e-10 --atol 1e-10");
  std::istringstream lines(out);
  std::string line;
  int checked = 0;
  while (std::getline(lines, line)) {
    if (line.empty()) continue;
    const auto j = nlohmann::json::parse(line);
    const std::string name = j["scenario"];
    Scenario sc = test::builtin(name);
    sc.integrator.rtol = sc.integrator.atol = 1e-10;
    const SimResult r = simulate(sc, {false});
    ASSERT_EQ(r.summary.status, Status::kOk);
    // peer layout: x, y, theta, v, w, M_hat, I_hat, tau_m_hat[0..2]
    const std::size_t map[10] = {0, 1, 2, 3, 4, 5, 6, 9, 10, 11};
    for (int i = 0; i < 10; ++i)
      EXPECT_NEAR(r.summary.final_state[map[i]], j["final_state"][i].get<double>(), 1e-6)
          << name << " " << state_name(map[i]);
    ++checked;
  }
  EXPECT_EQ(checked, 5) << out;
}
