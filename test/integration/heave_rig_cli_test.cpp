// heave-rig's command line: --help, a bad config stops it before anything moves (naming the key
// and the allowed range), a missing AF_CAN is explained, and wrong flag combinations are refused.
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

namespace {

std::string run(const std::string& args, int& exit_code) {
  const std::string cmd = std::string(HEAVE_RIG_EXE) + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  std::array<char, 4096> buf;
  while (p != nullptr && std::fgets(buf.data(), static_cast<int>(buf.size()), p) != nullptr) out += buf.data();
  const int status = p == nullptr ? -1 : pclose(p);
  exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return out;
}

TEST(HeaveRigCli, HelpNamesEveryOption) {
  int code = -1;
  const std::string out = run("--help", code);
  EXPECT_EQ(code, 0);
  for (const char* opt : {"--config", "--bus", "--lcm-url", "--clock", "--wait-policy", "--jitter-soak"})
    EXPECT_NE(out.find(opt), std::string::npos) << opt;
}

TEST(HeaveRigCli, BadConfigStopsBeforeAnythingMovesNamingKeyAndRange) {
  const std::string path = ::testing::TempDir() + "heave_rig_bad.toml";
  std::ofstream(path) << "[control]\nkp_Nm_per_m = -5.0\n";
  int code = -1;
  // inproc: nobody is there; if the config were accepted the rig would tick until SIGTERM.
  const std::string out = run("--config " + path + " --bus inproc:cli-test --lcm-url memq://", code);
  EXPECT_EQ(code, 2) << out;
  EXPECT_NE(out.find("control.kp_Nm_per_m"), std::string::npos) << out;
  EXPECT_NE(out.find("range"), std::string::npos) << out;
  EXPECT_EQ(out.find("bus inproc"), std::string::npos) << "stopped before opening anything\n" << out;
}

TEST(HeaveRigCli, SocketCanWithoutKernelSupportIsExplained) {
  int code = -1;
  const std::string out = run("--allow-unsigned --bus socketcan:heavecli0 --lcm-url memq://", code);
  EXPECT_EQ(code, 1) << out;
  EXPECT_NE(out.find("socketcan:heavecli0"), std::string::npos) << out;
}

TEST(HeaveRigCli, WaitPolicyNeedsLockstep) {
  int code = -1;
  const std::string out = run("--wait-policy --bus inproc:cli-test2 --lcm-url memq://", code);
  EXPECT_EQ(code, 2) << out;
  EXPECT_NE(out.find("--clock lockstep"), std::string::npos) << out;
}

TEST(HeaveRigCli, WaitPolicyTimeoutNeedsWaitPolicyAndARange) {
  int code = -1;
  std::string out = run("--wait-policy-timeout 2 --clock lockstep --bus inproc:cli-test3 --lcm-url memq://", code);
  EXPECT_EQ(code, 2) << out;
  EXPECT_NE(out.find("only with --wait-policy"), std::string::npos) << out;
  out = run("--wait-policy --wait-policy-timeout 0 --clock lockstep --bus inproc:cli-test4 --lcm-url memq://", code);
  EXPECT_NE(code, 0) << out;
  EXPECT_NE(out.find("wait-policy-timeout"), std::string::npos) << out;
  EXPECT_EQ(out.find("bus inproc"), std::string::npos) << "stopped before opening anything\n" << out;
}

}  // namespace
