// heave plot: learning curves and waveform snapshots rendered by gnuplot.
#include "heave/session/plot.hpp"

#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "heave/common/waveform.hpp"
#include "heave/session/config.hpp"
#include "heave/session/run_directory.hpp"

namespace heave::session {
namespace fs = std::filesystem;
namespace {

constexpr std::size_t kWindow = 50;

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) out.push_back(cell);
  return out;
}

std::string quote(const fs::path& p) {
  std::string s = p.string(), o = "'";
  for (char c : s) o += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return o + "'";
}

std::string gp_string(const fs::path& p) {  // a path inside a gnuplot single-quoted string
  std::string o;
  for (char c : p.string()) o += c == '\'' ? std::string("''") : std::string(1, c);
  return "'" + o + "'";
}

void run_gnuplot(const fs::path& script, const fs::path& log) {
  const std::string cmd = "gnuplot " + quote(script) + " > " + quote(log) + " 2>&1";
  const int rc = std::system(cmd.c_str());
  if (rc == -1 || !WIFEXITED(rc) || WEXITSTATUS(rc) != 0) {
    std::ifstream in(log);
    std::stringstream ss;
    ss << in.rdbuf();
    if (WIFEXITED(rc) && WEXITSTATUS(rc) == 127)
      throw PlotError("gnuplot not found (install Debian's gnuplot-nox: scripts/setup.sh)");
    throw PlotError("gnuplot failed on " + script.string() + ": " + ss.str());
  }
}

void write_curve_data(const std::vector<RunCurve>& runs, const fs::path& dat) {
  std::ofstream out(dat);
  if (runs.size() == 1) {
    const auto avg = moving_average(runs[0].rewards, kWindow);
    out << "# flap reward moving_average (flap: the one the trial ended on)\n";
    for (std::size_t i = 0; i < avg.size(); ++i)
      out << runs[0].last_flaps[i] << ' ' << runs[0].rewards[i] << ' ' << avg[i] << '\n';
    return;
  }
  std::size_t n = runs[0].rewards.size();
  for (const auto& r : runs) n = std::min(n, r.rewards.size());
  std::vector<std::vector<double>> smooth;
  for (const auto& r : runs) smooth.push_back(moving_average(r.rewards, kWindow));
  out << "# flap mean_of_moving_averages std_across_runs (trial i at flap i * flaps per trial)\n";
  for (std::size_t i = 0; i < n; ++i) {
    double m = 0.0, s2 = 0.0;
    for (const auto& s : smooth) m += s[i];
    m /= static_cast<double>(smooth.size());
    for (const auto& s : smooth) s2 += (s[i] - m) * (s[i] - m);
    out << (i + 1) * static_cast<std::size_t>(runs[0].flaps_per_candidate) << ' ' << m << ' '
        << std::sqrt(s2 / static_cast<double>(smooth.size() - 1)) << '\n';
  }
}

void write_waveform_data(const RunCurve& r, const fs::path& dat) {
  std::ofstream out(dat);
  const std::size_t n = r.means.size();
  const std::array<double, 5> mid = n ? r.means[n / 2] : r.start;
  const std::array<double, 5> end = n ? r.means[n - 1] : r.start;
  const Waveform ws(r.start, r.period_s, r.amplitude_m), wm(mid, r.period_s, r.amplitude_m),
      we(end, r.period_s, r.amplitude_m);
  out << "# t_s z_start_m z_middle_m z_end_m (trials 0, " << n / 2 << ", " << n << ")\n";
  for (int i = 0; i <= 240; ++i) {
    const double t = r.period_s * i / 240.0;
    out << t << ' ' << ws.z(t) << ' ' << wm.z(t) << ' ' << we.z(t) << '\n';
  }
}

}  // namespace

std::vector<double> moving_average(const std::vector<double>& v, std::size_t window) {
  std::vector<double> out(v.size());
  double sum = 0.0;
  for (std::size_t i = 0; i < v.size(); ++i) {
    sum += v[i];
    if (i >= window) sum -= v[i - window];
    out[i] = sum / static_cast<double>(std::min(i + 1, window));
  }
  return out;
}

