// `heave plot`: PNGs of learning runs with gnuplot (Debian's gnuplot-nox, pngcairo terminal),
// driven by a script file and a `gnuplot` subprocess. Reads the run directories' trials.csv,
// config.toml and session.log (docs/design.md §6.3).
//   learning_curve.png  reward per trial with its moving average and the learner's estimate of the
//                       mean policy's reward; several runs of one setup: mean ± 1 std across runs
//                       (thesis Fig. 5-1), over the runs still going at each trial; runs of
//                       different setups (wing, period, amplitude, start): one labelled curve each,
//                       never averaged. Reference lines (PlotOptions), a mark where a run resumed.
//   waveforms.png       one run: its mean waveform at the start, the middle and the end (thesis
//                       Fig. 5-2); several: each run's final mean over t / T; the triangle for reference
// The data (.dat) and the script (plot.gp) stay next to the PNGs, with paths relative to that
// directory: `cd OUT && gnuplot plot.gp` re-makes the plots.
#pragma once

#include <array>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "heave/common/error.hpp"

namespace heave::session {

class PlotError : public heave::Error {
 public:
  using heave::Error::Error;
};

struct RunCurve {
  std::string name;
  double period_s = 1.0, amplitude_m = 0.03;
  std::string start_name;                    // config policy.start_name
  std::string wing;                          // from session.log's "plant: wing W" (heave demo); "" unknown
  std::vector<double> rewards;               // per trial
  std::vector<double> last_flaps;            // the flap each trial ended on (x of the curve)
  std::vector<double> mean_estimates;        // trials.csv mean_reward_est (NaN where none); empty: no column
  std::vector<double> resumed_at_flaps;      // session.log's "resume: N flaps": where each resume began
  int flaps_per_candidate = 1;               // flaps each trial's policy ran (settle + counted)
  std::vector<std::array<double, 5>> means;  // learner mean after each trial
  std::array<double, 5> start{};             // the start shape (config)

  // What makes two runs' rewards comparable: wing, period, amplitude, start.
  std::string setup() const;
};

// A horizontal line on the learning curve: an optimum, a preset's reward, ...
struct PlotReference {
  std::string label;
  double reward = 0.0;
};

struct PlotOptions {
  std::vector<PlotReference> references;
};

// Reads one run directory. Throws PlotError naming the file and what was wrong.
RunCurve read_run(const std::filesystem::path& run_dir);

// Moving average over the last `window` values (shorter at the start).
std::vector<double> moving_average(const std::vector<double>& v, std::size_t window);

// Writes the PNGs into out_dir (created). Returns the PNG paths. Throws PlotError when gnuplot is
// missing or fails (with its message).
std::vector<std::filesystem::path> plot_runs(const std::vector<std::filesystem::path>& run_dirs,
                                             const std::filesystem::path& out_dir, const PlotOptions& options = {});

}  // namespace heave::session
