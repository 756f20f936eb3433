// log_data.hpp: an excitation's log reads as one segment that starts after centring and holds every
// tick; a tick the rig ran late splits it (unless the plant is heave-sim's); a cut log, a file that
// is no event log and a directory without one are refused naming the file and the fault.
#include "heave/sysid/log_data.hpp"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>

#include "heave/session/run_directory.hpp"
#include "heave/sim/plant_file.hpp"
#include "heave/status_t.hpp"
#include "heave/sysid/excite.hpp"

namespace heave::sysid {
namespace {

namespace fs = std::filesystem;

class LogDataTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() / ("heave_sysid_log_data_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    fs::create_directories(root_);
    ExciteOptions o;
    o.flaps = 5;
    o.spin_down_s = 6.0;
    ASSERT_TRUE(excite_in_process(sim::shipped_plant(sim::Wing::Rigid), root_ / "run", o, 0.0).ok);
  }
  void TearDown() override { fs::remove_all(root_); }
  fs::path log() const { return root_ / "run" / session::RunDirectory::kLogFile; }
  std::string message(const std::vector<fs::path>& runs) const {
    try {
      (void)load_runs(runs);
    } catch (const DataError& e) {
      return e.what();
    }
    return "";
  }
  fs::path root_;
};

TEST_F(LogDataTest, AnExcitationIsOneSegmentFromTheEndOfCentringWithEveryTick) {
  EXPECT_NO_THROW(check_event_log(log()));
  const LogData d = load_runs({root_ / "run"});
  ASSERT_EQ(d.segments.size(), 1u);
  const auto& s = d.segments.front().samples;
  EXPECT_EQ(d.samples, static_cast<std::int64_t>(s.size()));
  EXPECT_GT(d.trials, 5);
  constexpr std::int8_t kCentering = heave::status_t::CENTERING;
  for (std::size_t i = 1; i < s.size(); ++i) {
    ASSERT_EQ(s[i].tick, s[i - 1].tick + 1) << i;
    ASSERT_NE(s[i].state, kCentering) << i;
    ASSERT_LT(std::abs(s[i].z_m), 0.06) << "centred z only (" << i << ")";
  }
}

// The run's log again, every raw sample from `late_tick` on `late_us` later in rig time: that tick
// came late (a missed deadline) and the plant moved for longer than the one tick the model steps.
void copy_with_late_tick(const fs::path& from, const fs::path& to, std::int64_t late_tick, std::int64_t late_us) {
  fs::create_directories(to.parent_path());
  lcm::LogFile in(from.string(), "r"), out(to.string(), "w");
  ASSERT_TRUE(in.good() && out.good());
  for (const lcm::LogEvent* e = in.readNextEvent(); e; e = in.readNextEvent()) {
    lcm::LogEvent copy = *e;
    heave::raw_batch_t b{};
    std::vector<std::uint8_t> data;
    if (copy.channel == "HEAVE_RAW" && b.decode(e->data, 0, e->datalen) == e->datalen) {
      for (auto& s : b.samples)
        if (s.tick >= late_tick) s.utime += late_us;
      data.resize(static_cast<std::size_t>(b.getEncodedSize()));
      ASSERT_EQ(b.encode(data.data(), 0, static_cast<int>(data.size())), static_cast<int>(data.size()));
      copy.data = data.data();
    }
    ASSERT_EQ(out.writeEvent(&copy), 0);
  }
}

TEST_F(LogDataTest, ALateTickEndsAStretchAndIsCounted) {
  const LogData d = load_runs({root_ / "run"});
  ASSERT_EQ(d.segments.size(), 1u);
  const auto& s = d.segments.front().samples;
  const std::int64_t mid = s[s.size() / 2].tick;
  // Wake-up jitter within kMaxTickSlip_us keeps the stretch whole; a skipped period splits it there.
  copy_with_late_tick(log(), root_ / "jitter" / session::RunDirectory::kLogFile, mid, kMaxTickSlip_us);
  const LogData j = load_runs({root_ / "jitter"});
  EXPECT_EQ(j.segments.size(), 1u);
  EXPECT_EQ(j.off_time_ticks, 0);
  copy_with_late_tick(log(), root_ / "late" / session::RunDirectory::kLogFile, mid, 1000);
  const LogData l = load_runs({root_ / "late"});
  ASSERT_EQ(l.segments.size(), 2u);
  EXPECT_EQ(l.off_time_ticks, 1);
  EXPECT_EQ(l.segments[1].samples.front().tick, mid);
  EXPECT_EQ(l.samples, d.samples) << "a late tick splits, it loses no sample";
  // Against heave-sim (one plant tick per SYNC) the late tick lost no plant time: one stretch.
  const LogData sim = load_runs({root_ / "late"}, {.simulated_plant = true});
  EXPECT_EQ(sim.segments.size(), 1u);
  EXPECT_EQ(sim.off_time_ticks, 1);
}

TEST_F(LogDataTest, ACutLogIsRefusedNamingTheFileAndTheByte) {
  const fs::path cut = root_ / "cut";
  fs::create_directories(cut);
  fs::copy_file(log(), cut / session::RunDirectory::kLogFile);
  fs::resize_file(cut / session::RunDirectory::kLogFile, fs::file_size(log()) - 10);
  const std::string m = message({cut});
  EXPECT_NE(m.find((cut / session::RunDirectory::kLogFile).string() + ": the event log is cut"), std::string::npos)
      << m;
  EXPECT_NE(m.find("at byte"), std::string::npos) << m;
}

TEST_F(LogDataTest, AFileThatIsNoEventLogAndAMissingLogAreRefused) {
  const fs::path bad = root_ / "bad";
  fs::create_directories(bad);
  std::ofstream(bad / session::RunDirectory::kLogFile) << "this is not an LCM event log, it is much too plain text";
  EXPECT_NE(message({bad}).find("sync word"), std::string::npos) << message({bad});
  EXPECT_NE(message({root_ / "none"}).find("no event log"), std::string::npos);
  EXPECT_NE(message({}).find("no run directory"), std::string::npos);
}

}  // namespace
}  // namespace heave::sysid
