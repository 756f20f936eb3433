// Long runs (docs/design.md §6.3): the checkpoint holds state, not history, so it has one size at
// flap 60 and at flap 600; a run killed at flap 50,000 resumes exactly from the log's tail; and a
// log cut shorter than the checkpoint's mark is refused with a message that says so.
#include <unistd.h>

#include <deque>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "fake_rig.hpp"

namespace heave::session {
namespace {
namespace fs = std::filesystem;
using testing::FakeRig;

fs::path fresh_dir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("heave_long_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  return p;
}

LearnConfig long_config(std::int64_t run_id, int max_flaps) {
  LearnConfig c;
  c.run_id = run_id;
  c.priming.max_flaps = 0;
  c.stop.max_flaps = max_flaps;
  return c;
}

// Runs an already started session until `flaps` flaps were used (or it finished).
void run_to(Session& s, FakeRig& rig, std::int64_t flaps, double& t) {
  while (!s.finished() && s.progress().flaps < flaps) {
    s.on_status(rig.status(), t);
    s.poll(t);
    for (int k = 0; k < 2; ++k) s.on_status(rig.status(), t);
    if (auto tr = rig.period()) s.on_trial(*tr, t);
    t += rig.state() == heave::status_t::RUNNING ? 1.0 : 0.1;
  }
}

TEST(SessionLongRun, TheCheckpointHasOneSizeWhateverTheRunsLength) {
  const fs::path d = fresh_dir("size");
  auto dir = RunDirectory::create(d, long_config(41, 1000));
  dir->set_durable(false);
  FakeRig rig;
  Session s(long_config(41, 1000), dir.get(), rig);
  double t = 0.0;
  s.start(t);
  run_to(s, rig, 60, t);
  const auto at_60 = fs::file_size(d / RunDirectory::kCheckpointFile);
  run_to(s, rig, 600, t);
  const auto at_600 = fs::file_size(d / RunDirectory::kCheckpointFile);
  ASSERT_EQ(s.progress().flaps, 600);
  EXPECT_EQ(s.recent_rewards().size(), s.recent_capacity()) << "the last trials only";
  // Hex doubles differ in length by a few characters; a list of every reward would add ~20 bytes a trial.
  EXPECT_NEAR(static_cast<double>(at_600), static_cast<double>(at_60), 0.05 * static_cast<double>(at_60))
      << "checkpoint " << at_60 << " bytes at flap 60, " << at_600 << " at flap 600";
  fs::remove_all(d);
}

TEST(SessionLongRun, TheConvergenceWindowSetsHowManyRewardsAreKept) {
  FakeRig rig;
  LearnConfig c = long_config(42, 1000);
  c.stop.convergence_window = 80;
  Session s(c, nullptr, rig);
  EXPECT_EQ(s.recent_capacity(), 160u) << "two windows of the convergence test";
  c.stop.convergence_window = 10;
  Session s2(c, nullptr, rig);
  EXPECT_EQ(s2.recent_capacity(), 50u) << "the moving average's window";
}

TEST(SessionLongRun, ARunKilledAtFlap50000ResumesExactlyFromTheLogsTail) {
  constexpr std::int64_t kFlaps = 50000;
  const fs::path d = fresh_dir("50k");
  const LearnConfig c = long_config(43, 2 * kFlaps);
  std::string learner_text;
  std::deque<double> rewards;
  double best = 0.0;
  {
    auto dir = RunDirectory::create(d, c);
    dir->set_durable(false);  // a checkpoint a flap either way; fsync would only make it slow
    FakeRig rig;
    Session s(c, dir.get(), rig);
    double t = 0.0;
    s.start(t);
    run_to(s, rig, kFlaps, t);
    ASSERT_EQ(s.progress().flaps, kFlaps);
    learner_text = s.learner().save();
    rewards = s.recent_rewards();
    best = s.progress().best_reward;
  }  // killed: no STOP, no final checkpoint
  auto dir = RunDirectory::open_existing(d);
  FakeRig rig2;
  auto s = Session::resume(*dir, rig2);
  EXPECT_EQ(s->learner().save(), learner_text) << "same mean, same RNG state, same gradient estimate";
  EXPECT_EQ(s->recent_rewards(), rewards);
  EXPECT_EQ(s->progress().flaps, kFlaps);
  EXPECT_EQ(s->progress().trials, kFlaps);
  EXPECT_EQ(s->progress().best_reward, best);
  // It carries on: the next flaps are counted after the 50,000th, not from 1.
  double t = 0.0;
  s->start(t);
  run_to(*s, rig2, kFlaps + 10, t);
  EXPECT_EQ(s->progress().flaps, kFlaps + 10);
  fs::remove_all(d);
}

TEST(SessionLongRun, ALogCutBeforeTheCheckpointsMarkIsRefusedWithTheReason) {
  const fs::path d = fresh_dir("cut");
  {
    auto dir = RunDirectory::create(d, long_config(44, 100));
    dir->set_durable(false);
    FakeRig rig;
    Session s(long_config(44, 100), dir.get(), rig);
    double t = 0.0;
    s.start(t);
    run_to(s, rig, 20, t);
  }
  // A log truncated by hand (or a copy that lost its tail): the checkpoint counts flaps it lacks.
  const fs::path log = d / RunDirectory::kLogFile;
  fs::resize_file(log, fs::file_size(log) / 2);
  auto dir = RunDirectory::open_existing(d);
  FakeRig rig;
  try {
    Session::resume(*dir, rig);
    FAIL() << "a cut log was resumed";
  } catch (const RunDirError& e) {
    EXPECT_NE(std::string(e.what()).find("the log was cut after the checkpoint"), std::string::npos) << e.what();
  }
  fs::remove_all(d);
}

}  // namespace
}  // namespace heave::session