RunCurve read_run(const fs::path& dir) {
  RunCurve r;
  r.name = dir.filename().empty() ? dir.parent_path().filename().string() : dir.filename().string();
  LearnConfig cfg;
  try {
    cfg = load_config((dir / RunDirectory::kConfigFile).string());
  } catch (const ConfigError& e) {
    throw PlotError(dir.string() + " is not a run directory: " + e.what());
  }
  r.period_s = cfg.policy.period_s;
  r.amplitude_m = cfg.policy.amplitude_m;
  std::copy(cfg.policy.start.begin(), cfg.policy.start.end(), r.start.begin());
  r.flaps_per_candidate = cfg.flaps_per_candidate();
  std::ifstream in(dir / RunDirectory::kTrialsCsv);
  if (!in) throw PlotError((dir / RunDirectory::kTrialsCsv).string() + ": missing (the run never finished a trial)");
  std::string line;
  std::getline(in, line);
  const auto header = split(line);
  const auto col = [&](const std::string& name) {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end()) throw PlotError((dir / RunDirectory::kTrialsCsv).string() + ": no column '" + name + "'");
    return static_cast<std::size_t>(it - header.begin());
  };
  const std::size_t reward_col = col("reward"), mean_col = col("mean1"), flap_col = col("last_flap");
  while (std::getline(in, line)) {
    const auto cells = split(line);
    if (cells.size() < mean_col + 5) continue;  // a row cut short by a crash
    r.rewards.push_back(std::stod(cells[reward_col]));
    r.last_flaps.push_back(std::stod(cells[flap_col]));
    std::array<double, 5> m{};
    for (std::size_t i = 0; i < 5; ++i) m[i] = std::stod(cells[mean_col + i]);
    r.means.push_back(m);
  }
  if (r.rewards.empty()) throw PlotError((dir / RunDirectory::kTrialsCsv).string() + ": no trials yet");
  return r;
}

std::vector<fs::path> plot_runs(const std::vector<fs::path>& run_dirs, const fs::path& out_dir) {
  if (run_dirs.empty()) throw PlotError("no run directory given");
  std::vector<RunCurve> runs;
  for (const auto& d : run_dirs) runs.push_back(read_run(d));
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) throw PlotError(out_dir.string() + ": cannot create: " + ec.message());
  const fs::path curve_dat = out_dir / "learning_curve.dat", wave_dat = out_dir / "waveforms.dat";
  const fs::path curve_png = out_dir / "learning_curve.png", wave_png = out_dir / "waveforms.png";
  write_curve_data(runs, curve_dat);
  write_waveform_data(runs[0], wave_dat);
  std::ofstream gp(out_dir / "plot.gp");
  gp << "set terminal pngcairo size 900,560 enhanced font 'Sans,11'\nset grid\nset key bottom right\n";
  gp << "set output " << gp_string(curve_png)
     << "\nset xlabel 'flap'\nset ylabel 'reward (inverse cost of transport)'\n";
  if (runs.size() == 1) {
    gp << "set title 'Learning curve: " << runs[0].name << "'\n";
    gp << "plot " << gp_string(curve_dat)
       << " using 1:2 with points pt 7 ps 0.3 lc rgb '#9999cc' title 'reward per trial', \\\n"
       << "     '' using 1:3 with lines lw 2 lc rgb '#cc3333' title 'moving average (" << kWindow << ")'\n";
  } else {
    gp << "set title 'Learning curve: mean of " << runs.size() << " runs, +/- 1 std'\n";
    gp << "plot " << gp_string(curve_dat)
       << " using 1:($2-$3):($2+$3) with filledcurves fs transparent solid 0.25 lc rgb '#3366cc' title '+/- 1 std', "
          "\\\n"
       << "     '' using 1:2 with lines lw 2 lc rgb '#3366cc' title 'mean moving average (" << kWindow << ")', \\\n"
       << "     '' every 50 using 1:2:3 with yerrorbars pt 7 ps 0.5 lc rgb '#333333' notitle\n";
  }
  gp << "set output " << gp_string(wave_png) << "\nset title 'Waveform during learning: " << runs[0].name << "'\n"
     << "set xlabel 't [s]'\nset ylabel 'z [mm]'\nset key top right\n"
     << "plot " << gp_string(wave_dat) << " using 1:($2*1000) with lines lw 2 dt 2 title 'start', \\\n"
     << "     '' using 1:($3*1000) with lines lw 2 title 'middle', \\\n"
     << "     '' using 1:($4*1000) with lines lw 3 title 'end'\n";
  gp.close();
  run_gnuplot(out_dir / "plot.gp", out_dir / "gnuplot.log");
  for (const auto& p : {curve_png, wave_png})
    if (!fs::exists(p) || fs::file_size(p) == 0) throw PlotError("gnuplot wrote no " + p.string());
  return {curve_png, wave_png};
}

}  // namespace heave::session
