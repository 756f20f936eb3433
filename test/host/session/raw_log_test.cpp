// RawLogFilter and the log budget (docs/design.md §6.3): which 1 kHz samples a run keeps, how the
// session logs them (raw_batch_t events), and the expected growth of a run directory against what
// a run really writes.
#include "heave/session/raw_log.hpp"

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>

#include "heave/raw_batch_t.hpp"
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

constexpr int kRigBatch = heave::raw_batch_t::MAX_SAMPLES;  // what heave-rig sends

// The stream as heave-rig publishes it: batches of kRigBatch consecutive samples, the last partial.
std::vector<heave::raw_batch_t> batches_of(const Stream& st) {
  std::vector<heave::raw_batch_t> out;
  for (std::size_t i = 0; i < st.samples.size(); i += kRigBatch) {
    heave::raw_batch_t b{};
    b.utime = static_cast<std::int64_t>(i);
    const std::size_t end = std::min(st.samples.size(), i + kRigBatch);
    b.samples.assign(st.samples.begin() + static_cast<std::ptrdiff_t>(i),
                     st.samples.begin() + static_cast<std::ptrdiff_t>(end));
    b.n = static_cast<std::int16_t>(b.samples.size());
    out.push_back(std::move(b));
  }
  return out;
}

fs::path fresh_dir(const char* name) {
  const fs::path d = fs::temp_directory_path() / (std::string(name) + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d;
}

// Feeds `st` to a session as the rig's batches; returns the HEAVE_RAW events of its log as logged.
std::vector<heave::raw_batch_t> log_through_session(const fs::path& d, const LearnConfig& c, const Stream& st) {
  {
    auto dir = RunDirectory::create(d, c);
    testing::FakeRig rig;
    Session s(c, dir.get(), rig);
    for (const auto& b : batches_of(st)) s.on_raw(b);
  }
  std::vector<heave::raw_batch_t> events;
  lcm::LogFile log((d / RunDirectory::kLogFile).string(), "r");
  while (const lcm::LogEvent* e = log.readNextEvent()) {
    if (e->channel != c.link.raw_channel) continue;
    heave::raw_batch_t b;
    EXPECT_EQ(b.decode(e->data, 0, e->datalen), e->datalen) << "every HEAVE_RAW event is a raw_batch_t";
    events.push_back(b);
  }
  return events;
}

TEST(RawLog, TheSessionLogsOnlyKeptSamplesOneEventPerRunOfABatchAndTheLogReadsBack) {
  Stream st;
  st.ticks(heave::status_t::CENTERING, 30);
  st.periods(25);  // 100-tick periods: kept stretches start and end inside the rig's batches
  LogConfig lc;
  lc.raw_every_flaps = 10;
  lc.raw_after_start_flaps = 2;
  LearnConfig c;
  c.log = lc;
  // What the filter keeps, and the events that makes: one per run of kept samples in each batch.
  RawLogFilter f(lc);
  std::vector<std::int64_t> kept;
  std::size_t want_events = 0;
  for (std::size_t i = 0; i < st.samples.size(); ++i) {
    const bool k = f.keep(st.samples[i]);
    if (!k) continue;
    const bool continues = !kept.empty() && kept.back() + 1 == st.samples[i].tick && i % kRigBatch != 0;
    want_events += continues ? 0 : 1;
    kept.push_back(st.samples[i].tick);
  }
  ASSERT_GT(kept.size(), 0u);
  ASSERT_LT(kept.size(), st.samples.size()) << "the test needs samples dropped";

  const fs::path d = fresh_dir("heave_raw_log_events");
  const auto events = log_through_session(d, c, st);
  EXPECT_EQ(events.size(), want_events);
  std::vector<std::int64_t> logged;
  for (const auto& e : events) {
    ASSERT_GE(e.n, 1) << "no empty events";
    ASSERT_EQ(e.samples.size(), static_cast<std::size_t>(e.n));
    for (std::size_t i = 1; i < e.samples.size(); ++i) EXPECT_EQ(e.samples[i].tick, e.samples[i - 1].tick + 1);
    EXPECT_EQ(e.samples.front().tick / kRigBatch, e.samples.back().tick / kRigBatch) << "within one received batch";
    for (const auto& r : e.samples) logged.push_back(r.tick);
  }
  EXPECT_EQ(logged, kept) << "exactly the kept samples, in order";

  long malformed = 0;
  const auto back = RunDirectory::read_raw(d / RunDirectory::kLogFile, c.link.raw_channel, &malformed);
  EXPECT_EQ(malformed, 0);
  ASSERT_EQ(back.size(), kept.size());
  for (std::size_t i = 0; i < back.size(); ++i) EXPECT_EQ(back[i].tick, kept[i]) << i;
  for (const auto& e : RunDirectory::read_log(d / RunDirectory::kLogFile))
    EXPECT_NE(e.channel, c.link.raw_channel) << "read_log still skips the raw samples";
  fs::remove_all(d);
}

// Batches lost on the way (a UDP receive buffer that overflowed) are counted from the gaps in the
// tick counter and the first gap is noted in session.log; a rig that restarts at tick 0 is no loss.
TEST(RawLog, ATickGapIsCountedAndNotedOnceARigRestartIsNot) {
  Stream st;
  st.periods(4);
  std::vector<heave::raw_batch_t> sent = batches_of(st);
  ASSERT_GE(sent.size(), 20u);
  std::vector<heave::raw_batch_t> arrived;
  for (std::size_t i = 0; i < sent.size(); ++i)
    if (i != 3 && i != 4 && i != 11) arrived.push_back(sent[i]);   // three batches lost
  const std::vector<heave::raw_batch_t> restart = batches_of(st);  // ticks from 0 again
  arrived.insert(arrived.end(), restart.begin(), restart.begin() + 2);
  const fs::path d = fresh_dir("heave_raw_log_gaps");
  LearnConfig c;
  std::int64_t lost = 0;
  {
    auto dir = RunDirectory::create(d, c);
    testing::FakeRig rig;
    Session s(c, dir.get(), rig);
    for (const auto& b : arrived) s.on_raw(b);
    lost = s.raw_samples_lost();
  }
  EXPECT_EQ(lost, 3 * kRigBatch);
  std::ifstream notes(d / RunDirectory::kNotesFile);
  const std::string text((std::istreambuf_iterator<char>(notes)), std::istreambuf_iterator<char>());
  const std::string first = "raw samples lost in transit: ticks " + std::to_string(3 * kRigBatch) + " to " +
                            std::to_string(5 * kRigBatch - 1) + " never arrived";
  EXPECT_NE(text.find(first), std::string::npos) << text;
  EXPECT_EQ(text.find("lost in transit", text.find(first) + first.size()), std::string::npos) << "noted once: " << text;
  fs::remove_all(d);
}

TEST(RawLog, OffLogsNoEventAtAll) {
  Stream st;
  st.ticks(heave::status_t::CENTERING, 40);
  st.periods(3);
  LearnConfig c;
  c.log.raw = false;
  const fs::path d = fresh_dir("heave_raw_log_off");
  EXPECT_TRUE(log_through_session(d, c, st).empty()) << "no empty events";
  fs::remove_all(d);
}

// expected_log_bytes' raw term against the bytes the session really logs for the rig's batches.
TEST(LogBudget, TheRawEstimateMatchesTheBatchesLogged) {
  LearnConfig c;
  c.policy.period_s = 1.0;
  c.log.raw_every_flaps = 1;  // every period, nothing else
  c.log.raw_after_start_flaps = 0;
  constexpr int kPeriods = 5;
  Stream st;
  for (int p = 0; p < kPeriods; ++p)
    for (int i = 0; i < 1000; ++i) st.samples.push_back(st.sample(heave::status_t::RUNNING, i * 0.001));
  const fs::path d = fresh_dir("heave_raw_log_bytes");
  const auto events = log_through_session(d, c, st);
  std::size_t samples = 0;
  for (const auto& e : events) samples += e.samples.size();
  ASSERT_EQ(samples, st.samples.size());
  double raw_bytes = 0.0;  // the events' records: header, channel, message
  for (const auto& e : events)
    raw_bytes += 28.0 + static_cast<double>(c.link.raw_channel.size()) + static_cast<double>(e.getEncodedSize());
  LearnConfig none = c;
  none.log.raw = false;
  const double estimate = expected_log_bytes(c, kPeriods) - expected_log_bytes(none, kPeriods);
  EXPECT_NEAR(estimate, raw_bytes, 0.01 * raw_bytes) << "estimate " << estimate << " B, logged " << raw_bytes;
  EXPECT_NEAR(raw_bytes / static_cast<double>(samples), 92.4, 0.5) << "bytes per kept sample (docs/design.md §6.3)";
  fs::remove_all(d);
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
  EXPECT_GT(all, 7.5e9) << "every 1 kHz sample for a day: 86.4 M samples at 92.4 B in 16-sample batches";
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
