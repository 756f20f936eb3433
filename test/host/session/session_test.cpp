// The session state machine against a scripted rig: bring-up, one-ahead streaming, attribution
// by the seq the rig ran, late policies, transients and episodic trials, gaps, faults, stop.
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <numeric>
#include <sstream>

#include <gtest/gtest.h>

#include "heave/session/progress.hpp"

#include "fake_rig.hpp"

namespace heave::session {
namespace {

using testing::drive;
using testing::FakeRig;

// Without priming: these tests are about what follows it (their seqs and trial indices count from
// the first candidate); session_priming_test.cpp runs the default, priming first.
LearnConfig small_config(int flaps) {
  LearnConfig c;
  c.run_id = 77;
  c.stop.max_flaps = flaps;
  c.priming.max_flaps = 0;
  return c;
}

namespace fs = std::filesystem;

fs::path fresh_dir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("heave_session_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  return p;
}

using Rows = std::vector<std::vector<std::string>>;
Rows read_csv(const fs::path& p) {
  std::ifstream in(p);
  std::string line;
  Rows rows;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) cells.push_back(cell);
    rows.push_back(cells);
  }
  return rows;
}

// Columns of flaps.csv and trials.csv (RunDirectory's headers).
constexpr int kFlapSeq = 4, kFlapReward = 5, kFlapUse = 12;
constexpr int kTrialSeq = 2, kTrialReward = 3, kTrialFlapsUsed = 4, kTrialP1 = 7;

// Every trial's reward as the session tells its observer (the session itself keeps only the last).
struct TrialRecorder : SessionObserver {
  std::vector<double> rewards;
  void on_trial(std::int64_t trial, double reward) override {
    EXPECT_EQ(trial, static_cast<std::int64_t>(rewards.size()) + 1);
    rewards.push_back(reward);
  }
};

double mean_of(const std::vector<double>& v, std::size_t from, std::size_t to) {
  return std::accumulate(v.begin() + static_cast<long>(from), v.begin() + static_cast<long>(to), 0.0) /
         static_cast<double>(to - from);
}

TEST(Session, BringsTheRigUpAndStreamsOnePeriodAhead) {
  FakeRig rig;
  TrialRecorder told;
  Session s(small_config(300), nullptr, rig, &told);
  drive(s, rig);
  ASSERT_EQ(s.phase(), Session::Phase::Done) << s.outcome();
  // CENTER, START, then STOP at the end, nothing else.
  ASSERT_GE(rig.commands.size(), 3u);
  EXPECT_EQ(rig.commands[0], std::int8_t{heave::command_t::CENTER});
  EXPECT_EQ(rig.commands[1], std::int8_t{heave::command_t::START});
  EXPECT_EQ(rig.commands.back(), std::int8_t{heave::command_t::STOP});
  // Every period ran a different, consecutive policy: never late, never repeated.
  for (std::size_t i = 1; i < rig.executed.size(); ++i) ASSERT_EQ(rig.executed[i], rig.executed[i - 1] + 1) << i;
  EXPECT_EQ(rig.executed.size(), 300u);
  EXPECT_EQ(s.progress().trials, 300);
  EXPECT_EQ(s.gaps(), 0);
  // The reward peaks at the triangle: learning moves toward it.
  const auto& r = told.rewards;
  ASSERT_EQ(static_cast<std::int64_t>(r.size()), s.progress().trials);
  EXPECT_GT(mean_of(r, r.size() - 30, r.size()), mean_of(r, 0, 30) + 0.01);
}

TEST(Session, ALatePolicyIsARepeatFlapNotASecondTrial) {
  FakeRig rig;
  rig.delay_seq = {5};
  Session s(small_config(40), nullptr, rig);
  drive(s, rig);
  ASSERT_EQ(s.phase(), Session::Phase::Done) << s.outcome();
  std::string ran;
  for (auto q : rig.executed) ran += std::to_string(q) + " ";
  EXPECT_EQ(std::count(rig.executed.begin(), rig.executed.end(), 4), 2) << "the rig repeated seq 4: " << ran;
  // Seq 5 landed after the boundary and seq 6, sent one period later, replaced it in the pending
  // slot: 5 never ran, and the session says so instead of crediting 5 with 6's flap.
  EXPECT_EQ(std::count(rig.executed.begin(), rig.executed.end(), 5), 0) << ran;
  EXPECT_EQ(s.skipped(), 1);
  // 40 flaps, one of them a repeat of an already-told candidate.
  EXPECT_EQ(s.progress().flaps, 40);
  EXPECT_EQ(s.progress().trials, 39) << ran;
}

