// heave plot: learning curves and waveform snapshots rendered by gnuplot.
#include "heave/session/plot.hpp"

#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <limits>
#include <regex>
#include <sstream>

#include "heave/common/waveform.hpp"
#include "heave/session/config.hpp"
#include "heave/session/run_directory.hpp"

namespace heave::session {
namespace fs = std::filesystem;
namespace {

constexpr std::size_t kWindow = 50;      // the moving average's trials
constexpr int kWaveformPoints = 240;     // samples per period in waveforms.dat
constexpr double kRangeQuantile = 0.02;  // the y-range spans the 2nd..98th percentile of the plotted
                                         // values: the spin-up's first flaps do not stretch it
constexpr double kRangePadding = 0.08;   // of that span, above and below
constexpr const char* kCurveDat = "learning_curve.dat";
constexpr const char* kWaveDat = "waveforms.dat";
constexpr const char* kCurvePng = "learning_curve.png";
constexpr const char* kWavePng = "waveforms.png";
constexpr const char* kScript = "plot.gp";
constexpr const char* kGnuplotLog = "gnuplot.log";
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) out.push_back(cell);
  return out;
}

std::string quote(const fs::path& p) {  // for the shell
  std::string s = p.string(), o = "'";
  for (char c : s) o += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return o + "'";
}

std::string gp_string(const std::string& s) {  // a gnuplot single-quoted string
  std::string o;
  for (char c : s) o += c == '\'' ? std::string("''") : std::string(1, c);
  return "'" + o + "'";
}

// gnuplot runs in out_dir, so the script names its files relative to it (plot.hpp).
void run_gnuplot(const fs::path& out_dir) {
  const std::string cmd = "cd " + quote(out_dir) + " && gnuplot " + kScript + " > " + kGnuplotLog + " 2>&1";
  const int rc = std::system(cmd.c_str());
  if (rc == -1 || !WIFEXITED(rc) || WEXITSTATUS(rc) != 0) {
    std::ifstream in(out_dir / kGnuplotLog);
    std::stringstream ss;
    ss << in.rdbuf();
    if (WIFEXITED(rc) && WEXITSTATUS(rc) == 127)
      throw PlotError("gnuplot not found (install Debian's gnuplot-nox: scripts/setup.sh)");
    throw PlotError("gnuplot failed on " + (out_dir / kScript).string() + ": " + ss.str());
  }
}

// The wing (heave demo notes it) and the resume points, from session.log.
void read_notes(const fs::path& dir, RunCurve& r) {
  std::ifstream in(dir / RunDirectory::kNotesFile);
  static const std::regex wing(R"(plant: wing (\w+))"), resume(R"(resume: (\d+) flaps)");
  std::smatch m;
  for (std::string line; std::getline(in, line);) {
    if (std::regex_search(line, m, wing)) r.wing = m[1];
    if (std::regex_search(line, m, resume)) r.resumed_at_flaps.push_back(std::stod(m[1]));
  }
}

bool same_setup(const std::vector<RunCurve>& runs) {
  return std::all_of(runs.begin(), runs.end(), [&](const RunCurve& r) { return r.setup() == runs[0].setup(); });
}

double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(std::lround(q * static_cast<double>(v.size() - 1)))];
}

// "set yrange [lo:hi]" over the finite values and the reference lines.
std::string y_range(std::vector<double> v, const PlotOptions& o) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return "";
  double lo = quantile(v, kRangeQuantile), hi = quantile(v, 1.0 - kRangeQuantile);
  for (const auto& ref : o.references) lo = std::min(lo, ref.reward), hi = std::max(hi, ref.reward);
  const double pad = hi > lo ? kRangePadding * (hi - lo) : std::max(0.1 * std::abs(hi), 1e-3);
  std::ostringstream os;
  os << "set yrange [" << lo - pad << ":" << hi + pad << "]  # the 2nd..98th percentile, padded\n";
  return os.str();
}

// One run: flap reward moving_average [mean_reward_est]. Returns the values the y-range covers.
std::vector<double> write_single_curve(const RunCurve& r, const fs::path& dat) {
  std::ofstream out(dat);
  const auto avg = moving_average(r.rewards, kWindow);
  const bool est = !r.mean_estimates.empty();
  out << "# flap reward moving_average" << (est ? " mean_reward_est" : "") << " (flap: the one the trial ended on)\n";
  for (std::size_t i = 0; i < avg.size(); ++i) {
    out << r.last_flaps[i] << ' ' << r.rewards[i] << ' ' << avg[i];
    if (est) out << ' ' << r.mean_estimates[i];
    out << '\n';
  }
  return r.rewards;
}

