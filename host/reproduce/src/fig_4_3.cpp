// Fig. 4-3 (thesis §4.3.2): the SNR of shell sampling (uniform in angle, fixed length) against its
// radius on the 2-D bowl J = wᵀAw, A = diag(1, 0.5), at w = 1, for additive noise variances 0 ..
// 0.65, by Monte Carlo (learning::snr::monte_carlo, the estimator the closed forms are checked by).
#include <Eigen/Core>

#include "heave/learning/shell_sampler.hpp"
#include "heave/learning/snr.hpp"
#include "heave/reproduce/gnuplot.hpp"
#include "heave/reproduce/parallel.hpp"

#include "figs.hpp"

namespace heave::reproduce::detail {

namespace {

const std::vector<double> kNoiseVariances = {0.0, 0.05, 0.2, 0.4, 0.65};  // thesis: 0 .. 0.65
constexpr int kRadii = 25;                                                // 0.01 .. 10, 8 per decade
constexpr std::size_t kFullSamples = 200000, kQuickSamples = 20000;

// Criterion (fixed before the run). Thesis: each noisy curve has a unique maximum; with more noise
// the best radius is larger and the best SNR lower; without noise the small-radius SNR approaches
// the 2-D value 3, and with noise the random walk's 1. Five checks: (1) noise-free small-radius SNR
// within kTolerance3 of 3; (2) every noisy small-radius SNR within kTolerance1 of 1; (3) every noisy
// curve's maximum is interior; (4) its radius does not fall as noise grows; (5) its height falls.
// Reproduced: all five. Partly: at least three. Else not reproduced.
constexpr double kTolerance3 = 0.15, kTolerance1 = 0.1;

}  // namespace

FigureResult fig_4_3(const FigureContext& ctx) {
  const std::size_t samples = ctx.size == Size::Full ? kFullSamples : kQuickSamples;
  Eigen::MatrixXd a(2, 2);
  a << 1.0, 0.0, 0.0, 0.5;
  const Eigen::VectorXd w = Eigen::VectorXd::Ones(2), grad = 2.0 * a * w;
  const learning::snr::Cost cost = [a](const Eigen::VectorXd& x) { return x.dot(a * x); };
  std::vector<double> radius(kRadii);
  for (int k = 0; k < kRadii; ++k) radius[static_cast<std::size_t>(k)] = 0.01 * std::pow(10.0, k / 8.0);
  const std::size_t curves = kNoiseVariances.size();
  std::vector<std::vector<double>> snr(curves, std::vector<double>(kRadii));
  parallel_for(curves * kRadii, ctx.jobs, [&](std::size_t i) {
    const std::size_t c = i / kRadii, k = i % kRadii;
    learning::snr::MonteCarloOptions o;
    o.samples = samples;
    o.seed = 600 + k + 1000 * c;
    o.noise_sd = std::sqrt(kNoiseVariances[c]);
    snr[c][k] = learning::snr::monte_carlo(cost, w, grad, learning::ShellSampler::with_radius(2, radius[k]), o).snr;
  });
  bool small3 = std::abs(snr[0][0] - 3.0) <= kTolerance3, small1 = true, interior = true, moves = true, falls = true;
  std::vector<double> best_r(curves), best_s(curves);
  for (std::size_t c = 0; c < curves; ++c) {
    const auto it = std::max_element(snr[c].begin(), snr[c].end());
    const auto b = static_cast<std::size_t>(it - snr[c].begin());
    best_r[c] = radius[b];
    best_s[c] = *it;
    if (c == 0) continue;
    small1 = small1 && std::abs(snr[c][0] - 1.0) <= kTolerance1;
    interior = interior && b > 0 && b + 1 < radius.size();
    if (c > 1) {
      moves = moves && best_r[c] >= best_r[c - 1];
      falls = falls && best_s[c] < best_s[c - 1];
    }
  }
  const int passed = int(small3) + int(small1) + int(interior) + int(moves) + int(falls);
  std::vector<std::vector<double>> rows;
  std::vector<std::string> header = {"radius"};
  for (double nv : kNoiseVariances) header.push_back(format("snr_noise_%.2f", nv));
  for (std::size_t k = 0; k < radius.size(); ++k) {
    std::vector<double> row = {radius[k]};
    for (std::size_t c = 0; c < curves; ++c) row.push_back(snr[c][k]);
    rows.push_back(row);
  }
  FigureResult r;
  write_csv(ctx.out_dir / "4-3.csv", header, rows);
  r.files.push_back(ctx.out_dir / "4-3.csv");
  std::string plot = "set logscale x\nset xlabel 'sampling magnitude (shell radius)'\nset ylabel 'SNR'\nplot ";
  for (std::size_t c = 0; c < curves; ++c)
    plot += format("%s'4-3.csv' every ::1 using 1:%zu with linespoints lw 2 title 'noise variance %.2f'", c ? ", " : "",
                   c + 2, kNoiseVariances[c]);
  r.files.push_back(plot_png(ctx.out_dir, "4-3", plot));
  r.thesis =
      "“As the noise is increased, the sampling magnitude producing the maximum SNR is larger and the SNR achieved is "
      "lower”; each noisy case has a unique maximum; without noise the smallest magnitude approaches the 2-D value 3, "
      "and with noise small magnitudes approach the random walk's 1 (noise variances 0 .. 0.65, Fig. 4-3).";
  r.criterion = format(
      "five checks: noise-free small-radius SNR within %.2f of 3; noisy small-radius SNRs within %.2f of 1; every "
      "noisy maximum interior; its radius non-decreasing and its height falling with noise. Reproduced: all five; "
      "partly: at least three.",
      kTolerance3, kTolerance1);
  r.size_note = format("%zu noise levels × %d radii, %zu Monte Carlo samples each.", curves, kRadii, samples);
  std::string peaks;
  for (std::size_t c = 0; c < curves; ++c)
    peaks += format("%s%.2f: %.3f at %.3g", c ? "; " : "", kNoiseVariances[c], best_s[c], best_r[c]);
  r.ours = format(
      "Noise-free small-radius SNR %.3f; smallest-radius SNR at noise 0.65 %.3f. Peak SNR at radius, per "
      "noise variance: %s. Checks passed: %d of 5.",
      snr[0][0], snr[curves - 1][0], peaks.c_str(), passed);
  r.verdict = passed == 5 ? Verdict::Reproduced : passed >= 3 ? Verdict::Partly : Verdict::NotReproduced;
  r.key_ours = format("peak radius %.3g → %.3g, SNR %.2f → %.2f (noise 0.05 → 0.65)", best_r[1], best_r[curves - 1],
                      best_s[1], best_s[curves - 1]);
  r.key_thesis = "peak moves out and down with noise; 3 and 1 at small radius";
  r.numbers = {{"checks_passed", passed},
               {"snr_small_noise_free", snr[0][0]},
               {"snr_small_noisy", snr[curves - 1][0]},
               {"peak_radius_low_noise", best_r[1]},
               {"peak_radius_high_noise", best_r[curves - 1]},
               {"peak_snr_low_noise", best_s[1]},
               {"peak_snr_high_noise", best_s[curves - 1]}};
  return r;
}

}  // namespace heave::reproduce::detail
