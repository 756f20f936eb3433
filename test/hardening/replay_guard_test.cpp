// ReplayGuard and its state file (docs/hardening.md, "Limits"): the guard's rules, the file's round
// trip, a damaged file refused with the fix named, a failed rewrite that keeps the guard in memory,
// and through LcmLink a command recorded before a rig restart refused after it.
#include <gtest/gtest.h>
#include <heave/command_t.hpp>
#include <heave/common/auth.hpp>
#include <lcm/lcm-cpp.hpp>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "heave/rig/lcm_link.hpp"
#include "heave/rig/replay_guard.hpp"
#include "rig_harness.hpp"

namespace heave::rig {
namespace {

namespace fs = std::filesystem;
using C = heave::command_t;

struct TempDir {
  fs::path path;
  TempDir() {
    std::string templ = (fs::temp_directory_path() / "heave-replay-XXXXXX").string();
    if (::mkdtemp(templ.data()) == nullptr) throw std::runtime_error("mkdtemp");
    path = templ;
  }
  ~TempDir() { fs::remove_all(path); }
  std::string file(const char* name) const { return (path / name).string(); }
};

void write(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

std::string thrown_by(const std::string& path) {
  try {
    ReplayGuard g(path);
  } catch (const ReplayStateError& e) {
    return e.what();
  }
  return "";
}

TEST(ReplayGuard, RefusesSeqsNotAboveTheLastAccepted) {
  ReplayGuard g;
  EXPECT_EQ(g.check_command(1), "");
  EXPECT_EQ(g.check_policy(7, 1), "");
  EXPECT_TRUE(g.accept_command(10));
  EXPECT_TRUE(g.accept_policy(7, 3));
  EXPECT_NE(g.check_command(10).find("replayed: command seq 10 is not above the last accepted seq 10"), std::string::npos);
  EXPECT_EQ(g.check_command(11), "");
  EXPECT_NE(g.check_policy(7, 2).find("replayed: seq 2 of run 7"), std::string::npos);
  EXPECT_EQ(g.check_policy(7, 4), "");
  EXPECT_EQ(g.check_policy(8, 1), "") << "another run's policy goes on to the core's run check";
}

TEST(ReplayGuard, StateFileRoundTripsAndAMissingFileIsAFirstStart) {
  TempDir d;
  const std::string f = d.file("guard");
  {
    ReplayGuard g(f);  // missing: empty guard, nothing written yet
    EXPECT_FALSE(g.has_command());
    EXPECT_FALSE(fs::exists(f));
    EXPECT_TRUE(g.accept_command(1765900000000000));
    EXPECT_TRUE(g.accept_policy(42, 17));
  }
  ReplayGuard back(f);
  EXPECT_TRUE(back.has_command());
  EXPECT_EQ(back.command_seq(), 1765900000000000);
  EXPECT_TRUE(back.has_policy());
  EXPECT_EQ(back.policy_run(), 42);
  EXPECT_EQ(back.policy_seq(), 17);
  EXPECT_NE(back.check_policy(42, 17), "");
  EXPECT_FALSE(fs::exists(f + ".tmp")) << "the temporary file is renamed over the state file";
  EXPECT_EQ(fs::status(f).permissions() & (fs::perms::group_all | fs::perms::others_all), fs::perms::none);
}

TEST(ReplayGuard, ADamagedStateFileIsRefusedNamingTheFileAndTheFix) {
  TempDir d;
  const std::string f = d.file("guard");
  for (const char* text : {"", "garbage\n", "heave-replay-guard 2 0 -1 -1 1 5\n", "heave-replay-guard 1 0 -1 -1 1\n",
                           "heave-replay-guard 1 0 -1 -1 1 5 extra\n", "heave-replay-guard 1 3 -1 -1 1 5\n",
                           "heave-replay-guard 1 0 -1 -1 1 5\nsecond line\n"}) {
    write(f, text);
    const std::string msg = thrown_by(f);
    EXPECT_NE(msg.find(f), std::string::npos) << "for \"" << text << "\": " << msg;
    EXPECT_NE(msg.find("delete it"), std::string::npos) << msg;
  }
  write(f, "heave-replay-guard 1 0 -1 -1 1 5\n");
  EXPECT_EQ(thrown_by(f), "");
}

TEST(ReplayGuard, AFailedRewriteKeepsTheGuardInMemoryAndSaysWhy) {
  TempDir d;
  const std::string f = (d.path / "no-such-dir" / "guard").string();
  ReplayGuard g(f);
  EXPECT_FALSE(g.accept_command(5));
  EXPECT_NE(g.save_error().find("no-such-dir/guard.tmp"), std::string::npos) << g.save_error();
  EXPECT_NE(g.check_command(5), "") << "the refused write must not open the guard";
}

const heave::auth::Key& rig_key() {
  static const heave::auth::Key k = heave::auth::parse_key_hex(std::string(64, 'c'));
  return k;
}

std::vector<std::uint8_t> signed_command(std::int8_t cmd, std::int64_t seq) {
  C m{};
  m.utime = 1;
  m.run_id = 7;
  m.seq = seq;
  m.command = cmd;
  heave::auth::sign(m, rig_key());
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(m.getEncodedSize()));
  m.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  return bytes;
}

LcmLinkOptions options(const std::string& state_file) {
  LcmLinkOptions o;
  o.url = "memq://";
  o.key = rig_key();
  o.replay_state_file = state_file;
  return o;
}

// Accepts CENTER seq 100 on one rig, then "restarts" it (a new core and link) and replays it.
// Returns the second link's decision on the replay; `fresh` is its decision on CENTER seq 101.
LinkDecision replay_after_restart(const std::string& state_file, LinkDecision& fresh) {
  const auto center = signed_command(C::CENTER, 100);
  {
    test::Harness h;
    LcmLink link(h.core, options(state_file));
    h.ticks(2);
    EXPECT_TRUE(link.receive_command(center.data(), center.size()).accepted) << link.last_rejection();
  }
  test::Harness h;
  LcmLink link(h.core, options(state_file));
  h.ticks(2);
  const LinkDecision replay = link.receive_command(center.data(), center.size());
  const auto next = signed_command(C::CENTER, 101);
  fresh = link.receive_command(next.data(), next.size());
  return replay;
}

TEST(ReplayGuard, ACommandRecordedBeforeARigRestartIsRefusedAfterIt) {
  TempDir d;
  LinkDecision fresh;
  const LinkDecision replay = replay_after_restart(d.file("guard"), fresh);
  EXPECT_FALSE(replay.accepted);
  EXPECT_NE(replay.reason.find("replayed: command seq 100"), std::string::npos) << replay.reason;
  EXPECT_TRUE(fresh.accepted) << "the real host's next command must pass: " << fresh.reason;
  // Without a state file the guard starts empty after the restart: the replay gets through (the
  // limit the file closes).
  const LinkDecision in_memory = replay_after_restart("", fresh);
  EXPECT_TRUE(in_memory.accepted) << in_memory.reason;
}

TEST(ReplayGuard, TheLinkRefusesToStartOnADamagedStateFile) {
  TempDir d;
  const std::string f = d.file("guard");
  write(f, "heave-replay-guard 1 0\n");
  test::Harness h;
  EXPECT_THROW(LcmLink(h.core, options(f)), ReplayStateError);
  LcmLinkOptions no_key = options(d.file("other"));
  no_key.key.reset();
  EXPECT_THROW(LcmLink(h.core, no_key), std::invalid_argument) << "a state file without a key is a setup error";
}

}  // namespace
}  // namespace heave::rig
