// Fig. 4-4 (thesis §4.3.2.2): shell against Gaussian sampling on the plate, the thesis' protocol
// as `heave bench fig44` runs it (bench::run_fig44: smoothed square start, episodic updates, each
// trial the mean of `flaps_per_trial` flaps after settling, shell radius = the Gaussian sample's
// expected length, everything else equal). Runs are independent, so each is one run_fig44 call
// with its own seed, on its own thread; mean ± 1 std over runs per update.
#include "heave/bench/fig44_protocol.hpp"
#include "heave/reproduce/gnuplot.hpp"
#include "heave/reproduce/parallel.hpp"

#include "figs.hpp"

namespace heave::reproduce::detail {

namespace {

struct Fig44Size {
  int runs, updates, flaps_per_trial;
};
constexpr Fig44Size kFull = {5, 20, 30};  // the thesis: 5 runs, 20 updates, ~30 flaps per trial
constexpr Fig44Size kQuick = {3, 8, 6};

// Criterion (fixed before the run). Thesis: "the shell distribution outperformed Gaussians". Two
// comparisons, shell against Gaussian: (1) the noise-free reward of the final mean policy as a
// fraction of the optimum, mean over runs; (2) the nominal trials' reward averaged over the second
// half of the updates and the runs. Reproduced: shell higher in both. Partly: in one. Else not.

}  // namespace

FigureResult fig_4_4(const FigureContext& ctx) {
  const Fig44Size size = ctx.size == Size::Full ? kFull : kQuick;
  std::vector<bench::Fig44Result> runs(static_cast<std::size_t>(size.runs));
  parallel_for(runs.size(), ctx.jobs, [&](std::size_t i) {
    bench::Fig44Options o;
    o.task = bench::TaskKind::Rigid;
    o.runs = 1;
    o.updates = size.updates;
    o.flaps_per_trial = size.flaps_per_trial;
    o.first_seed = 1 + i;
    runs[i] = bench::run_fig44(o);
  });
  std::vector<std::vector<double>> rows;
  double late_g = 0.0, late_s = 0.0;
  const int half = size.updates / 2;
  for (int k = 0; k < size.updates; ++k) {
    std::vector<double> g, s;
    for (const auto& r : runs) {
      g.push_back(r.gaussian.mean[static_cast<std::size_t>(k)]);
      s.push_back(r.shell.mean[static_cast<std::size_t>(k)]);
    }
    const MeanSd mg = mean_sd(g), ms = mean_sd(s);
    rows.push_back({double(k + 1), mg.mean, mg.sd, ms.mean, ms.sd});
    if (k >= half) {
      late_g += mg.mean / double(size.updates - half);
      late_s += ms.mean / double(size.updates - half);
    }
  }
  std::vector<double> fg, fs;
  for (const auto& r : runs) {
    fg.push_back(r.gaussian.final_fraction.at(0));
    fs.push_back(r.shell.final_fraction.at(0));
  }
  const MeanSd final_g = mean_sd(fg), final_s = mean_sd(fs);
  const int wins = int(final_s.mean > final_g.mean) + int(late_s > late_g);
  FigureResult r;
  write_csv(ctx.out_dir / "4-4.csv", {"update", "gaussian_mean", "gaussian_sd", "shell_mean", "shell_sd"}, rows);
  r.files.push_back(ctx.out_dir / "4-4.csv");
  r.files.push_back(plot_png(ctx.out_dir, "4-4",
                             format("set xlabel 'update'\nset ylabel 'reward of the nominal trial (%d-flap mean)'\n"
                                    "set key bottom right\nplot '4-4.csv' every ::1 using ($1-0.1):2:3 with "
                                    "yerrorlines lw 2 title 'Gaussian', '' every ::1 using ($1+0.1):4:5 with "
                                    "yerrorlines lw 2 title 'shell'",
                                    size.flaps_per_trial)));
  r.thesis =
      "Five averaged runs on the flapping plate with Gaussian or shell sampling, the shell's radius the Gaussian "
      "sample's expected length and all else equal: “the shell distribution outperformed Gaussians in a very practical "
      "task on a very complicated system” (Fig. 4-4).";
  r.criterion =
      "shell against Gaussian on (1) the final mean policy's noise-free reward as a fraction of the optimum (mean over "
      "runs) and (2) the nominal trials' reward over the second half of the updates. Reproduced: shell higher in "
      "both; partly: in one.";
  r.size_note = format("%d runs per sampler, %d episodic updates, %d-flap trials, rigid wing.", size.runs, size.updates,
                       size.flaps_per_trial);
  r.ours = format(
      "Final mean policy, fraction of the optimum: Gaussian %.3f ± %.3f, shell %.3f ± %.3f (mean ± sd). "
      "Nominal reward over the second half: Gaussian %.4f, shell %.4f.",
      final_g.mean, final_g.sd, final_s.mean, final_s.sd, late_g, late_s);
  r.verdict = wins == 2 ? Verdict::Reproduced : wins == 1 ? Verdict::Partly : Verdict::NotReproduced;
  r.key_ours = format("final fraction of optimum: shell %.3f, Gaussian %.3f", final_s.mean, final_g.mean);
  r.key_thesis = "shell better";
  r.numbers = {{"final_gaussian", final_g.mean},
               {"final_shell", final_s.mean},
               {"late_gaussian", late_g},
               {"late_shell", late_s},
               {"wins", wins}};
  return r;
}

}  // namespace heave::reproduce::detail