// Runs of one setup: the mean and std of their moving averages over the runs that reached each trial.
std::vector<double> write_mean_curve(const std::vector<RunCurve>& runs, const fs::path& dat) {
  std::size_t n_max = 0;
  std::vector<std::vector<double>> smooth;
  for (const auto& r : runs) {
    smooth.push_back(moving_average(r.rewards, kWindow));
    n_max = std::max(n_max, r.rewards.size());
  }
  std::ofstream out(dat);
  out << "# flap mean_of_moving_averages std_across_runs runs (trial i at flap i * flaps per trial; the mean "
         "and std are over the runs that reached trial i)\n";
  std::vector<double> shown;
  for (std::size_t i = 0; i < n_max; ++i) {
    double m = 0.0, s2 = 0.0;
    std::size_t n = 0;
    for (const auto& s : smooth)
      if (i < s.size()) m += s[i], ++n;
    m /= static_cast<double>(n);
    for (const auto& s : smooth)
      if (i < s.size()) s2 += (s[i] - m) * (s[i] - m);
    const double sd = n > 1 ? std::sqrt(s2 / static_cast<double>(n - 1)) : 0.0;
    out << (i + 1) * static_cast<std::size_t>(runs[0].flaps_per_candidate) << ' ' << m << ' ' << sd << ' ' << n << '\n';
    shown.push_back(m - sd);
    shown.push_back(m + sd);
  }
  return shown;
}

// Runs of different setups: one block per run (gnuplot's `index`), flap reward moving_average.
std::vector<double> write_labelled_curves(const std::vector<RunCurve>& runs, const fs::path& dat) {
  std::ofstream out(dat);
  std::vector<double> shown;
  for (std::size_t k = 0; k < runs.size(); ++k) {
    out << (k ? "\n\n" : "") << "# run " << runs[k].name << " (" << runs[k].setup()
        << "): flap reward moving_average\n";
    const auto avg = moving_average(runs[k].rewards, kWindow);
    for (std::size_t i = 0; i < avg.size(); ++i)
      out << runs[k].last_flaps[i] << ' ' << runs[k].rewards[i] << ' ' << avg[i] << '\n';
    shown.insert(shown.end(), avg.begin(), avg.end());
  }
  return shown;
}

Waveform wave(const std::array<double, 5>& p, const RunCurve& r) { return Waveform(p, r.period_s, r.amplitude_m); }

// One run: t_s z_start_m z_middle_m z_end_m z_triangle_m.
void write_single_waveforms(const RunCurve& r, const fs::path& dat) {
  std::ofstream out(dat);
  const std::size_t n = r.means.size();
  const Waveform ws = wave(r.start, r), wm = wave(n ? r.means[n / 2] : r.start, r),
                 we = wave(n ? r.means[n - 1] : r.start, r);
  const Waveform tri = Waveform::from_preset(Preset::Triangle, r.period_s, r.amplitude_m);
  out << "# t_s z_start_m z_middle_m z_end_m z_triangle_m (trials 0, " << n / 2 << ", " << n << "; the triangle "
      << "for reference)\n";
  for (int i = 0; i <= kWaveformPoints; ++i) {
    const double t = r.period_s * i / kWaveformPoints;
    out << t << ' ' << ws.z(t) << ' ' << wm.z(t) << ' ' << we.z(t) << ' ' << tri.z(t) << '\n';
  }
}

// Several runs: phase z_start_m (the first run's) z_end_m of each run, z_triangle_m; over t / T so
// that runs of different periods compare.
void write_several_waveforms(const std::vector<RunCurve>& runs, const fs::path& dat) {
  std::ofstream out(dat);
  out << "# phase(t/T) z_start_m(" << runs[0].name << ")";
  for (const auto& r : runs) out << " z_end_m(" << r.name << ")";
  out << " z_triangle_m\n";
  const RunCurve& first = runs[0];
  const Waveform tri = Waveform::from_preset(Preset::Triangle, 1.0, first.amplitude_m);
  for (int i = 0; i <= kWaveformPoints; ++i) {
    const double phase = static_cast<double>(i) / kWaveformPoints;
    out << phase << ' ' << wave(first.start, first).z(phase * first.period_s);
    for (const auto& r : runs) out << ' ' << wave(r.means.empty() ? r.start : r.means.back(), r).z(phase * r.period_s);
    out << ' ' << tri.z(phase) << '\n';
  }
}

