// `heave simulate` without --prescribed: the plant and the firmware core in one process. The
// records come from the rig's own trials: one per flap, finite positive rewards, reproducible bits.
#include <array>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace {

std::string run(const std::string& args, int& status) {
  const std::string cmd = std::string(HEAVE_EXE) + " simulate " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  std::array<char, 4096> buf;
  while (p != nullptr && std::fgets(buf.data(), static_cast<int>(buf.size()), p) != nullptr) out += buf.data();
  status = p == nullptr ? -1 : pclose(p);
  return out;
}

std::vector<double> rewards(const std::string& out) {
  std::istringstream in(out);
  std::string line;
  std::getline(in, line);  // header
  std::vector<double> r;
  while (std::getline(in, line)) {
    std::istringstream f(line);
    int flap = 0;
    double reward = NAN;
    f >> flap >> reward;
    r.push_back(reward);
  }
  return r;
}

TEST(SimulateClosedLoop, RunsThroughTheFirmwareAndIsReproducible) {
  int status = 0;
  const std::string out = run("--preset triangle --flaps 4 --warmup 3 --noise 0", status);
  ASSERT_EQ(status, 0) << out;
  const auto r = rewards(out);
  ASSERT_EQ(r.size(), 4u) << out;
  for (double c : r) {
    EXPECT_TRUE(std::isfinite(c)) << out;
    EXPECT_GT(c, 0.0) << "the wing was kicked at START and swims: distance > 0\n" << out;
  }
  int status2 = 0;
  EXPECT_EQ(run("--preset triangle --flaps 4 --warmup 3 --noise 0", status2), out) << "same seed, same bits";
}

TEST(SimulateClosedLoop, APolicyTheRigRejectsIsAClearError) {
  int status = 0;
  // 0.05 m in 0.25 s: the reference's peak speed breaks the rig's limit, so the rig refuses it.
  const std::string out = run("--preset square --period 0.25 --amplitude 0.05 --flaps 1", status);
  EXPECT_NE(status, 0) << out;
  EXPECT_NE(out.find("rig rejects"), std::string::npos) << out;
}

}  // namespace
