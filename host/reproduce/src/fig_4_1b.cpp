// Fig. 4-1b (thesis §4.3.1.1): on the 2-D bowl J = wᵀAw, A = diag(5, 1) (the gradient at w = 1 is
// 5:1), σ₁² + σ₂² = 0.1 and σ₁² swept over 0 .. 0.1: the SNR of eq. 4.16 and the mean improvement
// of the first WP update, J(w) − J(w − η (J(w + z) − J(w)) z). Every split uses the same normal
// draws (common random numbers), so neighbouring splits compare to much better than their SEs.
#include <algorithm>

#include <Eigen/Core>

#include "heave/learning/gaussian_sampler.hpp"
#include "heave/learning/random.hpp"
#include "heave/learning/reshape.hpp"
#include "heave/learning/snr.hpp"
#include "heave/reproduce/gnuplot.hpp"
#include "heave/reproduce/parallel.hpp"

#include "figs.hpp"

namespace heave::reproduce::detail {

namespace {

constexpr double kTotalVariance = 0.1;                // σ₁² + σ₂² (thesis)
constexpr double kEta = 0.05;                         // small enough for eq. 4.16's linearisation (2.5 % step)
constexpr int kFullUpdates = 15000, kFullSteps = 40;  // thesis: 15,000 updates per split
constexpr int kQuickUpdates = 4000, kQuickSteps = 20;

// Criterion (fixed before the run). Thesis: "variances which increase the SNR also improve the
// performance of the update." Reproduced: Kendall's concordance of SNR and improvement over all
// pairs of splits is at least kConcordance, and the SNR-optimal split (SLSQP, the learner's
// reshape) is within one sweep step of the best improvement. Partly: concordance at least
// kPartlyConcordance. Else not reproduced.
constexpr double kConcordance = 0.95, kPartlyConcordance = 0.7;

}  // namespace

FigureResult fig_4_1b(const FigureContext& ctx) {
  const bool full = ctx.size == Size::Full;
  const int updates = full ? kFullUpdates : kQuickUpdates, steps = full ? kFullSteps : kQuickSteps;
  Eigen::MatrixXd a(2, 2);
  a << 5.0, 0.0, 0.0, 1.0;
  const Eigen::VectorXd w = Eigen::VectorXd::Ones(2), g = 2.0 * a * w;
  const auto cost = [&](const Eigen::VectorXd& x) { return x.dot(a * x); };
  std::vector<double> snr_v(static_cast<std::size_t>(steps + 1)), gain(snr_v.size()), gain_se(snr_v.size());
  parallel_for(snr_v.size(), ctx.jobs, [&](std::size_t k) {
    const double v1 = kTotalVariance * double(k) / steps;
    Eigen::VectorXd s(2);
    s << std::sqrt(v1), std::sqrt(kTotalVariance - v1);
    snr_v[k] = learning::snr::anisotropic(s, g);
    const learning::GaussianSampler sampler(s);
    learning::Rng rng(31);
    Eigen::VectorXd z(2);
    std::vector<double> d(static_cast<std::size_t>(updates));
    for (double& x : d) {
      sampler.sample(rng, z);
      x = cost(w) - cost(w - kEta * (cost(w + z) - cost(w)) * z);
    }
    const MeanSd m = mean_sd(d);
    gain[k] = m.mean;
    gain_se[k] = m.se;
  });
  learning::ReshapeOptions o;
  o.total_variance = kTotalVariance;
  const double slsqp_v1 = learning::reshape_variances(g, o).variances[0];
  const auto argmax = [](const std::vector<double>& v) {
    return static_cast<int>(std::max_element(v.begin(), v.end()) - v.begin());
  };
  const int best_snr = argmax(snr_v), best_gain = argmax(gain);
  int concordant = 0, pairs = 0;
  for (std::size_t i = 0; i < snr_v.size(); ++i)
    for (std::size_t j = i + 1; j < snr_v.size(); ++j, ++pairs)
      concordant += (snr_v[i] - snr_v[j]) * (gain[i] - gain[j]) > 0.0;
  const double concordance = double(concordant) / pairs;
  const double step_v = kTotalVariance / steps;
  const bool peak_agrees = std::abs(slsqp_v1 - step_v * best_gain) <= step_v * 1.0001;
  std::vector<std::vector<double>> rows;
  for (std::size_t k = 0; k < snr_v.size(); ++k) rows.push_back({step_v * double(k), snr_v[k], gain[k], gain_se[k]});
  FigureResult r;
  write_csv(ctx.out_dir / "4-1b.csv", {"sigma1_sq", "snr_eq416", "first_update_improvement", "improvement_se"}, rows);
  r.files.push_back(ctx.out_dir / "4-1b.csv");
  r.files.push_back(plot_png(
      ctx.out_dir, "4-1b",
      format("set xlabel 'sigma_1^2 (sigma_1^2 + sigma_2^2 = 0.1)'\nset ylabel 'mean improvement of the first "
             "update'\nset y2label 'SNR (eq. 4.16)'\nset y2tics\nset ytics nomirror\nset arrow from %g, graph 0 to "
             "%g, graph 1 nohead dt 3\nplot '4-1b.csv' every ::1 using 1:3:4 with yerrorlines lw 2 title "
             "'improvement', '' every ::1 using 1:2 axes x1y2 with lines lw 2 title 'SNR'",
             slsqp_v1, slsqp_v1)));
  r.thesis =
      "On a 2-D bowl whose gradient is 5× larger in one direction, with σ₁² + σ₂² = 0.1 and σ₁² varied over 0 .. 0.1 "
      "(15,000 updates per split), “variances which increase the SNR also improve the performance of the update” "
      "(§4.3.1.1).";
  r.criterion = format(
      "reproduced if Kendall's concordance of SNR and improvement over all pairs of splits is ≥ %.2f and the SNR "
      "optimum (SLSQP) lies within one sweep step of the best improvement; partly if the concordance is ≥ %.2f.",
      kConcordance, kPartlyConcordance);
  r.size_note = format("%d splits, %d first updates each (common random numbers).", steps + 1, updates);
  r.ours = format(
      "SNR optimum σ₁² = %.4f (SLSQP; sweep %.4f), best mean improvement at σ₁² = %.4f; improvement there %.4f "
      "against %.4f at the isotropic split; concordance %d of %d pairs (%.3f).",
      slsqp_v1, step_v * best_snr, step_v * best_gain, gain[static_cast<std::size_t>(best_gain)],
      gain[static_cast<std::size_t>(steps / 2)], concordant, pairs, concordance);
  r.verdict = concordance >= kConcordance && peak_agrees ? Verdict::Reproduced
              : concordance >= kPartlyConcordance        ? Verdict::Partly
                                                         : Verdict::NotReproduced;
  r.key_ours =
      format("concordance %.2f; best split %.3f vs SNR optimum %.3f", concordance, step_v * best_gain, slsqp_v1);
  r.key_thesis = "higher SNR, better update";
  r.numbers = {{"concordance", concordance},
               {"slsqp_sigma1_sq", slsqp_v1},
               {"best_gain_sigma1_sq", step_v * best_gain},
               {"best_gain", gain[static_cast<std::size_t>(best_gain)]},
               {"isotropic_gain", gain[static_cast<std::size_t>(steps / 2)]}};
  return r;
}

}  // namespace heave::reproduce::detail
