// `heave plot` (plot.hpp): from hand-written run directories, the .dat files hold the expected
// rows and columns (one run: reward and its moving average; several: mean and std across runs;
// waveforms at start / middle / end), gnuplot (Debian's gnuplot-nox) writes real PNGs even into a
// path with a quote in it, and a missing or empty run is refused naming what is wrong.
#include "heave/session/plot.hpp"

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "heave/common/waveform.hpp"
#include "heave/session/run_directory.hpp"

namespace heave::session {
namespace {

namespace fs = std::filesystem;

fs::path base() { return fs::temp_directory_path() / ("heave_plot_" + std::to_string(::getpid())); }

fs::path scratch(const std::string& name) {  // a fresh path under base()
  fs::remove_all(base() / name);
  return base() / name;
}

struct Scratch {
  ~Scratch() { fs::remove_all(base()); }
};

LearnConfig plot_config() {
  LearnConfig c;
  c.run_id = 5;
  c.policy.period_s = 1.0;
  c.policy.amplitude_m = 0.04;
  c.policy.start = Waveform::preset_params(Preset::Triangle);
  c.trial.settle_flaps = 1;  // two flaps per candidate
  return c;
}

// A run directory with one trials.csv row per reward; trial i's learner mean is start + 0.1 i.
fs::path make_run(const std::string& name, const std::vector<double>& rewards) {
  const fs::path d = scratch(name);
  const LearnConfig c = plot_config();
  auto dir = RunDirectory::create(d, c);
  for (std::size_t i = 0; i < rewards.size(); ++i) {
    std::ostringstream row;
    row << std::setprecision(17) << i + 1 << ',' << 2 * (i + 1) << ',' << i + 1 << ',' << rewards[i] << ",1,0,0";
    for (int k = 0; k < 5; ++k) row << ",0.5";
    for (int k = 0; k < 5; ++k)
      row << ',' << c.policy.start[static_cast<std::size_t>(k)] + 0.1 * static_cast<double>(i + 1);
    dir->append_trial_row(row.str() + "\n");
  }
  return d;
}

using Table = std::vector<std::vector<double>>;
Table read_dat(const fs::path& p, std::string* header = nullptr) {
  std::ifstream in(p);
  Table t;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("#", 0) == 0) {
      if (header) *header = line;
      continue;
    }
    std::istringstream is(line);
    std::vector<double> row;
    for (double v; is >> v;) row.push_back(v);
    t.push_back(row);
  }
  return t;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(Plot, ReadRunTakesTheTrialsAndTheConfig) {
  Scratch s;
  const RunCurve r = read_run(make_run("one", {1.0, 2.0, 3.0, 4.5}));
  EXPECT_EQ(r.name, "one");
  EXPECT_EQ(r.rewards, (std::vector<double>{1.0, 2.0, 3.0, 4.5}));
  EXPECT_EQ(r.last_flaps, (std::vector<double>{2, 4, 6, 8}));
  EXPECT_EQ(r.flaps_per_candidate, 2);
  EXPECT_EQ(r.amplitude_m, 0.04);
  ASSERT_EQ(r.means.size(), 4u);
  EXPECT_DOUBLE_EQ(r.means[3][2], Waveform::preset_params(Preset::Triangle)[2] + 0.4);
  EXPECT_EQ(r.start[0], Waveform::preset_params(Preset::Triangle)[0]);
}

TEST(Plot, OneRunWritesItsCurveWaveformsScriptAndPngs) {
  Scratch s;
  const fs::path run = make_run("one", {1.0, 2.0, 3.0, 4.5}), out = scratch("it's out");
  const auto pngs = plot_runs({run}, out);
  ASSERT_EQ(pngs.size(), 2u);
  for (const auto& p : pngs) {
    ASSERT_TRUE(fs::exists(p)) << p;
    EXPECT_EQ(slurp(p).substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8)) << p;
  }
  EXPECT_EQ(pngs[0].filename(), "learning_curve.png");
  EXPECT_EQ(pngs[1].filename(), "waveforms.png");
  const Table curve = read_dat(out / "learning_curve.dat");  // flap reward moving_average
  const Table want = {{2, 1.0, 1.0}, {4, 2.0, 1.5}, {6, 3.0, 2.0}, {8, 4.5, 2.625}};
  EXPECT_EQ(curve, want);

