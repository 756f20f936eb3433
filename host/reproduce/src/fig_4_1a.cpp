// Fig. 4-1a (thesis §4.2.2): SNR and cost reduction after 100 WP iterations against N = 2..10, on
// J = wᵀAw from w = 1, A = I and random A, with true gradient descent on A = I as the reference.
// WP is episodic (eq. 4.1), Gaussian, ησ² = 0.02 (a 4 % expected step on A = I, the same step
// gradient descent takes). A random A is (BᵀB/N + I)/2 with B_ij ~ N(0, 1): the thesis drew each
// component from a Gaussian, but such an A is indefinite and its bowl unbounded below, so ours is
// the nearest SPD bowl (eigenvalues about 0.5 .. 2.5). The reduction is in decades, log10(J₀/J₁₀₀).
#include <Eigen/Core>

#include "heave/learning/random.hpp"
#include "heave/learning/snr.hpp"
#include "heave/learning/weight_perturbation.hpp"
#include "heave/reproduce/gnuplot.hpp"
#include "heave/reproduce/parallel.hpp"

#include "figs.hpp"

namespace heave::reproduce::detail {

namespace {

using learning::WeightPerturbation;

constexpr int kMinN = 2, kMaxN = 10, kIterations = 100;
constexpr double kSigma = 0.01, kStepTimesVariance = 0.02;
// Thesis: 15,000 runs per point; 150 random matrices.
constexpr int kFullRuns = 15000, kFullMatrices = 150;
constexpr int kQuickRuns = 600, kQuickMatrices = 30;

// Criterion (fixed before the run). Thesis: "both the SNR and the reduction in cost after running
// WP for 100 iterations decrease monotonically as the number of parameters N increases", for the
// identity and for random cost functions. Reproduced: every step N -> N+1 lowers the mean reduction,
// in both families. Partly: N = 10 is below N = 2 by more than kSeparationSe combined standard errors
// in both families, but some step does not fall. Else not reproduced.
constexpr double kSeparationSe = 3.0;

double bowl(const Eigen::VectorXd& w, const Eigen::MatrixXd& a) { return w.dot(a * w); }

// Mean and SE of log10(J0/J100) over `runs` WP runs (random: `matrices` A's, runs/matrices each).
MeanSd reduction(int n, bool random_a, int runs, int matrices) {
  learning::Rng arng(500 + static_cast<std::uint64_t>(n));
  std::vector<double> r;
  r.reserve(static_cast<std::size_t>(runs));
  Eigen::MatrixXd a = Eigen::MatrixXd::Identity(n, n);
  const int per_matrix = random_a ? std::max(1, runs / matrices) : runs;
  for (int run = 0; run < runs; ++run) {
    if (random_a && run % per_matrix == 0) {
      Eigen::MatrixXd b(n, n);
      for (Eigen::Index i = 0; i < b.size(); ++i) b.data()[i] = arng.normal();
      a = 0.5 * (b.transpose() * b / double(n) + Eigen::MatrixXd::Identity(n, n));
    }
    learning::WeightPerturbationConfig c;
    c.relative_step = false;
    c.initial = Eigen::VectorXd::Ones(n);
    c.sampler = learning::SamplerKind::Gaussian;
    c.baseline = learning::BaselineMode::Episodic;
    c.seed = 1000003ULL * static_cast<std::uint64_t>(n) + static_cast<std::uint64_t>(run) + (random_a ? 1ULL << 40 : 0);
    c.sigma = kSigma;
    c.learning_rate = kStepTimesVariance / (kSigma * kSigma);
    WeightPerturbation wp(c);
    const double j0 = bowl(wp.mean(), a);
    while (wp.updates() < kIterations) {
      const auto ask = wp.ask();
      wp.tell(ask, -bowl(ask.policy, a));
    }
    r.push_back(std::log10(j0 / bowl(wp.mean(), a)));
  }
  return mean_sd(r);
}

}  // namespace

FigureResult fig_4_1a(const FigureContext& ctx) {
  const bool full = ctx.size == Size::Full;
  const int runs = full ? kFullRuns : kQuickRuns, matrices = full ? kFullMatrices : kQuickMatrices;
  constexpr int kPoints = kMaxN - kMinN + 1;
  std::vector<MeanSd> identity(kPoints), random(kPoints);
  parallel_for(2 * kPoints, ctx.jobs, [&](std::size_t k) {
    const int n = kMinN + static_cast<int>(k % kPoints);
    const bool rnd = k >= kPoints;
    (rnd ? random : identity)[k % kPoints] = reduction(n, rnd, runs, matrices);
  });
  // Gradient descent on A = I: w <- (1 - 2ησ²) w, the same expected step, whatever N.
  const double gd = -2.0 * kIterations * std::log10(1.0 - 2.0 * kStepTimesVariance);
  std::vector<std::vector<double>> rows;
  bool monotone = true, identity_monotone = true, random_monotone = true;
  for (int i = 0; i < kPoints; ++i) {
    const int n = kMinN + i;
    rows.push_back({double(n), learning::snr::gaussian(static_cast<std::size_t>(n)), gd, identity[i].mean,
                    identity[i].se, random[i].mean, random[i].se});
    if (i > 0) {
      identity_monotone = identity_monotone && identity[i].mean < identity[i - 1].mean;
      random_monotone = random_monotone && random[i].mean < random[i - 1].mean;
    }
  }
  monotone = identity_monotone && random_monotone;
  const auto separated = [](const MeanSd& lo, const MeanSd& hi) {
    return lo.mean < hi.mean - kSeparationSe * std::hypot(lo.se, hi.se);
  };
  const bool ends = separated(identity.back(), identity.front()) && separated(random.back(), random.front());
  FigureResult r;
  write_csv(ctx.out_dir / "4-1a.csv",
            {"n", "snr_eq411", "gd_identity_decades", "wp_identity_decades", "wp_identity_se", "wp_random_decades",
             "wp_random_se"},
            rows);
  r.files.push_back(ctx.out_dir / "4-1a.csv");
  r.files.push_back(plot_png(ctx.out_dir, "4-1a",
                             "set xlabel 'number of parameters N'\nset ylabel 'cost reduction after 100 updates "
                             "[decades]'\nset y2label 'SNR (eq. 4.11)'\nset y2tics\nset ytics nomirror\n"
                             "set key top right\nplot '4-1a.csv' every ::1 using 1:4:5 with yerrorlines lw 2 "
                             "title 'WP, A = I', '' every ::1 using 1:6:7 with yerrorlines lw 2 title 'WP, random A', "
                             "'' every ::1 using 1:3 with lines dt 2 lw 2 title 'gradient descent, A = I', '' every "
                             "::1 using 1:2 axes x1y2 with linespoints lw 2 title 'SNR 3/(N-1)'"));
  r.thesis =
      "“Both the SNR and the reduction in cost after running WP for 100 iterations decrease monotonically as the "
      "number of parameters N increases”, on the identity cost and on 150 random cost matrices (15,000 runs of 100 "
      "iterations per point), with true gradient descent as the benchmark (§4.2.2).";
  r.criterion = format(
      "reproduced if every step N → N+1 (N = 2..10) lowers the mean reduction for both A = I and random A; partly "
      "if only N = 10 lies below N = 2 by more than %.0f combined SE in both; else not reproduced.",
      kSeparationSe);
  r.size_note = format("%d runs of %d episodic updates per N and family; random A: %d matrices, %d runs each.", runs,
                       kIterations, matrices, std::max(1, runs / matrices));
  r.ours = format(
      "Reduction in decades, A = I: N = 2 %.3f ± %.3f, N = 10 %.3f ± %.3f; random A: N = 2 %.3f ± %.3f, N = 10 %.3f "
      "± %.3f (mean ± SE). Gradient descent: %.3f at every N. Every step falls: A = I %s, random A %s.",
      identity.front().mean, identity.front().se, identity.back().mean, identity.back().se, random.front().mean,
      random.front().se, random.back().mean, random.back().se, gd, identity_monotone ? "yes" : "no",
      random_monotone ? "yes" : "no");
  r.verdict = monotone ? Verdict::Reproduced : ends ? Verdict::Partly : Verdict::NotReproduced;
  r.key_ours =
      format("%.2f → %.2f decades (A = I, N 2 → 10); every step falls: A = I %s, random A %s", identity.front().mean,
             identity.back().mean, identity_monotone ? "yes" : "no", random_monotone ? "yes" : "no");
  r.key_thesis = "monotone decrease with N";
  r.numbers = {{"identity_n2", identity.front().mean},
               {"identity_n10", identity.back().mean},
               {"identity_n2_se", identity.front().se},
               {"identity_n10_se", identity.back().se},
               {"random_n2", random.front().mean},
               {"random_n10", random.back().mean},
               {"random_n2_se", random.front().se},
               {"random_n10_se", random.back().se},
               {"gd", gd},
               {"monotone", monotone ? 1.0 : 0.0},
               {"identity_monotone", identity_monotone ? 1.0 : 0.0},
               {"random_monotone", random_monotone ? 1.0 : 0.0}};
  return r;
}

}  // namespace heave::reproduce::detail
