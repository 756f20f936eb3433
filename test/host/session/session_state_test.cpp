// Checkpoint and resume: a session killed mid-run continues from its run directory with no flap
// lost or counted twice, including a flap that reached the log but not the checkpoint.
#include <unistd.h>

#include <deque>
#include <fstream>
#include <set>
#include <sstream>

#include <gtest/gtest.h>

#include "fake_rig.hpp"

namespace heave::session {
namespace {
namespace fs = std::filesystem;
using testing::FakeRig;

fs::path fresh_dir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("heave_resume_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  return p;
}

std::vector<std::vector<std::string>> read_csv(const fs::path& p) {
  std::ifstream in(p);
  std::string line;
  std::vector<std::vector<std::string>> rows;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) cells.push_back(cell);
    rows.push_back(cells);
  }
  return rows;
}

// Runs `periods` rig periods of an already started session.
void run_periods(Session& s, FakeRig& rig, int periods, double& t) {
  for (int i = 0; i < periods && !s.finished(); ++i) {
    s.on_status(rig.status(), t);
    s.poll(t);
    for (int k = 0; k < 2; ++k) s.on_status(rig.status(), t);
    if (auto tr = rig.period()) s.on_trial(*tr, t);
    t += rig.state() == heave::status_t::RUNNING ? 1.0 : 0.1;
  }
}

// Antithetic too: the kill at flap 30 leaves a pair's mirror in flight, its partner already told.
class SessionResumeByBaseline : public ::testing::TestWithParam<const char*> {};

TEST_P(SessionResumeByBaseline, AKilledRunCarriesOnWithNoFlapLostOrCountedTwice) {
  const fs::path d = fresh_dir(std::string("kill_") + GetParam());
  LearnConfig c;
  c.learner.baseline = GetParam();
  c.run_id = 31;
  c.priming.max_flaps = 0;  // resume with priming: session_priming_test.cpp
  c.stop.max_flaps = 60;
  std::int64_t last_seq_before = 0;
  {
    auto dir = RunDirectory::create(d, c);
    FakeRig rig;
    Session s(c, dir.get(), rig);
    double t = 0.0;
    s.start(t);
    for (int guard = 0; guard < 100 && s.progress().flaps < 30; ++guard) run_periods(s, rig, 1, t);
    ASSERT_EQ(s.phase(), Session::Phase::Running);
    ASSERT_EQ(s.progress().flaps, 30);
    // The host dies after the rig's next flap reached the log but before the session used it.
    auto tr = rig.period();
    ASSERT_TRUE(tr);
    dir->log_trial(*tr);
    last_seq_before = tr->policy_seq;
  }  // killed: no STOP, no final checkpoint
  auto dir = RunDirectory::open_existing(d);
  FakeRig rig2;
  rig2.utime_base = 1000000000;
  rig2.fault_now();  // the rig's host-link watchdog fired meanwhile
  auto s = Session::resume(*dir, rig2);
  EXPECT_EQ(s->progress().flaps, 31) << "the logged flap was absorbed on resume";
  EXPECT_EQ(s->progress().trials, 31);
  testing::drive(*s, rig2);
  ASSERT_EQ(s->phase(), Session::Phase::Done) << s->outcome();
  EXPECT_EQ(std::count(rig2.commands.begin(), rig2.commands.end(), std::int8_t{heave::command_t::CLEAR_FAULT}), 1);
  EXPECT_EQ(s->progress().flaps, 60);
  EXPECT_GT(rig2.sent_seqs.front(), last_seq_before) << "policy seqs keep increasing in the run";

  // Every flap in the log appears once in flaps.csv; trials.csv counts 1..N without a gap or repeat.
  const auto events = RunDirectory::read_log(d / RunDirectory::kLogFile);
  std::set<std::int64_t> utimes;
  long trials_in_log = 0;
  for (const auto& e : events)
    if (e.kind == LoggedEvent::Kind::Trial) {
      ++trials_in_log;
      EXPECT_TRUE(utimes.insert(e.trial.utime).second) << "flap logged twice";
    }
  EXPECT_EQ(trials_in_log, 60);
  const auto flaps = read_csv(d / RunDirectory::kFlapsCsv);
  ASSERT_EQ(static_cast<long>(flaps.size()), trials_in_log);
  for (std::size_t i = 0; i < flaps.size(); ++i) EXPECT_EQ(flaps[i][0], std::to_string(i + 1));
  const auto trials = read_csv(d / RunDirectory::kTrialsCsv);
  ASSERT_EQ(static_cast<std::int64_t>(trials.size()), s->progress().trials);
  for (std::size_t i = 0; i < trials.size(); ++i) EXPECT_EQ(trials[i][0], std::to_string(i + 1));
  EXPECT_EQ(static_cast<std::int64_t>(s->learner().tells()), s->progress().trials);
  if (!::testing::Test::HasFailure()) fs::remove_all(d);
}

TEST_P(SessionResumeByBaseline, TheCheckpointRestoresTheLearnerExactly) {
  const fs::path d = fresh_dir(std::string("exact_") + GetParam());
  LearnConfig c;
  c.learner.baseline = GetParam();
  c.run_id = 32;
  c.priming.max_flaps = 0;  // resume with priming: session_priming_test.cpp
  c.stop.max_flaps = 100;
  std::string learner_text;
  std::deque<double> rewards;
  {
    auto dir = RunDirectory::create(d, c);
    FakeRig rig;
    Session s(c, dir.get(), rig);
    double t = 0.0;
    s.start(t);
    run_periods(s, rig, 25, t);
    learner_text = s.learner().save();
    rewards = s.recent_rewards();
  }
  auto dir = RunDirectory::open_existing(d);
  FakeRig rig2;
  auto s = Session::resume(*dir, rig2);
  EXPECT_EQ(s->learner().save(), learner_text);
  EXPECT_EQ(s->recent_rewards(), rewards);
  fs::remove_all(d);
}

INSTANTIATE_TEST_SUITE_P(Baselines, SessionResumeByBaseline, ::testing::Values("online", "antithetic", "episodic"));

TEST(SessionResume, ResumingARunThatNeverStartedSaysSo) {
  const fs::path d = fresh_dir("never");
  { auto dir = RunDirectory::create(d, LearnConfig{}); }
  auto dir = RunDirectory::open_existing(d);
  FakeRig rig;
  try {
    Session::resume(*dir, rig);
    FAIL();
  } catch (const RunDirError& e) {
    EXPECT_NE(std::string(e.what()).find("start a new run"), std::string::npos) << e.what();
  }
  fs::remove_all(d);
}

}  // namespace
}  // namespace heave::session