TEST(Session, PoliciesLostOnTheWayAreSentAgainUnderANewSeqInsteadOfStallingTheRun) {
  FakeRig rig;
  // 5 goes out while 4 runs, 6 after 4's flap (one period ahead): both datagrams are dropped, so
  // the rig repeats 4 with nothing pending, and without a re-send it would repeat 4 for ever.
  rig.lose_seq = {5, 6};
  struct Notes : SessionObserver {
    std::string all;
    void on_note(const std::string& text) override { all += text + "\n"; }
  } notes;
  Session s(small_config(40), nullptr, rig, &notes);
  drive(s, rig);
  ASSERT_EQ(s.phase(), Session::Phase::Done) << s.outcome();
  std::string ran;
  for (auto q : rig.executed) ran += std::to_string(q) + " ";
  EXPECT_EQ(std::count(rig.executed.begin(), rig.executed.end(), 4), 2) << ran;
  EXPECT_EQ(std::count(rig.executed.begin(), rig.executed.end(), 7), 1) << "5's draw, sent again as 7: " << ran;
  EXPECT_NE(notes.all.find("policy seq 5 never reached the rig"), std::string::npos) << notes.all;
  EXPECT_EQ(s.progress().flaps, 40);
  EXPECT_EQ(s.progress().trials, 39) << "every flap but the repeat is a trial: " << ran;
}

TEST(Session, EpisodicTrialsSettleSkipTheTransientAndAverage) {
  FakeRig rig;
  LearnConfig c = small_config(80);
  c.trial.flaps_per_trial = 3;
  c.trial.settle_flaps = 1;
  c.trial.transient = TransientMode::Skip;
  Session s(c, nullptr, rig);
  drive(s, rig);
  ASSERT_EQ(s.phase(), Session::Phase::Done) << s.outcome();
  // Each candidate ran exactly settle + counted = 4 periods, back to back, none late.
  ASSERT_GE(rig.executed.size(), 80u);
  for (std::size_t i = 0; i + 1 < 80; ++i) {
    const auto seq = rig.executed[i];
    EXPECT_EQ(std::count(rig.executed.begin(), rig.executed.end(), seq), 4) << "seq " << seq;
  }
  EXPECT_EQ(s.progress().trials, 20);
}

TEST(Session, DownWeightedTransientsShrinkTheUpdate) {
  // With one flap per trial every flap is transient: down-weighting scales each update, r' - b = w (r - b).
  auto mean_step = [](const LearnConfig& c) {
    FakeRig rig;
    Session s(c, nullptr, rig);
    s.start(0.0);
    double t = 0.0, sum = 0.0;
    int steps = 0;
    Eigen::VectorXd prev = s.learner().mean();
    for (int i = 0; i < 400 && !s.finished(); ++i, t += 1.0) {
      s.on_status(rig.status(), t);
      if (auto tr = rig.period()) s.on_trial(*tr, t);
      if (s.learner().tells() > 1 && (s.learner().mean() - prev).norm() > 0.0) {
        sum += (s.learner().mean() - prev).norm();
        ++steps;
      }
      prev = s.learner().mean();
    }
    return steps > 0 ? sum / steps : 0.0;
  };
  LearnConfig use = small_config(100);
  LearnConfig down = use;
  down.trial.transient = TransientMode::DownWeight;
  down.trial.transient_weight = 0.25;
  const double step_use = mean_step(use), step_down = mean_step(down);
  EXPECT_GT(step_down, 0.0);
  EXPECT_LT(step_down, 0.6 * step_use) << "use " << step_use << " down " << step_down;
}

TEST(Session, MissingTrialsAreCountedAsGapsAndTheRunGoesOn) {
  FakeRig rig;
  rig.drop_trial_index = {10, 11};
  Session s(small_config(50), nullptr, rig);
  drive(s, rig);
  ASSERT_EQ(s.phase(), Session::Phase::Done) << s.outcome();
  EXPECT_EQ(s.gaps(), 2);
  EXPECT_EQ(s.progress().flaps, 50);
  EXPECT_EQ(rig.executed.size(), 52u) << "the rig ran the two lost flaps too";
}

