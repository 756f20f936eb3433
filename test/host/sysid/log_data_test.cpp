// log_data.hpp: an excitation's log reads as one segment that starts after centring and holds every
// tick; a cut log, a file that is no event log and a directory without one are refused naming the
// file and the fault.
#include "heave/sysid/log_data.hpp"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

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
