// ReplayGuard and its state file (docs/hardening.md, "Restarts"): the guard's rules, the file's
// round trip, a damaged or cut file refused with the fix named, a failed rewrite that keeps the
// guard in memory, and through LcmLink a command or a policy recorded before a rig restart refused
// after it.
#include "heave/rig/io/replay_guard.hpp"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>

#include "heave/auth/auth.hpp"
#include "heave/command_t.hpp"
#include "heave/common/waveform.hpp"
#include "heave/policy_t.hpp"
#include "heave/rig/io/lcm_link.hpp"

#include "rig_harness.hpp"

namespace heave::rig::io {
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
  EXPECT_EQ(g.check_command(1), std::nullopt);
  EXPECT_EQ(g.check_policy(7, 1), std::nullopt);
  EXPECT_TRUE(g.accept_policy(7, 3));  // before any CENTER/START: the first policy names the run
  EXPECT_EQ(g.check_policy(8, 1), std::nullopt) << "no run named yet: another run's policy goes on to the core";
  EXPECT_TRUE(g.accept_command(10, 5, false));  // e.g. a HEARTBEAT of run 5: names no run
  EXPECT_FALSE(g.has_run());
  EXPECT_NE(g.check_command(10).value_or("").find("replayed: command seq 10 is not above the last accepted seq 10"),
            std::string::npos);
  EXPECT_EQ(g.check_command(11), std::nullopt);
  EXPECT_NE(g.check_policy(7, 2).value_or("").find("replayed: seq 2 of run 7"), std::string::npos);
  EXPECT_EQ(g.check_policy(7, 4), std::nullopt);
  EXPECT_TRUE(g.accept_command(11, 7, true));  // CENTER of run 7
  EXPECT_NE(g.check_policy(8, 1).value_or("").find("run 8 is not the run 7 of the last accepted CENTER/START"),
            std::string::npos);
  EXPECT_EQ(g.check_policy(7, 4), std::nullopt);
}

TEST(ReplayGuard, StateFileRoundTripsAndAMissingFileIsAFirstStart) {
  TempDir d;
  const std::string f = d.file("guard");
  {
    ReplayGuard g(f);  // missing: empty guard, nothing written yet
    EXPECT_FALSE(g.has_command());
    EXPECT_FALSE(fs::exists(f));
    EXPECT_TRUE(g.accept_command(1765900000000000, 42, true));
    EXPECT_TRUE(g.accept_policy(42, 17));
  }
  ReplayGuard back(f);
  EXPECT_TRUE(back.has_command());
  EXPECT_EQ(back.command_seq(), 1765900000000000);
  EXPECT_TRUE(back.has_policy());
  EXPECT_EQ(back.policy_run(), 42);
  EXPECT_EQ(back.policy_seq(), 17);
  EXPECT_TRUE(back.has_run());
  EXPECT_EQ(back.run(), 42);
  EXPECT_NE(back.check_policy(42, 17), std::nullopt);
  EXPECT_EQ(std::distance(fs::directory_iterator(d.path), fs::directory_iterator()), 1)
      << "the temporary file is renamed over the state file, nothing left beside it";
  EXPECT_EQ(fs::status(f).permissions() & (fs::perms::group_all | fs::perms::others_all), fs::perms::none);
}

TEST(ReplayGuard, ADamagedStateFileIsRefusedNamingTheFileAndTheFix) {
  TempDir d;
  const std::string f = d.file("guard");
  const std::string good = "heave-replay-guard 1 0 -1 -1 1 1765900000000000 1 42\n";
  for (const std::string& text :
       {std::string(), std::string("garbage\n"), std::string("heave-replay-guard 2 0 -1 -1 1 5 0 -1\n"),
        std::string("heave-replay-guard 1 0 -1 -1 1 5\n"), std::string("heave-replay-guard 1 0 -1 -1 1 5 0 -1 extra\n"),
        std::string("heave-replay-guard 1 3 -1 -1 1 5 0 -1\n"), std::string("heave-replay-guard 1 0 -1 -1 x 5 0 -1\n"),
        good + "\n", good + "second line\n", std::string(300, '7') + "\n",
        good.substr(0, good.size() - 1),     // no newline: a write cut short...
        good.substr(0, good.size() - 2)}) {  // ...inside the last number: RUN 4 would parse
    write(f, text);
    const std::string msg = thrown_by(f);
    EXPECT_NE(msg.find(f), std::string::npos) << "for \"" << text << "\": " << msg;
    EXPECT_NE(msg.find("delete it"), std::string::npos) << msg;
  }
  write(f, good);
  EXPECT_EQ(thrown_by(f), "");
  EXPECT_EQ(ReplayGuard(f).command_seq(), 1765900000000000);
}

TEST(ReplayGuard, AFailedRewriteKeepsTheGuardInMemoryAndSaysWhy) {
  TempDir d;
  const std::string f = (d.path / "no-such-dir" / "guard").string();
  ReplayGuard g(f);
  EXPECT_FALSE(g.accept_command(5, 7, true));
  EXPECT_NE(g.save_error().find("no-such-dir/guard."), std::string::npos) << g.save_error();
  EXPECT_NE(g.check_command(5), std::nullopt) << "the refused write must not open the guard";
}