TEST(Session, ARigFaultPausesClearsRecentresAndCarriesOn) {
  FakeRig rig;
  rig.fault_at_trial = 20;
  Session s(small_config(60), nullptr, rig);
  drive(s, rig);
  ASSERT_EQ(s.phase(), Session::Phase::Done) << s.outcome();
  EXPECT_EQ(std::count(rig.commands.begin(), rig.commands.end(), std::int8_t{heave::command_t::CLEAR_FAULT}), 1);
  EXPECT_EQ(std::count(rig.commands.begin(), rig.commands.end(), std::int8_t{heave::command_t::CENTER}), 2);
  EXPECT_EQ(s.progress().flaps, 60);
}

TEST(Session, AFaultThatWillNotClearFailsTheRunWithTheReason) {
  FakeRig rig;
  rig.fault_at_trial = 5;
  rig.fault_sticks = true;
  LearnConfig c = small_config(60);
  c.link.max_fault_clears = 2;
  Session s(c, nullptr, rig);
  drive(s, rig);
  EXPECT_EQ(s.phase(), Session::Phase::Failed);
  EXPECT_NE(s.outcome().find("injected fault"), std::string::npos) << s.outcome();
  EXPECT_EQ(std::count(rig.commands.begin(), rig.commands.end(), std::int8_t{heave::command_t::CLEAR_FAULT}), 2);
}

// "paused: fault persists" names the fault it means (code and message), not only that one persists.
TEST(Session, AFaultThatPersistsAfterClearFaultIsNamedInTheNote) {
  struct Notes final : SessionObserver {
    std::vector<std::string> notes;
    void on_note(const std::string& t) override { notes.push_back(t); }
  } notes;
  FakeRig rig;
  rig.fault_at_trial = 5;
  rig.fault_sticks = true;
  LearnConfig c = small_config(60);
  c.link.max_fault_clears = 2;
  Session s(c, nullptr, rig, &notes);
  drive(s, rig);
  const auto it = std::find_if(notes.notes.begin(), notes.notes.end(),
                               [](const std::string& n) { return n.find("fault persists") != std::string::npos; });
  ASSERT_NE(it, notes.notes.end()) << "no note says the fault persists";
  EXPECT_NE(it->find("FAULT code 42: injected fault"), std::string::npos) << *it;
}

TEST(Session, ARejectedPolicyIsForgottenAndTheNextOneRuns) {
  FakeRig rig;
  rig.reject_seq = {7};
  Session s(small_config(30), nullptr, rig);
  drive(s, rig);
  ASSERT_EQ(s.phase(), Session::Phase::Done) << s.outcome();
  EXPECT_EQ(std::count(rig.executed.begin(), rig.executed.end(), 7), 0);
  EXPECT_GT(std::count(rig.executed.begin(), rig.executed.end(), 8), 0);
}

// Found by the 1,000,000-flap demo (docs/benchmarks.md "Long runs"): the rig refused the next
// policy and the one after it; the late hold then waited for a status naming a policy that no
// longer existed, and the rig repeated its last policy to the end of the budget.
TEST(Session, PoliciesRejectedInARowDoNotStallTheRun) {
  for (const std::set<std::int64_t>& rejected : {std::set<std::int64_t>{7, 8}, std::set<std::int64_t>{7, 8, 9, 10}}) {
    FakeRig rig;
    rig.reject_seq = rejected;
    Session s(small_config(30), nullptr, rig);
    drive(s, rig, 200);
    ASSERT_EQ(s.phase(), Session::Phase::Done) << s.outcome();
    EXPECT_GT(s.progress().trials, 10) << "a run of 30 flaps told the learner only " << s.progress().trials;
    EXPECT_GT(std::count(rig.executed.begin(), rig.executed.end(), *rejected.rbegin() + 1), 0);
  }
}

