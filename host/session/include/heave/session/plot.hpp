// `heave plot`: PNGs of learning runs with gnuplot (Debian's gnuplot-nox, pngcairo terminal),
// driven by a script file and a `gnuplot` subprocess. Reads the run directories' trials.csv and
// config.toml.
//   learning_curve.png  reward per trial with its moving average; several runs: mean ± 1 std
//                       across runs (thesis Fig. 5-1)
//   waveforms.png       the mean waveform at the start, the middle and the end of the first run
//                       (thesis Fig. 5-2)
// The data (.dat) and the script (plot.gp) stay next to the PNGs so a plot can be re-made by hand.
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
  std::vector<double> rewards;               // per trial
  std::vector<double> last_flaps;            // the flap each trial ended on (x of the curve)
  int flaps_per_candidate = 1;               // flaps each trial's policy ran (settle + counted)
  std::vector<std::array<double, 5>> means;  // learner mean after each trial
  std::array<double, 5> start{};             // the start shape (config)
};

// Reads one run directory. Throws PlotError naming the file and what was wrong.
RunCurve read_run(const std::filesystem::path& run_dir);

// Moving average over the last `window` values (shorter at the start).
std::vector<double> moving_average(const std::vector<double>& v, std::size_t window);

// Writes the PNGs into out_dir (created). Returns the PNG paths. Throws PlotError when gnuplot is
// missing or fails (with its message).
std::vector<std::filesystem::path> plot_runs(const std::vector<std::filesystem::path>& run_dirs,
                                             const std::filesystem::path& out_dir);

}  // namespace heave::session
