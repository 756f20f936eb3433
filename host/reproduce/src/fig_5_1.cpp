// Fig. 5-1 (thesis §5.1.1): learning curves on the rigid wing from a sine and from a smoothed
// square, several runs each (5 in the thesis, 1000 flaps), mean ± 1 std across runs of the reward
// per trial (a 20-trial moving average of each run first, as `heave plot` smooths a curve). Every
// run is a whole simulated learning run (learning_run.hpp), its own thread.
#include <array>

#include "heave/common/waveform.hpp"
#include "heave/reproduce/gnuplot.hpp"
#include "heave/reproduce/parallel.hpp"

#include "figs.hpp"
#include "learning_run.hpp"

namespace heave::reproduce::detail {

namespace {

constexpr int kFullRuns = 5, kFullFlaps = 1000;  // the thesis
constexpr int kQuickRuns = 2, kQuickFlaps = 200;
constexpr std::size_t kSmoothing = 20, kPlotEvery = 10;

// Criterion (fixed before the run). Thesis: from several different initial waveforms, "learning
// was completed and the solution well-stabilized after 1000 flapping cycles" and both starts reach
// a solution very similar to each other's. Reproduced: from both starts the mean final policy's
// noise-free reward beats its start by more than kMinGain, and the two starts' mean final rewards
// are within kSameOptimum of each other. Partly: both improve by more than kMinGain. Else not.
constexpr double kMinGain = 0.05, kSameOptimum = 0.03;

}  // namespace

FigureResult fig_5_1(const FigureContext& ctx) {
  const bool full = ctx.size == Size::Full;
  const int runs = full ? kFullRuns : kQuickRuns, flaps = full ? kFullFlaps : kQuickFlaps;
  const std::array<Preset, 2> starts = {Preset::Sine, Preset::Square};
  std::vector<LearningRun> done(2 * static_cast<std::size_t>(runs));
  parallel_for(done.size(), ctx.jobs, [&](std::size_t i) {
    const Preset p = starts[i / static_cast<std::size_t>(runs)];
    const std::uint64_t seed = 1 + i % static_cast<std::size_t>(runs);
    done[i] = run_learning(
        sim::Wing::Rigid, p, flaps, seed,
        ctx.out_dir / "runs" /
            format("5-1-%s-seed%llu", std::string(preset_name(p)).c_str(), static_cast<unsigned long long>(seed)));
  });
  std::size_t trials = SIZE_MAX;
  for (const auto& d : done) trials = std::min(trials, d.curve.rewards.size());
  std::vector<std::vector<double>> smooth;
  for (const auto& d : done) smooth.push_back(session::moving_average(d.curve.rewards, kSmoothing));
  std::vector<std::vector<double>> rows;
  for (std::size_t t = 0; t < trials; ++t) {
    std::vector<double> row = {double(t + 1)};
    for (std::size_t s = 0; s < 2; ++s) {
      std::vector<double> v;
      for (int k = 0; k < runs; ++k) v.push_back(smooth[s * static_cast<std::size_t>(runs) + k][t]);
      const MeanSd m = mean_sd(v);
      row.push_back(m.mean);
      row.push_back(m.sd);
    }
    rows.push_back(row);
  }
  std::array<MeanSd, 2> start{}, final{};
  for (std::size_t s = 0; s < 2; ++s) {
    std::vector<double> r0, rf;
    for (int k = 0; k < runs; ++k) {
      r0.push_back(done[s * static_cast<std::size_t>(runs) + k].start_reward);
      rf.push_back(done[s * static_cast<std::size_t>(runs) + k].final_reward);
    }
    start[s] = mean_sd(r0);
    final[s] = mean_sd(rf);
  }
  const bool improved =
      final[0].mean > (1.0 + kMinGain) * start[0].mean && final[1].mean > (1.0 + kMinGain) * start[1].mean;
  const double gap = std::abs(final[0].mean - final[1].mean) / std::max(final[0].mean, final[1].mean);
  FigureResult r;
  write_csv(ctx.out_dir / "5-1.csv", {"trial", "sine_mean", "sine_sd", "square_mean", "square_sd"}, rows);
  r.files.push_back(ctx.out_dir / "5-1.csv");
  r.files.push_back(plot_png(
      ctx.out_dir, "5-1",
      format(
          "set xlabel 'trial (one flap each)'\nset ylabel 'reward (%zu-trial moving average)'\nset key bottom right\n"
          "plot '5-1.csv' every ::1 using 1:2 with lines lw 2 lc 1 title 'from sine (mean of %d)', '' every "
          "%zu::1 using 1:($2-$3) with points pt 7 ps 0.4 lc 1 notitle, '' every %zu::1 using 1:($2+$3) with "
          "points pt 7 ps 0.4 lc 1 notitle, '' every ::1 using 1:4 with lines lw 2 lc 2 title 'from square (mean of "
          "%d)', '' every %zu::1 using 1:($4-$5) with points pt 7 ps 0.4 lc 2 notitle, '' every %zu::1 using "
          "1:($4+$5) with points pt 7 ps 0.4 lc 2 notitle",
          kSmoothing, runs, kPlotEvery, kPlotEvery, runs, kPlotEvery, kPlotEvery)));
  r.thesis =
      "Five averaged learning curves on the rigid plate from sine and from square waves, ±1 std dotted: “learning was "
      "completed and the solution well-stabilized after 1000 flapping cycles”, convergence in under fifteen minutes "
      "at T = 1 s (Fig. 5-1, §5.1.1).";
  r.criterion = format(
      "reproduced if from both starts the mean final policy's noise-free reward beats the start's by more than %.0f "
      "%% and the two starts' mean final rewards lie within %.0f %% of each other; partly if both improve by more "
      "than %.0f %%.",
      100.0 * kMinGain, 100.0 * kSameOptimum, 100.0 * kMinGain);
  r.size_note = format(
      "%d runs from each start, %d flaps each (one flap per trial), rigid wing, T = 1 s; run "
      "directories under runs/ (`heave plot` reads them).",
      runs, flaps);
  r.ours = format(
      "Noise-free reward, start → final mean policy (mean ± sd over runs): sine %.3f → %.3f ± %.3f, "
      "square %.3f → %.3f ± %.3f; the starts end %.1f %% apart.",
      start[0].mean, final[0].mean, final[0].sd, start[1].mean, final[1].mean, final[1].sd, 100.0 * gap);
  r.verdict = improved && gap <= kSameOptimum ? Verdict::Reproduced
              : improved                      ? Verdict::Partly
                                              : Verdict::NotReproduced;
  r.key_ours =
      format("sine %.2f → %.2f, square %.2f → %.2f", start[0].mean, final[0].mean, start[1].mean, final[1].mean);
  r.key_thesis = "both converge, stable by 1000 flaps";
  r.numbers = {{"sine_start", start[0].mean},
               {"sine_final", final[0].mean},
               {"square_start", start[1].mean},
               {"square_final", final[1].mean},
               {"gap", gap},
               {"trials", double(trials)}};
  return r;
}

}  // namespace heave::reproduce::detail