TEST(Session, StopRequestStopsTheRigAndSendsNothingMore) {
  FakeRig rig;
  Session s(small_config(1000), nullptr, rig);
  s.start(0.0);
  double t = 0.0;
  for (int i = 0; i < 40; ++i, t += 1.0) {
    s.on_status(rig.status(), t);
    if (auto tr = rig.period()) s.on_trial(*tr, t);
  }
  s.request_stop("test");
  s.poll(t);
  const auto sent = rig.sent_seqs.size();
  for (int i = 0; i < 10 && !s.finished(); ++i, t += 1.0) {
    if (auto tr = rig.period()) s.on_trial(*tr, t);
    s.on_status(rig.status(), t);
    s.poll(t);
  }
  EXPECT_EQ(s.phase(), Session::Phase::Done);
  EXPECT_EQ(rig.commands.back(), std::int8_t{heave::command_t::STOP});
  EXPECT_EQ(rig.sent_seqs.size(), sent);
  EXPECT_EQ(rig.state(), std::int8_t{heave::status_t::READY});
}

TEST(Session, ConvergenceStopsAFlatRunBeforeTheBudget) {
  FakeRig rig;
  rig.constant_reward = 0.5;
  LearnConfig c = small_config(1000);
  c.stop.convergence_window = 20;
  Session s(c, nullptr, rig);
  drive(s, rig);
  ASSERT_EQ(s.phase(), Session::Phase::Done);
  EXPECT_LT(s.progress().flaps, 100);
  EXPECT_NE(s.outcome().find("converged"), std::string::npos) << s.outcome();
}

TEST(Session, NoRigMeansAClearFailure) {
  FakeRig rig;
  Session s(small_config(10), nullptr, rig);
  s.start(0.0);
  s.poll(6.0);
  EXPECT_EQ(s.phase(), Session::Phase::Failed);
  EXPECT_NE(s.outcome().find("HEAVE_STATUS"), std::string::npos) << s.outcome();
}

// Every trial the learner is told is credited to the policy the rig says it ran: the reward in
// trials.csv is the one that policy's knots earn, even with late and rejected policies around.
TEST(Session, EachTrialIsCreditedToThePolicyTheRigRan) {
  const fs::path d = fresh_dir("attribution");
  FakeRig rig;
  rig.delay_seq = {6, 15};
  rig.reject_seq = {9};
  LearnConfig c = small_config(60);
  {
    auto dir = RunDirectory::create(d, c);
    Session s(c, dir.get(), rig);
    drive(s, rig);
    ASSERT_EQ(s.phase(), Session::Phase::Done) << s.outcome();
  }
  const Rows trials = read_csv(d / RunDirectory::kTrialsCsv);
  ASSERT_GT(trials.size(), 50u);
  for (const auto& r : trials) {
    std::vector<double> knots;
    for (int i = 0; i < 5; ++i) knots.push_back(std::stod(r[static_cast<std::size_t>(kTrialP1 + i)]));
    const std::int64_t seq = std::stoll(r[kTrialSeq]);
    EXPECT_NEAR(std::stod(r[kTrialReward]), rig.reward_of_knots(knots, c.policy.period_s, c.policy.amplitude_m), 1e-8)
        << "trial of seq " << seq;
    EXPECT_GT(std::count(rig.executed.begin(), rig.executed.end(), seq), 0) << "seq " << seq << " never ran";
  }
  fs::remove_all(d);
}

// learner.baseline = "antithetic": the rig runs pairs c + z, c − z about a centre the mean had;
// the first of a pair never moves the mean, the second does (trials.csv shows both). A pair's
// first policy that the rig rejects takes its mirror with it: the next policy starts a new pair.
class SessionAntithetic : public ::testing::TestWithParam<std::set<std::int64_t>> {};

