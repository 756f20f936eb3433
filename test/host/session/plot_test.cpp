// `heave plot` (plot.hpp): from hand-written run directories, the .dat files hold the expected
// rows and columns (one run: reward, its moving average and the learner's estimate of the mean's
// reward; several of one setup: mean and std over the runs reaching each trial; of different
// setups: one labelled curve each; waveforms: one run's start / middle / end, several runs' own
// ends), the script runs from its own directory, the y-range ignores the spin-up, references and
// resumes are drawn, gnuplot (Debian's gnuplot-nox) writes real PNGs even into a path with a
// quote in it, and a missing or empty run is refused naming what is wrong.
#include "heave/session/plot.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iterator>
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

LearnConfig plot_config(double period_s = 1.0) {
  LearnConfig c;
  c.run_id = 5;
  c.policy.period_s = period_s;
  c.policy.amplitude_m = 0.04;
  c.policy.start = Waveform::preset_params(Preset::Triangle);
  c.trial.settle_flaps = 1;  // two flaps per candidate
  return c;
}

// A run directory with one trials.csv row per reward; trial i's learner mean is start + step i,
// its estimate of the mean's reward the reward minus 0.5.
fs::path make_run(const std::string& name, const std::vector<double>& rewards, double period_s = 1.0,
                  double step = 0.1) {
  const fs::path d = scratch(name);
  const LearnConfig c = plot_config(period_s);
  auto dir = RunDirectory::create(d, c);
  for (std::size_t i = 0; i < rewards.size(); ++i) {
    std::ostringstream row;
    row << std::setprecision(17) << i + 1 << ',' << 2 * (i + 1) << ',' << i + 1 << ',' << rewards[i] << ",1,0,0";
    for (int k = 0; k < 5; ++k) row << ",0.5";
    for (int k = 0; k < 5; ++k)
      row << ',' << c.policy.start[static_cast<std::size_t>(k)] + step * static_cast<double>(i + 1);
    row << ',' << rewards[i] - 0.5;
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
  EXPECT_EQ(r.mean_estimates, (std::vector<double>{0.5, 1.5, 2.5, 4.0}));
  EXPECT_EQ(r.wing, "") << "no note of the plant";
}

TEST(Plot, ReadRunTakesTheWingAndTheResumesFromTheNotes) {
  Scratch s;
  const fs::path d = make_run("noted", {1.0, 2.0});
  std::ofstream(d / RunDirectory::kNotesFile, std::ios::app)
      << "1 plant: wing rubber, shipped plant\n2 resume: 40 flaps and 20 trials so far\n"
      << "3 resume: flap budget 30 -> 40 (--flaps)\n4 resume: 52 flaps and 26 trials so far\n";
  const RunCurve r = read_run(d);
  EXPECT_EQ(r.wing, "rubber");
  EXPECT_EQ(r.resumed_at_flaps, (std::vector<double>{40, 52}));
  EXPECT_NE(r.setup().find("wing rubber"), std::string::npos) << r.setup();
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
  const Table curve = read_dat(out / "learning_curve.dat");  // flap reward moving_average mean_reward_est
  const Table want = {{2, 1.0, 1.0, 0.5}, {4, 2.0, 1.5, 1.5}, {6, 3.0, 2.0, 2.5}, {8, 4.5, 2.625, 4.0}};
  EXPECT_EQ(curve, want);

  std::string header;
  const Table wave = read_dat(out / "waveforms.dat", &header);  // t z_start z_middle z_end
  EXPECT_NE(header.find("t_s z_start_m z_middle_m z_end_m z_triangle_m"), std::string::npos) << header;
  ASSERT_EQ(wave.size(), 241u);
  const LearnConfig c = plot_config();
  Waveform::Params mid = c.policy.start, end = c.policy.start;
  for (auto& v : mid) v += 0.3;  // means[n / 2]: after the third trial
  for (auto& v : end) v += 0.4;
  const Waveform ws(c.policy.start, 1.0, 0.04), wm(mid, 1.0, 0.04), we(end, 1.0, 0.04),
      tri = Waveform::from_preset(Preset::Triangle, 1.0, 0.04);
  double peak = 0.0;
  for (std::size_t i = 0; i < wave.size(); ++i) {  // 6 significant digits in the file
    const auto& row = wave[i];
    const double t = static_cast<double>(i) / 240.0;
    ASSERT_EQ(row.size(), 5u);
    EXPECT_NEAR(row[0], t, 1e-6);
    EXPECT_NEAR(row[1], ws.z(t), 1e-7);
    EXPECT_NEAR(row[2], wm.z(t), 1e-7);
    EXPECT_NEAR(row[3], we.z(t), 1e-7);
    EXPECT_NEAR(row[4], tri.z(t), 1e-7);
    peak = std::max(peak, std::abs(row[1]));
  }
  EXPECT_EQ(wave.front()[0], 0.0);
  EXPECT_EQ(wave.back()[0], 1.0);
  EXPECT_NEAR(peak, 0.04, 1e-6);

  const std::string gp = slurp(out / "plot.gp");
  EXPECT_NE(gp.find("set terminal pngcairo"), std::string::npos);
  EXPECT_NE(gp.find("set output 'learning_curve.png'"), std::string::npos) << "paths relative to the script\n" << gp;
  EXPECT_NE(gp.find("mean policy, estimated"), std::string::npos) << gp;
  EXPECT_NE(gp.find("triangle (reference)"), std::string::npos) << gp;
  fs::remove_all(out);
}

// `cd OUT && gnuplot plot.gp` re-makes the plots, whatever directory heave plot ran in.
TEST(Plot, TheScriptRunsFromItsOwnDirectory) {
  Scratch s;
  const fs::path run = make_run("rel", {1.0, 2.0, 3.0});
  const fs::path cwd = fs::current_path();
  fs::current_path(base());
  plot_runs({"rel"}, "rel/plots");  // relative paths, as a user types them
  fs::current_path(cwd);
  const fs::path out = base() / "rel" / "plots";
  fs::remove(out / "learning_curve.png");
  fs::remove(out / "waveforms.png");
  const std::string cmd = "cd '" + out.string() + "' && gnuplot plot.gp >/dev/null 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << slurp(out / "plot.gp");
  EXPECT_TRUE(fs::exists(out / "learning_curve.png"));
  EXPECT_TRUE(fs::exists(out / "waveforms.png"));
}

// The first trials' spin-up (rewards near 0) does not stretch the y-range over the learning.
TEST(Plot, TheYRangeIgnoresTheSpinUp) {
  Scratch s;
  std::vector<double> rewards{0.01, 0.02};
  for (int i = 0; i < 200; ++i) rewards.push_back(2.0 + 0.001 * i);
  const fs::path out = scratch("yr");
  plot_runs({make_run("spin", rewards)}, out);
  const std::string gp = slurp(out / "plot.gp");
  const auto at = gp.find("set yrange [");
  ASSERT_NE(at, std::string::npos) << gp;
  const double lo = std::stod(gp.substr(at + 12));
  EXPECT_GT(lo, 1.8) << gp.substr(at, 60);
  EXPECT_LT(lo, 2.0) << gp.substr(at, 60);
}

TEST(Plot, ReferencesAndResumesAreDrawn) {
  Scratch s;
  const fs::path run = make_run("ref", {1.0, 2.0, 3.0});
  std::ofstream(run / RunDirectory::kNotesFile, std::ios::app) << "9 resume: 4 flaps and 2 trials so far\n";
  const fs::path out = scratch("refout");
  PlotOptions o;
  o.references = {{"optimum", 3.5}, {"triangle", 2.75}};
  plot_runs({run}, out, o);
  const std::string gp = slurp(out / "plot.gp");
  EXPECT_NE(gp.find("3.500000 with lines dt 4 lw 1.5 title 'optimum (3.5)'"), std::string::npos) << gp;
  EXPECT_NE(gp.find("title 'triangle (2.75)'"), std::string::npos) << gp;
  EXPECT_NE(gp.find("set arrow from 4, graph 0 to 4, graph 1"), std::string::npos) << gp;
  EXPECT_NE(gp.find("set label 'resumed'"), std::string::npos) << gp;
  EXPECT_TRUE(fs::exists(out / "learning_curve.png"));
}

TEST(Plot, SeveralRunsGiveTheMeanAndStdOfTheirMovingAverages) {
  Scratch s;
  const fs::path a = make_run("a", {1.0, 3.0, 5.0}), b = make_run("b", {3.0, 5.0}), out = scratch("out");
  plot_runs({a, b}, out);
  std::string header;
  const Table curve = read_dat(out / "learning_curve.dat", &header);
  EXPECT_NE(header.find("mean_of_moving_averages std_across_runs runs"), std::string::npos) << header;
  // Moving averages a: 1, 2, 3; b: 3, 4; trial 3 is a's alone (not cut to the shorter run, and
  // counted in column 4); x = trial * 2 flaps.
  const Table want = {{2, 2.0, std::sqrt(2.0), 2}, {4, 3.0, std::sqrt(2.0), 2}, {6, 3.0, 0.0, 1}};
  ASSERT_EQ(curve.size(), want.size());
  for (std::size_t i = 0; i < want.size(); ++i)
    for (std::size_t k = 0; k < 4; ++k) EXPECT_NEAR(curve[i][k], want[i][k], 1e-5) << i << "," << k;
  EXPECT_NE(slurp(out / "plot.gp").find("fewer runs after trial 2"), std::string::npos) << slurp(out / "plot.gp");
  EXPECT_TRUE(fs::exists(out / "learning_curve.png"));
}

// Runs of different periods (or wings) are not averaged: one labelled curve each.
TEST(Plot, RunsOfDifferentSetupsAreLabelledNotAveraged) {
  Scratch s;
  const fs::path a = make_run("a", {1.0, 3.0}), b = make_run("b", {5.0, 7.0, 9.0}, 1.5), out = scratch("mixed");
  plot_runs({a, b}, out);
  std::ifstream in(out / "learning_curve.dat");
  std::string all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(all.find("# run a (wing ?, T 1 s, A 0.04 m, start [0.333 0.667 1 0.667 0.333])"), std::string::npos) << all;
  EXPECT_NE(all.find("\n\n\n# run b (wing ?, T 1.5 s"), std::string::npos) << "two gnuplot index blocks\n" << all;
  EXPECT_NE(all.find("6 9 7\n"), std::string::npos) << "b's third trial, its moving average\n" << all;
  const std::string gp = slurp(out / "plot.gp");
  EXPECT_NE(gp.find("not averaged"), std::string::npos) << gp;
  EXPECT_NE(gp.find("index 1 using 1:3"), std::string::npos) << gp;
  EXPECT_EQ(gp.find("mean of 2 runs"), std::string::npos) << gp;
}

// Several runs: waveforms.dat holds each run's own final mean (over t / T), not the first run's.
TEST(Plot, SeveralRunsWaveformsAreEachRunsOwn) {
  Scratch s;
  const fs::path a = make_run("a", {1.0, 2.0}, 1.0, 0.1), b = make_run("b", {1.0, 2.0}, 1.0, -0.1);
  const fs::path out = scratch("waves");
  plot_runs({a, b}, out);
  std::string header;
  const Table wave = read_dat(out / "waveforms.dat", &header);
  EXPECT_NE(header.find("z_end_m(a) z_end_m(b) z_triangle_m"), std::string::npos) << header;
  ASSERT_EQ(wave.size(), 241u);
  const LearnConfig c = plot_config();
  Waveform::Params ea = c.policy.start, eb = c.policy.start;
  for (auto& v : ea) v += 0.2;
  for (auto& v : eb) v -= 0.2;
  const Waveform wa(ea, 1.0, 0.04), wb(eb, 1.0, 0.04);
  double differ = 0.0;
  for (std::size_t i = 0; i < wave.size(); ++i) {
    const double phase = static_cast<double>(i) / 240.0;
    ASSERT_EQ(wave[i].size(), 5u);
    EXPECT_NEAR(wave[i][2], wa.z(phase), 1e-7);
    EXPECT_NEAR(wave[i][3], wb.z(phase), 1e-7);
    differ = std::max(differ, std::abs(wave[i][2] - wave[i][3]));
  }
  EXPECT_GT(differ, 1e-3) << "the two runs' ends are different shapes";
  EXPECT_NE(slurp(out / "plot.gp").find("'end: b'"), std::string::npos);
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
