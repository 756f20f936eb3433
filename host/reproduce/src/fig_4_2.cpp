// Fig. 4-2 (thesis §4.3.1.2): cart-pole swing-up (heave/cartpole: a barycentric feedback policy
// over (θ, θ̇), cost = weighted actuation + squared distance from upright), learnt by episodic WP
// with a symmetric Gaussian against the SNR-reshaped Gaussian of the same total variance (the
// learner's ReshapedGaussian: momentum gradient estimate, reshaping from trial 8, SLSQP on the 20
// largest directions). Mean ± 1 std of the cost over many independent runs per update.
#include "heave/cartpole/swing_up.hpp"
#include "heave/learning/weight_perturbation.hpp"
#include "heave/reproduce/gnuplot.hpp"
#include "heave/reproduce/parallel.hpp"

#include "figs.hpp"

namespace heave::reproduce::detail {

namespace {

constexpr int kFullRuns = 200, kFullUpdates = 200;  // the thesis: 200 curves
constexpr int kQuickRuns = 16, kQuickUpdates = 60;
// σ per node (the Gaussian's; total variance N σ² for both samplers) and η of eq. 4.1 on the reward
// −J (absolute step): the best final cost of the symmetric Gaussian alone over σ ∈ {0.5, 1, 2} N ×
// η ∈ {1, 5, 20} at the quick size, chosen for the baseline sampler, not for the comparison.
constexpr double kSigma_N = 1.0;
constexpr double kEta = 5.0;

// Criterion (fixed before the run). Thesis: "the superior performance of the reshaped distribution
// over a symmetric Gaussian using the same total variance". Reproduced: the reshaped runs' mean
// cost at the last update is below the Gaussian's by more than kSeparationSe combined standard
// errors, and their mean over the second half of the updates is below too. Partly: one of the two.
// Else not reproduced.
constexpr double kSeparationSe = 2.0;

std::vector<double> learn(const cartpole::SwingUp& task, learning::SamplerKind sampler, int updates,
                          std::uint64_t seed) {
  const auto n = static_cast<Eigen::Index>(task.parameters());
  const double max_f = task.options().max_force_N;
  learning::WeightPerturbationConfig c;
  c.initial = Eigen::VectorXd::Zero(n);
  c.lower = Eigen::VectorXd::Constant(n, -max_f);
  c.upper = Eigen::VectorXd::Constant(n, max_f);
  c.relative_step = false;
  c.sigma = kSigma_N;
  c.learning_rate = kEta;
  c.baseline = learning::BaselineMode::Episodic;
  c.sampler = sampler;
  c.estimate = learning::EstimateKind::Momentum;
  c.first_reshaped_trial = 8;
  c.max_reshape_dims = 20;
  c.seed = seed;
  learning::WeightPerturbation wp(c);
  std::vector<double> cost;
  while (static_cast<int>(cost.size()) < updates) {
    const auto ask = wp.ask();
    const double j = task.cost(ask.policy);
    if (ask.kind == learning::Ask::Kind::Nominal) cost.push_back(j);
    wp.tell(ask, -j);
  }
  return cost;
}

}  // namespace

FigureResult fig_4_2(const FigureContext& ctx) {
  const bool full = ctx.size == Size::Full;
  const int runs = full ? kFullRuns : kQuickRuns, updates = full ? kFullUpdates : kQuickUpdates;
  const cartpole::SwingUp task;
  std::vector<std::vector<double>> gauss(static_cast<std::size_t>(runs)), shaped(gauss.size());
  parallel_for(2 * gauss.size(), ctx.jobs, [&](std::size_t i) {
    const bool reshaped = i >= gauss.size();
    const std::size_t run = i % gauss.size();
    (reshaped ? shaped : gauss)[run] =
        learn(task, reshaped ? learning::SamplerKind::ReshapedGaussian : learning::SamplerKind::Gaussian, updates,
              1 + run);  // the same seed for both: the same first draws
  });
  std::vector<std::vector<double>> rows;
  std::vector<MeanSd> mg, ms;
  for (int k = 0; k < updates; ++k) {
    std::vector<double> g, s;
    for (std::size_t r = 0; r < gauss.size(); ++r) {
      g.push_back(gauss[r][static_cast<std::size_t>(k)]);
      s.push_back(shaped[r][static_cast<std::size_t>(k)]);
    }
    mg.push_back(mean_sd(g));
    ms.push_back(mean_sd(s));
    rows.push_back({double(k + 1), mg.back().mean, mg.back().sd, ms.back().mean, ms.back().sd});
  }
  double late_g = 0.0, late_s = 0.0;
  const int second_half = updates - updates / 2;  // updates counted in the late means
  for (int k = updates / 2; k < updates; ++k) {
    late_g += mg[static_cast<std::size_t>(k)].mean;
    late_s += ms[static_cast<std::size_t>(k)].mean;
  }
  const MeanSd& end_g = mg.back();
  const MeanSd& end_s = ms.back();
  const bool end_better = end_s.mean < end_g.mean - kSeparationSe * std::hypot(end_s.se, end_g.se);
  const bool late_better = late_s < late_g;
  FigureResult r;
  write_csv(ctx.out_dir / "4-2.csv", {"update", "gaussian_mean", "gaussian_sd", "reshaped_mean", "reshaped_sd"}, rows);
  r.files.push_back(ctx.out_dir / "4-2.csv");
  r.files.push_back(plot_png(ctx.out_dir, "4-2",
                             format("set xlabel 'trial (episodic update)'\nset ylabel 'cost'\nset key top right\n"
                                    "set style fill transparent solid 0.25 noborder\nplot '4-2.csv' every ::1 using "
                                    "1:($2-$3):($2+$3) with filledcurves lc rgb 'blue' title 'Gaussian ± 1 std', '' "
                                    "every ::1 using 1:($4-$5):($4+$5) with filledcurves lc rgb 'red' title 'reshaped "
                                    "± 1 std', '' every ::1 using 1:2 with lines lw 2 lc rgb 'blue' title 'Gaussian "
                                    "(mean of %d)', '' every ::1 using 1:4 with lines lw 2 lc rgb 'red' title "
                                    "'reshaped (mean of %d)'",
                                    runs, runs)));
  r.thesis =
      "Cart-pole swing-up, cost a weighted sum of actuation and squared distance from upright, 200 curves: the "
      "Gaussian reshaped by the SNR (SQP on the ~20 largest directions, from the eighth trial, momentum gradient "
      "estimate) shows “superior performance … over a symmetric Gaussian using the same total variance” (Fig. 4-2).";
  r.criterion = format(
      "reproduced if the reshaped runs' mean cost at the last update is below the Gaussian's by more than %.0f "
      "combined "
      "SE and their mean over the second half of the updates is below too; partly if one of the two.",
      kSeparationSe);
  r.size_note = format(
      "%d runs per sampler of %d episodic updates; policy %zu node forces (9 angles × 7 rates), σ = "
      "%.2f N per node, η = %.3f; hanging cost %.1f.",
      runs, updates, task.parameters(), kSigma_N, kEta, task.hanging_cost());
  r.ours = format(
      "Mean cost ± sd, first → last update: Gaussian %.2f → %.2f ± %.2f, reshaped %.2f → %.2f ± %.2f; "
      "second-half means %.2f and %.2f.",
      mg.front().mean, end_g.mean, end_g.sd, ms.front().mean, end_s.mean, end_s.sd, late_g / double(second_half),
      late_s / double(second_half));
  r.verdict = end_better && late_better   ? Verdict::Reproduced
              : end_better || late_better ? Verdict::Partly
                                          : Verdict::NotReproduced;
  r.key_ours = format("final cost: reshaped %.2f, Gaussian %.2f", end_s.mean, end_g.mean);
  r.key_thesis = "reshaped lower";
  r.numbers = {{"start_cost", mg.front().mean}, {"gaussian_final", end_g.mean},  {"reshaped_final", end_s.mean},
               {"gaussian_final_se", end_g.se}, {"reshaped_final_se", end_s.se}, {"hanging", task.hanging_cost()}};
  return r;
}

}  // namespace heave::reproduce::detail