TEST_P(SessionAntithetic, TrialsComeInMirroredPairsAndOnlyTheSecondMovesTheMean) {
  const fs::path d = fresh_dir("antithetic" + std::to_string(GetParam().size()));
  FakeRig rig;
  rig.reject_seq = GetParam();
  LearnConfig c = small_config(60);
  c.learner.baseline = "antithetic";
  {
    auto dir = RunDirectory::create(d, c);
    Session s(c, dir.get(), rig);
    drive(s, rig);
    ASSERT_EQ(s.phase(), Session::Phase::Done) << s.outcome();
    EXPECT_EQ(s.learner().updates() * 2, s.learner().tells());
  }
  const Rows trials = read_csv(d / RunDirectory::kTrialsCsv);
  ASSERT_GE(trials.size(), 58u);
  auto cols = [&](std::size_t row, int first) {
    Eigen::VectorXd v(5);
    for (int i = 0; i < 5; ++i) v[i] = std::stod(trials[row][static_cast<std::size_t>(first + i)]);
    return v;
  };
  constexpr int kTrialMean1 = kTrialP1 + 5;
  std::vector<Eigen::VectorXd> means{Session::learner_config(c).initial};
  for (std::size_t r = 0; r + 1 < trials.size(); r += 2) {
    const Eigen::VectorXd centre = 0.5 * (cols(r, kTrialP1) + cols(r + 1, kTrialP1));
    EXPECT_GT((cols(r, kTrialP1) - centre).norm(), 1e-3) << "row " << r << " is not perturbed";
    bool seen = false;
    for (const auto& m : means) seen = seen || (m - centre).cwiseAbs().maxCoeff() < 1e-7;
    EXPECT_TRUE(seen) << "rows " << r << "," << r + 1 << ": centre " << centre.transpose() << " was never the mean";
    EXPECT_LT((cols(r, kTrialMean1) - means.back()).cwiseAbs().maxCoeff(), 1e-8)
        << "row " << r << ": the first of a pair moved the mean";
    EXPECT_NE(cols(r + 1, kTrialMean1), cols(r, kTrialMean1)) << "row " << r + 1 << ": the pair did not update";
    means.push_back(cols(r + 1, kTrialMean1));
  }
  for (const auto& row : trials)
    for (std::int64_t rejected : GetParam()) EXPECT_NE(std::stoll(row[kTrialSeq]), rejected);
  fs::remove_all(d);
}

INSTANTIATE_TEST_SUITE_P(Rejections, SessionAntithetic,
                         ::testing::Values(std::set<std::int64_t>{}, std::set<std::int64_t>{3, 8}));

// Episodic trials (thesis §4.3.2.1): settle flaps logged but not counted, the counted ones averaged.
TEST(Session, AnEpisodicTrialIsTheMeanOfItsCountedFlaps) {
  const fs::path d = fresh_dir("episodic");
  FakeRig rig;
  rig.reward_step = 0.001;  // every flap differs, so a wrong average shows
  LearnConfig c = small_config(48);
  c.trial.flaps_per_trial = 3;
  c.trial.settle_flaps = 2;
  {
    auto dir = RunDirectory::create(d, c);
    Session s(c, dir.get(), rig);
    drive(s, rig);
    ASSERT_EQ(s.phase(), Session::Phase::Done) << s.outcome();
  }
  const Rows flaps = read_csv(d / RunDirectory::kFlapsCsv);
  const Rows trials = read_csv(d / RunDirectory::kTrialsCsv);
  ASSERT_EQ(flaps.size(), 48u);
  ASSERT_GE(trials.size(), 9u);
  for (const auto& t : trials) {
    std::vector<double> counted;
    int settle = 0;
    for (const auto& f : flaps) {
      if (f[kFlapSeq] != t[kTrialSeq]) continue;
      if (f[kFlapUse] == "counted") counted.push_back(std::stod(f[kFlapReward]));
      if (f[kFlapUse] == "settle") ++settle;
    }
    EXPECT_EQ(settle, 2) << "seq " << t[kTrialSeq];
    ASSERT_EQ(counted.size(), 3u) << "seq " << t[kTrialSeq];
    EXPECT_EQ(t[kTrialFlapsUsed], "3");
    EXPECT_NEAR(std::stod(t[kTrialReward]), mean_of(counted, 0, 3), 1e-8) << "seq " << t[kTrialSeq];
  }
  fs::remove_all(d);
}

