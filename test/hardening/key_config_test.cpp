// Where the rig's key comes from: link.key_file in the rig config (relative to the config file),
// heave-rig refusing a key others may read before it opens anything, the loud warning without a
// key, and neither program ever printing key bytes. Also `heave learn --key-file`.
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "heave/rig/config.hpp"

namespace {

namespace fs = std::filesystem;
const std::string kKeyHex = "5ec2e7" + std::string(58, 'a');  // 32 bytes

std::string run(const std::string& cmd, int& exit_code) {
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  std::string out;
  std::array<char, 4096> buf;
  while (p != nullptr && std::fgets(buf.data(), static_cast<int>(buf.size()), p) != nullptr) out += buf.data();
  const int status = p == nullptr ? -1 : pclose(p);
  exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return out;
}

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::path(::testing::TempDir()) / (name + "-" + std::to_string(::getpid()));  // concurrent runs
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

fs::path write_key(const fs::path& dir, mode_t mode) {
  const fs::path k = dir / "rig.key";
  std::ofstream(k) << kKeyHex << "\n";
  ::chmod(k.c_str(), mode);
  return k;
}

TEST(RigKeyConfig, KeyFileIsReadFromTheLinkSectionRelativeToTheConfig) {
  const fs::path d = fresh_dir("key_cfg_rel");
  std::ofstream(d / "rig.toml") << "[link]\nkey_file = \"keys/rig.key\"\n";
  EXPECT_EQ(heave::rig::load_config((d / "rig.toml").string()).link.key_file, (d / "keys/rig.key").string());
  std::ofstream(d / "abs.toml") << "[link]\nkey_file = \"/etc/heave/rig.key\"\n";
  EXPECT_EQ(heave::rig::load_config((d / "abs.toml").string()).link.key_file, "/etc/heave/rig.key");
  EXPECT_EQ(heave::rig::parse_config("[link]\n").link.key_file, "") << "no key unless one is named";
}

TEST(RigKeyConfig, ANonStringKeyFileIsNamed) {
  try {
    heave::rig::parse_config("[link]\nkey_file = 42\n", "rig.toml");
    FAIL() << "accepted a number as a path";
  } catch (const heave::rig::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("link.key_file must be a string"), std::string::npos) << e.what();
  }
}

TEST(RigKeyConfig, UnsignedOperationIsOffUnlessTheLinkSectionSaysSo) {
  EXPECT_FALSE(heave::rig::parse_config("[link]\n").link.allow_unsigned);
  EXPECT_FALSE(heave::rig::load_config(HEAVE_RIG_CONFIG_FILE).link.allow_unsigned) << "the shipped config";
  EXPECT_TRUE(heave::rig::parse_config("[link]\nallow_unsigned = true\n").link.allow_unsigned);
  try {
    heave::rig::parse_config("[link]\nallow_unsigned = \"yes\"\n", "rig.toml");
    ADD_FAILURE() << "a string accepted as a boolean";
  } catch (const heave::rig::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("link.allow_unsigned"), std::string::npos) << e.what();
  }
}

TEST(HeaveRigKey, AKeyOthersMayReadStopsTheRigBeforeAnythingOpens) {
  const fs::path d = fresh_dir("key_cli_readable");
  write_key(d, 0644);
  std::ofstream(d / "rig.toml") << "[link]\nkey_file = \"rig.key\"\n";
  int code = -1;
  const std::string out = run(std::string(HEAVE_RIG_EXE) + " --config " + (d / "rig.toml").string() +
                                  " --bus inproc:key-test --lcm-url memq://",
                              code);
  EXPECT_EQ(code, 2) << out;
  EXPECT_NE(out.find("mode 0644"), std::string::npos) << out;
  EXPECT_NE(out.find("chmod 600"), std::string::npos) << out;
  EXPECT_EQ(out.find("bus inproc"), std::string::npos) << "stopped before opening the bus\n" << out;
  EXPECT_EQ(out.find(kKeyHex.substr(0, 16)), std::string::npos) << "key bytes printed\n" << out;
}

TEST(HeaveRigKey, AGoodKeyIsAnnouncedByFingerprintOnly) {
  const fs::path d = fresh_dir("key_cli_good");
  const fs::path k = write_key(d, 0600);
  int code = -1;
  // socketcan:<missing> fails right after the key is loaded, so the rig never ticks.
  const std::string out = run(
      std::string(HEAVE_RIG_EXE) + " --key-file " + k.string() + " --bus socketcan:heavekey0 --lcm-url memq://", code);
  EXPECT_EQ(code, 1) << out;
  EXPECT_NE(out.find("host link authenticated: HMAC-SHA256 key "), std::string::npos) << out;
  EXPECT_EQ(out.find("NO KEY"), std::string::npos) << out;
  EXPECT_EQ(out.find(kKeyHex.substr(0, 16)), std::string::npos) << "key bytes printed\n" << out;
}