void write_marks_and_references(std::ostream& gp, const std::vector<RunCurve>& runs, const PlotOptions& o,
                                std::string& plot_tail) {
  for (const auto& r : runs)
    for (double x : r.resumed_at_flaps) {
      gp << "set arrow from " << x << ", graph 0 to " << x << ", graph 1 nohead dt 3 lw 1.5 lc rgb '#666666'\n"
         << "set label " << gp_string(runs.size() > 1 ? "resumed (" + r.name + ")" : "resumed") << " at " << x
         << ", graph 0.96 offset 0.4,0 font ',9' tc rgb '#666666'\n";
    }
  for (const auto& ref : o.references) {
    std::ostringstream t;
    t << ref.label << " (" << ref.reward << ")";
    plot_tail += ", \\\n     " + std::to_string(ref.reward) + " with lines dt 4 lw 1.5 title " + gp_string(t.str());
  }
}

void write_waveform_script(std::ostream& gp, const std::vector<RunCurve>& runs);

void write_script(const std::vector<RunCurve>& runs, const std::vector<double>& shown, const PlotOptions& o,
                  const fs::path& script) {
  std::ofstream gp(script);
  gp << "# heave plot: run `gnuplot plot.gp` in this directory to re-make the PNGs.\n"
     << "set terminal pngcairo size 900,560 font 'Sans,11' noenhanced\nset grid\nset key bottom right\n"
     << "set output " << gp_string(kCurvePng)
     << "\nset xlabel 'flap'\nset ylabel 'reward (inverse cost of transport)'\n"
     << y_range(shown, o);
  std::string tail;
  write_marks_and_references(gp, runs, o, tail);
  const std::string dat = gp_string(kCurveDat);
  if (runs.size() == 1) {
    gp << "set title " << gp_string("Learning curve: " + runs[0].name + " (" + runs[0].setup() + ")") << "\n"
       << "plot " << dat << " using 1:2 with points pt 7 ps 0.3 lc rgb '#9999cc' title 'reward per trial', \\\n"
       << "     '' using 1:3 with lines lw 2 lc rgb '#cc3333' title 'moving average (" << kWindow << ")'";
    if (!runs[0].mean_estimates.empty())
      gp << ", \\\n     '' using 1:4 with lines lw 1.5 lc rgb '#339933' title "
            "'mean policy, estimated (the learner''s baseline)'";
  } else if (same_setup(runs)) {
    std::size_t shortest = runs[0].rewards.size(), longest = 0;
    for (const auto& r : runs)
      shortest = std::min(shortest, r.rewards.size()), longest = std::max(longest, r.rewards.size());
    std::string title =
        "Learning curve: mean of " + std::to_string(runs.size()) + " runs +/- 1 std (" + runs[0].setup() + ")";
    if (shortest < longest) title += "; fewer runs after trial " + std::to_string(shortest) + " (column 4 counts them)";
    gp << "set title " << gp_string(title) << "\n"
       << "plot " << dat << " using 1:($2-$3):($2+$3) with filledcurves fs transparent solid 0.25 lc rgb '#3366cc' "
       << "title '+/- 1 std', \\\n"
       << "     '' using 1:2 with lines lw 2 lc rgb '#3366cc' title 'mean moving average (" << kWindow << ")', \\\n"
       << "     '' every 50 using 1:2:3 with yerrorbars pt 7 ps 0.5 lc rgb '#333333' notitle";
  } else {
    gp << "set title "
       << gp_string("Learning curves of " + std::to_string(runs.size()) + " runs of different setups: not averaged")
       << "\nset key bottom right font ',9'\nplot ";
    for (std::size_t k = 0; k < runs.size(); ++k)
      gp << (k ? ", \\\n     " : "") << dat << " index " << k << " using 1:3 with lines lw 2 title "
         << gp_string(runs[k].name + " (" + runs[k].setup() + ")");
  }
  gp << tail << "\nunset arrow\nunset label\nset yrange [*:*]\n";
  write_waveform_script(gp, runs);
}

void write_waveform_script(std::ostream& gp, const std::vector<RunCurve>& runs) {
  gp << "set output " << gp_string(kWavePng) << "\nset ylabel 'z [mm]'\nset key top right\n";
  const std::string wd = gp_string(kWaveDat);
  if (runs.size() == 1) {
    gp << "set title " << gp_string("Waveform during learning: " + runs[0].name) << "\nset xlabel 't [s]'\n"
       << "plot " << wd << " using 1:($2*1000) with lines lw 2 dt 2 title 'start', \\\n"
       << "     '' using 1:($3*1000) with lines lw 2 title 'middle', \\\n"
       << "     '' using 1:($4*1000) with lines lw 3 title 'end', \\\n"
       << "     '' using 1:($5*1000) with lines lw 1 dt 3 lc rgb '#888888' title 'triangle (reference)'\n";
    return;
  }
  gp << "set title " << gp_string("Final mean waveforms of " + std::to_string(runs.size()) + " runs") << "\n"
     << "set xlabel 't / T'\nplot " << wd << " using 1:($2*1000) with lines lw 2 dt 2 title "
     << gp_string("start (" + runs[0].name + ")");
  for (std::size_t k = 0; k < runs.size(); ++k)
    gp << ", \\\n     '' using 1:($" << k + 3 << "*1000) with lines lw 2 title " << gp_string("end: " + runs[k].name);
  gp << ", \\\n     '' using 1:($" << runs.size() + 3
     << "*1000) with lines lw 1 dt 3 lc rgb '#888888' title 'triangle (reference)'\n";
}

}  // namespace

