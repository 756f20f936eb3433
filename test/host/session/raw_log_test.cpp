// RawLogFilter and the log budget (docs/design.md §6.3): which 1 kHz samples a run keeps, and the
// expected growth of a run directory against what a run really writes.
#include "heave/session/raw_log.hpp"

#include <unistd.h>

#include <filesystem>
#include <vector>

#include <gtest/gtest.h>

#include "heave/status_t.hpp"

#include "fake_rig.hpp"

namespace heave::session {
namespace {
namespace fs = std::filesystem;

constexpr int kTicksPerPeriod = 100;  // a short period keeps the test quick; the filter counts boundaries

struct Stream {
  std::vector<heave::raw_sample_t> samples;
  void ticks(std::int8_t state, int n) {
    for (int i = 0; i < n; ++i) samples.push_back(sample(state, -1.0));
  }
  void periods(int n) {
    for (int p = 0; p < n; ++p)
      for (int i = 0; i < kTicksPerPeriod; ++i) samples.push_back(sample(heave::status_t::RUNNING, i * 0.001));
  }
  heave::raw_sample_t sample(std::int8_t state, double phase_s) {
    heave::raw_sample_t s{};
    s.tick = static_cast<std::int64_t>(samples.size());
    s.state = state;
    s.phase_s = phase_s;
    return s;
  }
};

// Which periods (1-based since the first START) had any sample kept, and how many lead-in ticks were.
struct Kept {
  std::vector<int> periods;
  int lead_in = 0;
};

Kept run(const LogConfig& c, const Stream& st) {
  RawLogFilter f(c);
  Kept k;
  int period = 0;
  for (const auto& s : st.samples) {
    if (s.state == heave::status_t::RUNNING && s.phase_s == 0.0) ++period;
    const bool kept = f.keep(s);
    if (!kept) continue;
    if (s.state != heave::status_t::RUNNING) {
      ++k.lead_in;
    } else if (s.phase_s != 0.0 && (k.periods.empty() || k.periods.back() != period)) {
      k.periods.push_back(period);
    }
  }
  return k;
}

TEST(RawLogFilter, KeepsTheFirstPeriodsAfterStartAndEveryNthAfter) {
  Stream st;
  st.ticks(heave::status_t::CENTERING, 300);
  st.periods(30);
  LogConfig c;
  c.raw_every_flaps = 10;
  c.raw_after_start_flaps = 3;
  const Kept k = run(c, st);
  EXPECT_EQ(k.lead_in, 300) << "centering and spin-up come with the first periods";
  EXPECT_EQ(k.periods, (std::vector<int>{1, 2, 3, 10, 20, 30}));
}

TEST(RawLogFilter, ANewStartKeepsItsFirstPeriodsAgain) {
  Stream st;
  st.ticks(heave::status_t::CENTERING, 10);
  st.periods(8);
  st.ticks(heave::status_t::STOPPING, 10);
  st.ticks(heave::status_t::READY, 10);
  st.periods(4);
  LogConfig c;
  c.raw_every_flaps = 0;  // only after each start
  c.raw_after_start_flaps = 2;
  const Kept k = run(c, st);
  EXPECT_EQ(k.periods, (std::vector<int>{1, 2, 9, 10}));
  EXPECT_EQ(k.lead_in, 30);
}

TEST(RawLogFilter, OffKeepsNothingAndEveryOneKeepsEverything) {
  Stream st;
  st.ticks(heave::status_t::CENTERING, 50);
  st.periods(5);
  LogConfig off;
  off.raw = false;
  RawLogFilter f(off);
  for (const auto& s : st.samples) EXPECT_FALSE(f.keep(s));
  LogConfig all;
  all.raw_every_flaps = 1;
  all.raw_after_start_flaps = 0;
  RawLogFilter g(all);
  int kept = 0;
  for (const auto& s : st.samples) kept += g.keep(s) ? 1 : 0;
  EXPECT_EQ(kept, 5 * kTicksPerPeriod) << "every period, and no lead-in without after_start";
  EXPECT_EQ(g.periods(), 5);
}

TEST(LogBudget, TheExpectedGrowthMatchesWhatARunWrites) {
  const fs::path d = fs::temp_directory_path() / ("heave_log_budget_" + std::to_string(::getpid()));
  fs::remove_all(d);
  LearnConfig c;
  c.run_id = 51;
  c.priming.max_flaps = 0;
  c.stop.max_flaps = 400;
  {
    auto dir = RunDirectory::create(d, c);
    dir->set_durable(false);
    testing::FakeRig rig;
    Session s(c, dir.get(), rig);
    testing::drive(s, rig);
    ASSERT_EQ(s.phase(), Session::Phase::Done) << s.outcome();
  }
  double written = 0.0;
  for (const char* f : {RunDirectory::kLogFile, RunDirectory::kFlapsCsv, RunDirectory::kTrialsCsv})
    written += static_cast<double>(fs::file_size(d / f));
  c.log.raw = false;  // the fake rig publishes no raw samples
  const double expected = expected_log_bytes(c, 400);
  EXPECT_NEAR(expected, written, 0.25 * written) << "expected " << expected << " B, the run wrote " << written;
  fs::remove_all(d);
}

TEST(LogBudget, RawSamplesDominateAndTheDefaultKeepsADayUnderAThirdOfAGigabyte) {
  LearnConfig c;
  c.log.raw = false;
  const double none = expected_log_bytes(c, 86400);
  c.log.raw = true;
  const double defaults = expected_log_bytes(c, 86400);
  c.log.raw_every_flaps = 1;
  const double all = expected_log_bytes(c, 86400);
  EXPECT_LT(none, 0.1e9);
  EXPECT_LT(defaults, 0.3e9) << "docs/design.md §6.3 and learn.toml state this";
  EXPECT_GT(all, 10e9) << "every 1 kHz sample for a day";
}

TEST(LogBudget, WarnsWhenTheBudgetWouldNotFitOnTheDisk) {
  LearnConfig c;
  c.log.raw_every_flaps = 1;
  const auto warn = disk_space_warning(fs::temp_directory_path(), c, std::int64_t{1} << 40);
  ASSERT_TRUE(warn);
  EXPECT_NE(warn->find("MB free"), std::string::npos) << *warn;
  EXPECT_NE(warn->find("raw_every_flaps"), std::string::npos) << *warn;
  EXPECT_FALSE(disk_space_warning(fs::temp_directory_path(), c, 1)) << "one flap fits";
}

}  // namespace
}  // namespace heave::session
