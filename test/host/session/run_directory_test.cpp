// Run directory: config as run, event log readable by LCM's own reader, torn tails dropped on
// resume, atomic checkpoints, CSV truncation for replay.
#include "heave/session/run_directory.hpp"

#include <unistd.h>

#include <fstream>

#include <gtest/gtest.h>

namespace heave::session {
namespace {
namespace fs = std::filesystem;

fs::path fresh_dir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("heave_rundir_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  return p;
}

heave::trial_t trial(std::int64_t i) {
  heave::trial_t t{};
  t.run_id = 9;
  t.trial_index = i;
  t.policy_seq = i + 1;
  t.reward = 0.5 + 0.01 * static_cast<double>(i);
  return t;
}

TEST(RunDirectory, CreatesTheLayoutAndRefusesToOverwriteARun) {
  const fs::path d = fresh_dir("create");
  LearnConfig c;
  c.run_id = 9;
  { auto rd = RunDirectory::create(d, c); }
  for (const char* f : {RunDirectory::kConfigFile, RunDirectory::kLogFile, RunDirectory::kFlapsCsv,
                        RunDirectory::kTrialsCsv, RunDirectory::kNotesFile})
    EXPECT_TRUE(fs::exists(d / f)) << f;
  RunDirectory::open_existing(d)->write_checkpoint("# it sent a policy\n");  // the run started
  try {
    RunDirectory::create(d, c);
    FAIL() << "overwrote a run";
  } catch (const RunDirError& e) {
    EXPECT_NE(std::string(e.what()).find("--resume"), std::string::npos) << e.what();
  }
  EXPECT_EQ(RunDirectory::open_existing(d)->config().run_id, 9);
  fs::remove_all(d);
}

TEST(RunDirectory, TheEventLogHoldsEveryMessageInOrder) {
  const fs::path d = fresh_dir("log");
  {
    auto rd = RunDirectory::create(d, LearnConfig{});
    heave::policy_t p{};
    p.seq = 1;
    p.num_params = 5;
    p.params = {0.5, 0.87, 1, 0.87, 0.5};
    rd->log_policy(p);
    for (int i = 0; i < 3; ++i) rd->log_trial(trial(i));
  }
  const auto events = RunDirectory::read_log(d / RunDirectory::kLogFile);
  ASSERT_EQ(events.size(), 4u);
  EXPECT_EQ(events[0].kind, LoggedEvent::Kind::Policy);
  EXPECT_EQ(events[0].channel, "HEAVE_POLICY");
  EXPECT_EQ(events[0].policy.params[1], 0.87);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(events[1 + i].kind, LoggedEvent::Kind::Trial);
    EXPECT_EQ(events[1 + i].trial.trial_index, i);
  }
  fs::remove_all(d);
}

// lcm-logplayer and lcm-spy read the log through LCM's own reader: check with that reader, not ours.
TEST(RunDirectory, LcmsOwnLogReaderDecodesEveryRecord) {
  const fs::path d = fresh_dir("lcmreader");
  {
    auto rd = RunDirectory::create(d, LearnConfig{});
    heave::command_t c{};
    c.seq = 3;
    c.command = heave::command_t::CENTER;
    rd->log_command(c);
    heave::status_t st{};
    st.state = heave::status_t::READY;
    st.fault_message = "none";
    rd->log_status(st);
    heave::policy_t p{};
    p.seq = 1;
    p.num_params = 5;
    p.params = {0.5, 0.87, 1, 0.87, 0.5};
    rd->log_policy(p);
    rd->log_trial(trial(0));
  }
  lcm::LogFile log((d / RunDirectory::kLogFile).string(), "r");
  ASSERT_TRUE(log.good());
  std::vector<std::string> channels;
  std::int64_t last_us = 0, next_eventnum = 0;
  while (const lcm::LogEvent* e = log.readNextEvent()) {
    channels.push_back(e->channel);
    EXPECT_EQ(e->eventnum, next_eventnum++);
    EXPECT_GE(e->timestamp, last_us) << "timestamps run forward";
    last_us = e->timestamp;
    int used = -1;
    if (e->channel == "HEAVE_COMMAND") used = heave::command_t{}.decode(e->data, 0, e->datalen);
    if (e->channel == "HEAVE_STATUS") used = heave::status_t{}.decode(e->data, 0, e->datalen);
    if (e->channel == "HEAVE_POLICY") used = heave::policy_t{}.decode(e->data, 0, e->datalen);
    if (e->channel == "HEAVE_TRIAL") used = heave::trial_t{}.decode(e->data, 0, e->datalen);
    EXPECT_EQ(used, e->datalen) << e->channel;
  }
  EXPECT_EQ(channels, (std::vector<std::string>{"HEAVE_COMMAND", "HEAVE_STATUS", "HEAVE_POLICY", "HEAVE_TRIAL"}));
  EXPECT_GT(last_us, 1600000000000000) << "timestamps are wall-clock microseconds, as lcm-logger writes";
  fs::remove_all(d);
}

TEST(RunDirectory, ResumeDropsATornRecordAndAppendsAfterIt) {
  const fs::path d = fresh_dir("torn");
  {
    auto rd = RunDirectory::create(d, LearnConfig{});
    for (int i = 0; i < 2; ++i) rd->log_trial(trial(i));
  }
  const auto good = fs::file_size(d / RunDirectory::kLogFile);
  {
    std::ofstream out(d / RunDirectory::kLogFile, std::ios::app | std::ios::binary);
    const unsigned char torn[] = {0xED, 0xA1, 0xDA, 0x01, 0, 0, 0, 0, 0, 0};  // a header cut short
    out.write(reinterpret_cast<const char*>(torn), sizeof torn);
  }
  {
    auto rd = RunDirectory::open_existing(d);
    EXPECT_EQ(fs::file_size(d / RunDirectory::kLogFile), good);
    rd->log_trial(trial(2));
  }
  const auto events = RunDirectory::read_log(d / RunDirectory::kLogFile);
  ASSERT_EQ(events.size(), 3u);
  EXPECT_EQ(events[2].trial.trial_index, 2);
  fs::remove_all(d);
}

TEST(RunDirectory, CheckpointsReplaceAtomicallyAndCsvTruncates) {
  const fs::path d = fresh_dir("ckpt");
  auto rd = RunDirectory::create(d, LearnConfig{});
  EXPECT_FALSE(rd->read_checkpoint());
  rd->write_checkpoint("a = 1\n");
  rd->write_checkpoint("a = 2\n");
  EXPECT_EQ(*rd->read_checkpoint(), "a = 2\n");
  EXPECT_FALSE(fs::exists(d / "checkpoint.toml.tmp"));
  const CsvMarks marks = rd->csv_marks();
  EXPECT_EQ(marks.flaps_bytes, std::string(RunDirectory::flaps_csv_header()).size());
  rd->append_flap_row("1,2,3\n");
  rd->append_trial_row("1,2\n");
  rd->truncate_csv(marks);
  rd->append_flap_row("4,5,6\n");
  std::ifstream in(d / RunDirectory::kFlapsCsv);
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_EQ(ss.str(), std::string(RunDirectory::flaps_csv_header()) + "4,5,6\n");
  EXPECT_EQ(rd->csv_marks().trials_bytes, marks.trials_bytes);
  fs::remove_all(d);
}

TEST(RunDirectory, OpeningSomethingElseSaysWhatARunDirectoryIs) {
  try {
    RunDirectory::open_existing(fresh_dir("nothing"));
    FAIL();
  } catch (const RunDirError& e) {
    EXPECT_NE(std::string(e.what()).find("not a run directory"), std::string::npos) << e.what();
  }
}

// A start that failed before its first policy (no checkpoint) leaves a directory a new start takes
// over (docs/design.md §6.3); a file that is not the run's own keeps it refused.
TEST(RunDirectory, ANewStartTakesOverARunThatNeverStarted) {
  const fs::path d = fresh_dir("unstarted");
  LearnConfig c;
  c.run_id = 9;
  { auto rd = RunDirectory::create(d, c); }
  EXPECT_TRUE(RunDirectory::never_started(d));
  c.run_id = 10;
  { auto rd = RunDirectory::create(d, c); }
  EXPECT_EQ(RunDirectory::open_existing(d)->config().run_id, 10);
  std::ofstream(d / "notes.txt") << "mine\n";
  EXPECT_THROW(RunDirectory::create(d, c), RunDirError) << "a file that is not the run's own";
  fs::remove(d / "notes.txt");
  RunDirectory::open_existing(d)->write_checkpoint("# started\n");
  EXPECT_FALSE(RunDirectory::never_started(d));
  fs::remove_all(d);
}

// finished.toml marks a run that ended by itself; extend_budget rewrites config.toml and clears it.
TEST(RunDirectory, AFinishedRunIsMarkedAndABudgetExtensionClearsTheMark) {
  const fs::path d = fresh_dir("finished");
  LearnConfig c;
  c.stop.max_flaps = 30;
  {
    auto rd = RunDirectory::create(d, c);
    rd->write_checkpoint("[session]\nflaps = 30\n");
    EXPECT_FALSE(rd->finished());
    rd->mark_finished({"flap budget of 30 reached", 30});
  }
  auto rd = RunDirectory::open_existing(d);
  ASSERT_TRUE(rd->finished());
  EXPECT_EQ(rd->finished()->outcome, "flap budget of 30 reached");
  EXPECT_EQ(rd->finished()->flaps, 30);
  EXPECT_EQ(rd->checkpoint_flaps(), 30);
  rd->extend_budget(45);
  EXPECT_FALSE(rd->finished());
  EXPECT_EQ(rd->config().stop.max_flaps, 45);
  EXPECT_EQ(RunDirectory::open_existing(d)->config().stop.max_flaps, 45) << "config.toml holds the new budget";
  fs::remove_all(d);
}

}  // namespace
}  // namespace heave::session