// The transient first flap after a change: skip runs a second flap and uses only that one; use
// takes the first flap as it is.
TEST(Session, TransientSkipUsesTheSettledFlapAndUseTakesTheFirst) {
  for (const TransientMode mode : {TransientMode::Skip, TransientMode::Use}) {
    const fs::path d = fresh_dir(std::string("transient_") + std::string(transient_mode_name(mode)));
    FakeRig rig;
    rig.reward_step = 0.001;
    LearnConfig c = small_config(40);
    c.trial.transient = mode;
    {
      auto dir = RunDirectory::create(d, c);
      Session s(c, dir.get(), rig);
      drive(s, rig);
      ASSERT_EQ(s.phase(), Session::Phase::Done) << s.outcome();
    }
    const Rows flaps = read_csv(d / RunDirectory::kFlapsCsv);
    const Rows trials = read_csv(d / RunDirectory::kTrialsCsv);
    const std::size_t per = mode == TransientMode::Skip ? 2 : 1;
    EXPECT_GE(trials.size(), 40u / per - 1) << transient_mode_name(mode);
    EXPECT_LE(trials.size(), 40u / per) << transient_mode_name(mode);
    for (const auto& t : trials) {
      std::vector<const std::vector<std::string>*> mine;
      for (const auto& f : flaps)
        if (f[kFlapSeq] == t[kTrialSeq]) mine.push_back(&f);
      ASSERT_EQ(mine.size(), per) << "seq " << t[kTrialSeq];
      if (mode == TransientMode::Skip) {
        EXPECT_EQ((*mine[0])[kFlapUse], "settle") << "skip runs the transient flap as a settle flap";
      }
      EXPECT_EQ((*mine.back())[kFlapUse], "counted");
      EXPECT_EQ(t[kTrialReward], (*mine.back())[kFlapReward]) << "the trial's reward is its used flap's";
    }
    fs::remove_all(d);
  }
}

// Every flap is in the event log, on disk, before the learner hears of it.
TEST(Session, AFlapIsLoggedBeforeTheLearnerUsesIt) {
  const fs::path d = fresh_dir("log_first");
  struct Check final : SessionObserver {
    fs::path log;
    const Session* s = nullptr;
    long checks = 0;
    void on_progress(const Progress& p) override {
      long trials = 0;
      for (const auto& e : RunDirectory::read_log(log))
        if (e.kind == LoggedEvent::Kind::Trial) ++trials;
      EXPECT_EQ(trials, p.flaps);
      if (s) {
        EXPECT_LE(static_cast<std::int64_t>(s->learner().tells()), trials);
      }
      ++checks;
    }
  } check;
  check.log = d / RunDirectory::kLogFile;
  FakeRig rig;
  LearnConfig c = small_config(20);
  auto dir = RunDirectory::create(d, c);
  Session s(c, dir.get(), rig, &check);
  check.s = &s;
  drive(s, rig);
  ASSERT_EQ(s.phase(), Session::Phase::Done) << s.outcome();
  EXPECT_EQ(check.checks, 20);
  dir.reset();
  fs::remove_all(d);
}

std::string printed(bool live, int flaps) {
  char* buf = nullptr;
  std::size_t size = 0;
  std::FILE* f = open_memstream(&buf, &size);
  {
    ProgressPrinter p(f, live, 10);
    Progress pr;
    pr.max_flaps = flaps;
    for (int i = 1; i <= flaps; ++i) {
      pr.flaps = i;
      pr.last_reward = 0.01 * i;
      p.on_progress(pr);
      if (i == 15) p.on_note("rig FAULT code 5: test");
    }
  }
  std::fclose(f);
  std::string s(buf, size);
  std::free(buf);
  return s;
}

TEST(Progress, OneLiveLineOnATerminalPlainLinesOtherwise) {
  const std::string live = printed(true, 30);
  // Live: every flap rewrites the line (CR + erase to end), a note breaks it onto its own line.
  EXPECT_EQ(std::count(live.begin(), live.end(), '\r'), 30);
  EXPECT_NE(live.find("\033[K"), std::string::npos);
  EXPECT_NE(live.find("\n  rig FAULT code 5: test\n"), std::string::npos) << live;
  EXPECT_EQ(std::count(live.begin(), live.end(), '\n'), 3) << "the note's break, the note, the end";
  EXPECT_NE(live.find("flap    30/30"), std::string::npos) << live;
  for (const char* field : {"reward", "avg50", "best", "elapsed", "remaining"})
    EXPECT_NE(live.find(field), std::string::npos) << field;

  const std::string plain = printed(false, 30);
  EXPECT_EQ(plain.find('\r'), std::string::npos);
  EXPECT_EQ(plain.find('\033'), std::string::npos) << "no escapes into a log file";
  EXPECT_EQ(std::count(plain.begin(), plain.end(), '\n'), 4) << "flaps 10, 20, 30 and the note\n" << plain;
  EXPECT_NE(plain.find("flap    20/30"), std::string::npos) << plain;
}

}  // namespace
}  // namespace heave::session