const heave::auth::Key& rig_key() {
  static const heave::auth::Key k = heave::auth::parse_key_hex(std::string(64, 'c'));
  return k;
}

template <class Msg>
std::vector<std::uint8_t> signed_bytes(Msg& m) {
  heave::auth::sign(m, rig_key());
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(m.getEncodedSize()));
  m.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  return bytes;
}

std::vector<std::uint8_t> signed_command(std::int8_t cmd, std::int64_t seq, std::int64_t run_id = 7) {
  C m{};
  m.utime = 1;
  m.run_id = run_id;
  m.seq = seq;
  m.command = cmd;
  return signed_bytes(m);
}

std::vector<std::uint8_t> signed_policy(std::int64_t run_id, std::int64_t seq) {
  heave::policy_t m{};
  m.utime = 1;
  m.run_id = run_id;
  m.seq = seq;
  m.period_s = 1.0;
  m.amplitude_m = 0.03;
  m.num_params = 5;
  const auto p = heave::Waveform::preset_params(heave::Preset::Sine);
  m.params.assign(p.begin(), p.end());
  return signed_bytes(m);
}

LcmLinkOptions options(const std::string& state_file) {
  LcmLinkOptions o;
  o.url = "memq://";
  o.key = rig_key();
  o.replay_guard = ReplayGuard(state_file);
  return o;
}

// Accepts CENTER seq 100 on one rig, then "restarts" it (a new core and link) and replays it.
// Returns the second link's decision on the replay; `fresh` is its decision on CENTER seq 101.
LinkDecision replay_after_restart(const std::string& state_file, LinkDecision& fresh) {
  const auto center = signed_command(C::CENTER, 100);
  {
    rig::test::Harness h;
    LcmLink link(h.core, options(state_file));
    h.ticks(2);
    EXPECT_TRUE(link.receive_command(center.data(), center.size()).accepted) << link.last_rejection();
  }
  rig::test::Harness h;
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

TEST(ReplayGuard, APolicyRecordedBeforeARigRestartIsRefusedAfterItWhateverItsRun) {
  TempDir d;
  const auto old_run = signed_policy(6, 1), current = signed_policy(7, 1);
  {
    rig::test::Harness h;
    LcmLink link(h.core, options(d.file("guard")));
    h.ticks(2);
    const auto centre6 = signed_command(C::CENTER, 100, 6), centre7 = signed_command(C::CENTER, 101, 7);
    EXPECT_TRUE(link.receive_command(centre6.data(), centre6.size()).accepted) << link.last_rejection();
    EXPECT_TRUE(link.receive_policy(old_run.data(), old_run.size()).accepted) << link.last_rejection();
    EXPECT_TRUE(link.receive_command(centre7.data(), centre7.size()).accepted) << link.last_rejection();
    EXPECT_TRUE(link.receive_policy(current.data(), current.size()).accepted) << link.last_rejection();
  }
  rig::test::Harness h;  // restarted: the core has no run, so without the guard it would take either
  LcmLink link(h.core, options(d.file("guard")));
  h.ticks(2);
  const LinkDecision a = link.receive_policy(old_run.data(), old_run.size());
  EXPECT_NE(a.reason.find("run 6 is not the run 7 of the last accepted CENTER/START"), std::string::npos) << a.reason;
  const LinkDecision b = link.receive_policy(current.data(), current.size());
  EXPECT_NE(b.reason.find("replayed: seq 1 of run 7"), std::string::npos) << b.reason;
  const auto next = signed_policy(7, 2);
  EXPECT_TRUE(link.receive_policy(next.data(), next.size()).accepted) << "the real host's next policy passes";
  EXPECT_EQ(link.counters().replayed, 2u);
}

TEST(ReplayGuard, TheLinkCountsAFailedRewriteAndKeepsAcceptingFreshCommands) {
  TempDir d;
  rig::test::Harness h;
  LcmLink link(h.core, options((d.path / "no-such-dir" / "guard").string()));
  h.ticks(2);
  const auto center = signed_command(C::CENTER, 100);
  EXPECT_TRUE(link.receive_command(center.data(), center.size()).accepted) << link.last_rejection();
  EXPECT_EQ(link.counters().replay_state_save_failures, 1u);
  EXPECT_FALSE(link.receive_command(center.data(), center.size()).accepted) << "the guard in memory still holds";
  const auto stop = signed_command(C::STOP, 101);
  link.receive_command(stop.data(), stop.size());
  EXPECT_EQ(link.counters().replay_state_save_failures, 2u);
}

TEST(ReplayGuard, NoLinkIsBuiltOnADamagedStateFileOrOnAStateFileWithoutAKey) {
  TempDir d;
  const std::string f = d.file("guard");
  write(f, "heave-replay-guard 1 0\n");
  rig::test::Harness h;
  EXPECT_THROW(LcmLink(h.core, options(f)), ReplayStateError);  // loading it, before the link
  LcmLinkOptions no_key = options(d.file("other"));
  no_key.key.reset();
  EXPECT_THROW(LcmLink(h.core, no_key), std::invalid_argument) << "a state file without a key is a setup error";
}

}  // namespace
}  // namespace heave::rig::io