std::string RunCurve::setup() const {
  std::ostringstream os;
  os << "wing " << (wing.empty() ? "?" : wing) << ", T " << period_s << " s, A " << amplitude_m << " m, start ";
  // config.toml keeps the start's knots, and a preset's name only when it has one.
  if (!start_name.empty() && start_name != "custom") return os.str() + start_name;
  os << std::setprecision(3) << "[" << start[0];
  for (std::size_t i = 1; i < start.size(); ++i) os << " " << start[i];
  return os.str() + "]";
}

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
  r.start_name = cfg.policy.start_name;
  std::copy(cfg.policy.start.begin(), cfg.policy.start.end(), r.start.begin());
  r.flaps_per_candidate = cfg.flaps_per_candidate();
  const fs::path csv = dir / RunDirectory::kTrialsCsv;
  std::ifstream in(csv);
  if (!in) throw PlotError(csv.string() + ": missing (the run never finished a trial)");
  std::string line;
  std::getline(in, line);
  const auto header = split(line);
  const auto find = [&](const std::string& name) { return std::find(header.begin(), header.end(), name); };
  const auto col = [&](const std::string& name) {
    if (find(name) == header.end()) throw PlotError(csv.string() + ": no column '" + name + "'");
    return static_cast<std::size_t>(find(name) - header.begin());
  };
  const std::size_t reward_col = col("reward"), mean_col = col("mean1"), flap_col = col("last_flap");
  const bool has_est = find("mean_reward_est") != header.end();  // absent before the column existed
  const std::size_t est_col = has_est ? col("mean_reward_est") : 0;
  while (std::getline(in, line)) {
    const auto cells = split(line);
    if (cells.size() < mean_col + 5) continue;  // a row cut short by a crash
    r.rewards.push_back(std::stod(cells[reward_col]));
    r.last_flaps.push_back(std::stod(cells[flap_col]));
    std::array<double, 5> m{};
    for (std::size_t i = 0; i < 5; ++i) m[i] = std::stod(cells[mean_col + i]);
    r.means.push_back(m);
    if (has_est)
      r.mean_estimates.push_back(cells.size() <= est_col || cells[est_col] == "nan" ? kNaN : std::stod(cells[est_col]));
  }
  if (r.rewards.empty()) throw PlotError(csv.string() + ": no trials yet");
  read_notes(dir, r);
  return r;
}

std::vector<fs::path> plot_runs(const std::vector<fs::path>& run_dirs, const fs::path& out_dir,
                                const PlotOptions& options) {
  if (run_dirs.empty()) throw PlotError("no run directory given");
  std::vector<RunCurve> runs;
  for (const auto& d : run_dirs) runs.push_back(read_run(d));
  for (const auto& ref : options.references)
    if (!std::isfinite(ref.reward)) throw PlotError("reference '" + ref.label + "': the reward is not finite");
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) throw PlotError(out_dir.string() + ": cannot create: " + ec.message());
  const std::vector<double> shown = runs.size() == 1   ? write_single_curve(runs[0], out_dir / kCurveDat)
                                    : same_setup(runs) ? write_mean_curve(runs, out_dir / kCurveDat)
                                                       : write_labelled_curves(runs, out_dir / kCurveDat);
  if (runs.size() == 1)
    write_single_waveforms(runs[0], out_dir / kWaveDat);
  else
    write_several_waveforms(runs, out_dir / kWaveDat);
  write_script(runs, shown, options, out_dir / kScript);
  run_gnuplot(out_dir);
  const fs::path curve_png = out_dir / kCurvePng, wave_png = out_dir / kWavePng;
  for (const auto& p : {curve_png, wave_png})
    if (!fs::exists(p) || fs::file_size(p) == 0) throw PlotError("gnuplot wrote no " + p.string());
  return {curve_png, wave_png};
}

}  // namespace heave::session