TEST(HeaveRigKey, ADamagedReplayStateFileStopsTheRigBeforeTheBusOpens) {
  const fs::path d = fresh_dir("key_cli_replay");
  const fs::path k = write_key(d, 0600);
  std::ofstream(d / "guard") << "not a guard\n";
  int code = -1;
  // socketcan:<missing> would fail with exit 1 ("open_bus(...)") had the bus been opened first.
  const std::string out = run(std::string(HEAVE_RIG_EXE) + " --key-file " + k.string() + " --replay-state " +
                                  (d / "guard").string() + " --bus socketcan:heavekey3 --lcm-url memq://",
                              code);
  EXPECT_EQ(code, 2) << out;
  EXPECT_NE(out.find((d / "guard").string()), std::string::npos) << out;
  EXPECT_NE(out.find("delete it"), std::string::npos) << out;
  EXPECT_EQ(out.find("open_bus("), std::string::npos) << "stopped before opening the bus\n" << out;
  // Without a key the flag has nothing to guard: a note, and the rig carries on to the bus.
  const std::string no_key = run(std::string(HEAVE_RIG_EXE) + " --allow-unsigned --replay-state " +
                                     (d / "guard").string() + " --bus socketcan:heavekey2 --lcm-url memq://",
                                 code);
  EXPECT_EQ(code, 1) << no_key;
  EXPECT_NE(no_key.find("--replay-state ignored: no key"), std::string::npos) << no_key;
}

// Secure by default (docs/hardening.md): no key and no opt-in is a refusal before the bus opens.
TEST(HeaveRigKey, WithoutAKeyTheRigRefusesToStartUnlessUnsignedIsAllowed) {
  int code = -1;
  const std::string out = run(std::string(HEAVE_RIG_EXE) + " --bus socketcan:heavekey1 --lcm-url memq://", code);
  EXPECT_EQ(code, 2) << out;
  EXPECT_NE(out.find("refusing to start: no key configured"), std::string::npos) << out;
  for (const char* fix :
       {"link.key_file", "--key-file", "heave keygen", "link.allow_unsigned = true", "--allow-unsigned"})
    EXPECT_NE(out.find(fix), std::string::npos) << "the refusal names the way out '" << fix << "'\n" << out;
  EXPECT_EQ(out.find("socketcan:heavekey1"), std::string::npos) << "stopped before opening the bus\n" << out;
  // An empty key_file in the config is no key either.
  const fs::path d = fresh_dir("key_unsigned");
  std::ofstream(d / "rig.toml") << "[link]\nkey_file = \"\"\n";
  run(std::string(HEAVE_RIG_EXE) + " --config " + (d / "rig.toml").string() +
          " --bus socketcan:heavekey4 --lcm-url memq://",
      code);
  EXPECT_EQ(code, 2);
}

TEST(HeaveRigKey, UnsignedOnPurposeRunsAndSaysLoudlyThatItAcceptsUnsignedCommands) {
  const fs::path d = fresh_dir("key_optin");
  std::ofstream(d / "rig.toml") << "[link]\nallow_unsigned = true\n";
  for (const std::string& how : {std::string(" --allow-unsigned"), " --config " + (d / "rig.toml").string()}) {
    int code = -1;
    const std::string out =
        run(std::string(HEAVE_RIG_EXE) + how + " --bus socketcan:heavekey1 --lcm-url memq://", code);
    EXPECT_EQ(code, 1) << "past the key check, on to the bus (no AF_CAN here)\n" << out;
    EXPECT_NE(out.find("socketcan:heavekey1"), std::string::npos) << out;
    EXPECT_NE(out.find("WARNING: NO KEY CONFIGURED"), std::string::npos) << out;
    EXPECT_NE(out.find("ACCEPTS UNSIGNED POLICIES AND COMMANDS"), std::string::npos) << out;
  }
}

#ifdef HEAVE_EXE
TEST(HeaveLearnKey, AKeyOthersMayReadIsRefusedBeforeTheRunDirectoryIsMade) {
  const fs::path d = fresh_dir("key_learn");
  const fs::path k = write_key(d, 0640);
  int code = -1;
  const std::string out = run(std::string(HEAVE_EXE) + " learn --config " + HEAVE_LEARN_CONFIG + " --out " +
                                  (d / "run").string() + " --key-file " + k.string() + " --lcm-url memq://",
                              code);
  EXPECT_EQ(code, 2) << out;
  EXPECT_NE(out.find("mode 0640"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(d / "run")) << out;
  EXPECT_EQ(out.find(kKeyHex.substr(0, 16)), std::string::npos) << out;
}
#endif

}  // namespace