  std::string header;
  const Table wave = read_dat(out / "waveforms.dat", &header);  // t z_start z_middle z_end
  EXPECT_NE(header.find("t_s z_start_m z_middle_m z_end_m"), std::string::npos) << header;
  ASSERT_EQ(wave.size(), 241u);
  const LearnConfig c = plot_config();
  Waveform::Params mid = c.policy.start, end = c.policy.start;
  for (auto& v : mid) v += 0.3;  // means[n / 2]: after the third trial
  for (auto& v : end) v += 0.4;
  const Waveform ws(c.policy.start, 1.0, 0.04), wm(mid, 1.0, 0.04), we(end, 1.0, 0.04);
  double peak = 0.0;
  for (std::size_t i = 0; i < wave.size(); ++i) {  // 6 significant digits in the file
    const auto& row = wave[i];
    const double t = static_cast<double>(i) / 240.0;
    ASSERT_EQ(row.size(), 4u);
    EXPECT_NEAR(row[0], t, 1e-6);
    EXPECT_NEAR(row[1], ws.z(t), 1e-7);
    EXPECT_NEAR(row[2], wm.z(t), 1e-7);
    EXPECT_NEAR(row[3], we.z(t), 1e-7);
    peak = std::max(peak, std::abs(row[1]));
  }
  EXPECT_EQ(wave.front()[0], 0.0);
  EXPECT_EQ(wave.back()[0], 1.0);
  EXPECT_NEAR(peak, 0.04, 1e-6);

  const std::string gp = slurp(out / "plot.gp");
  EXPECT_NE(gp.find("set terminal pngcairo"), std::string::npos);
  EXPECT_NE(gp.find("it''s out/learning_curve.png'"), std::string::npos) << "a quote in a gnuplot string doubles\n"
                                                                         << gp;
  fs::remove_all(out);
}

TEST(Plot, SeveralRunsGiveTheMeanAndStdOfTheirMovingAverages) {
  Scratch s;
  const fs::path a = make_run("a", {1.0, 3.0, 5.0}), b = make_run("b", {3.0, 5.0}), out = scratch("out");
  plot_runs({a, b}, out);
  std::string header;
  const Table curve = read_dat(out / "learning_curve.dat", &header);
  EXPECT_NE(header.find("mean_of_moving_averages std_across_runs"), std::string::npos) << header;
  // Moving averages a: 1, 2; b: 3, 4 (the shorter run sets the length); x = trial * 2 flaps.
  const Table want = {{2, 2.0, std::sqrt(2.0)}, {4, 3.0, std::sqrt(2.0)}};
  ASSERT_EQ(curve.size(), want.size());
  for (std::size_t i = 0; i < want.size(); ++i)
    for (std::size_t k = 0; k < 3; ++k) EXPECT_NEAR(curve[i][k], want[i][k], 1e-5) << i << "," << k;
  EXPECT_TRUE(fs::exists(out / "learning_curve.png"));
}

std::string plot_error(const std::vector<fs::path>& runs) {
  try {
    plot_runs(runs, scratch("never"));  // (scratch() clears it first)
  } catch (const PlotError& e) {
    return e.what();
  }
  return "";
}

TEST(Plot, AMissingOrEmptyRunIsRefusedByName) {
  Scratch s;
  EXPECT_NE(plot_error({}).find("no run directory given"), std::string::npos);
  const fs::path absent = scratch("absent");
  const std::string why = plot_error({absent});
  EXPECT_NE(why.find(absent.string() + " is not a run directory"), std::string::npos) << why;
  const fs::path empty = make_run("empty", {});
  EXPECT_NE(plot_error({empty}).find("trials.csv: no trials yet"), std::string::npos) << plot_error({empty});
  fs::remove(empty / RunDirectory::kTrialsCsv);
  EXPECT_NE(plot_error({empty}).find("trials.csv: missing"), std::string::npos) << plot_error({empty});
  std::ofstream(empty / RunDirectory::kTrialsCsv) << "trial,reward,last_flap\n1,2,3\n";
  EXPECT_NE(plot_error({empty}).find("no column 'mean1'"), std::string::npos) << plot_error({empty});
  // One bad run among good ones: nothing is written.
  EXPECT_NE(plot_error({make_run("good", {1.0}), absent}), "");
  EXPECT_FALSE(fs::exists(base() / "never"));
}

}  // namespace
}  // namespace heave::session
