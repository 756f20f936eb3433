// The SNR closed forms of thesis §4.2 (eqs. 4.11, 4.14, 4.15) checked against the Monte Carlo
// estimator.
#include "heave/learning/snr.hpp"

#include <cmath>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>

#include "heave/learning/gaussian_sampler.hpp"
#include "heave/learning/random.hpp"
#include "heave/learning/shell_sampler.hpp"

namespace heave::learning {
namespace {

snr::Cost quadratic(const Eigen::MatrixXd& a) {
  return [a](const Eigen::VectorXd& w) { return w.dot(a * w); };
}

snr::Cost linear(const Eigen::VectorXd& g) {
  return [g](const Eigen::VectorXd& w) { return g.dot(w); };
}

// Test 1: a quadratic bowl seen with a small σ is linear near w; SNR → 3/(N−1), eq. 4.11.
TEST(SnrTest, GaussianMatchesEq411ForN2To10) {
  for (std::size_t n = 2; n <= 10; ++n) {
    const Eigen::MatrixXd a = Eigen::MatrixXd::Identity(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(n));
    const Eigen::VectorXd w = Eigen::VectorXd::Ones(static_cast<Eigen::Index>(n));
    snr::MonteCarloOptions o;
    o.samples = 400000;
    o.seed = 100 + n;
    const auto r = snr::monte_carlo(quadratic(a), w, 2.0 * w, GaussianSampler(n, 1e-4), o);
    const double expected = snr::gaussian(n);
    std::printf("eq 4.11 N = %zu: MC %.4f ± %.4f, closed %.4f\n", n, r.snr, r.standard_error, expected);
    EXPECT_NEAR(r.snr, expected, 0.03 * expected) << "N = " << n << " SE = " << r.standard_error;
    EXPECT_LT(r.standard_error, 0.01 * expected) << "N = " << n << ": tolerance is not several SE wide";
  }
}

// Test 2: additive noise, eq. 4.14 over a grid of φ; and the random walk, eq. 4.15.
TEST(SnrTest, NoisyGaussianMatchesEq414OverPhiGrid) {
  for (std::size_t n : {2u, 4u, 7u}) {
    const Eigen::VectorXd g = Eigen::VectorXd::LinSpaced(static_cast<Eigen::Index>(n), 1.0, 2.0);
    const double sigma = 0.1;
    for (double phi : {0.0, 0.25, 1.0, 3.0, 10.0}) {
      snr::MonteCarloOptions o;
      o.samples = 400000;
      o.seed = 7 * n + static_cast<std::uint64_t>(phi * 10);
      o.noise_sd = std::sqrt(phi) * sigma * g.norm();
      const auto r = snr::monte_carlo(linear(g), Eigen::VectorXd::Zero(g.size()), g, GaussianSampler(n, sigma), o);
      const double expected = snr::gaussian_noisy(n, phi);
      std::printf("eq 4.14 N = %zu phi = %5.2f: MC %.4f ± %.4f, closed %.4f\n", n, phi, r.snr, r.standard_error,
                  expected);
      EXPECT_NEAR(r.snr, expected, 0.05 * expected) << "N = " << n << " phi = " << phi;
      EXPECT_LT(r.standard_error, 0.015 * expected);
      // A.24 with the physical quantities says the same.
      EXPECT_DOUBLE_EQ(snr::appendix_a24(n, 0.0, o.noise_sd, sigma, g.norm()), expected);
    }
  }
}

TEST(SnrTest, BaselineErrorActsLikeNoiseInA24) {
  // ψ = (J − b)² + σ_ζ²: a constant baseline error of size e is the same as noise of sd e.
  const std::size_t n = 3;
  const Eigen::VectorXd g = Eigen::VectorXd::Ones(3);
  snr::MonteCarloOptions o;
  o.samples = 400000;
  o.seed = 3;
  o.baseline_is_cost = false;
  o.baseline = -0.2;  // J(0) = 0, so J − b = 0.2
  const auto r = snr::monte_carlo(linear(g), Eigen::VectorXd::Zero(3), g, GaussianSampler(n, 0.1), o);
  const double expected = snr::appendix_a24(n, 0.2, 0.0, 0.1, g.norm());
  std::printf("eq A.24 baseline error 0.2: MC %.4f ± %.4f, closed %.4f\n", r.snr, r.standard_error, expected);
  EXPECT_NEAR(r.snr, expected, 0.05 * expected);
  EXPECT_LT(r.standard_error, 0.0167 * expected);                    // the tolerance is ≥ 3 SE
  EXPECT_GT(std::abs(expected - snr::gaussian(n)), 0.2 * expected);  // the offset matters
}

TEST(SnrTest, RandomWalkMatchesEq415) {
  for (std::size_t n = 2; n <= 8; n += 3) {
    // A flat cost plus noise: the update v·z is uncorrelated with the gradient used to project.
    const auto flat = [](const Eigen::VectorXd&) { return 0.0; };
    const Eigen::VectorXd g = Eigen::VectorXd::Unit(static_cast<Eigen::Index>(n), 0) +
                              0.5 * Eigen::VectorXd::Ones(static_cast<Eigen::Index>(n));
    snr::MonteCarloOptions o;
    o.samples = 400000;
    o.seed = 40 + n;
    o.noise_sd = 1.0;
    const auto r = snr::monte_carlo(flat, Eigen::VectorXd::Zero(g.size()), g, GaussianSampler(n, 0.3), o);
    std::printf("eq 4.15 N = %zu: MC %.4f ± %.4f, closed %.4f\n", n, r.snr, r.standard_error, snr::random_walk(n));
    EXPECT_NEAR(r.snr, snr::random_walk(n), 0.05 * snr::random_walk(n)) << "N = " << n;
    EXPECT_LT(r.standard_error, 0.0167 * snr::random_walk(n)) << "N = " << n << ": tolerance is not 3 SE wide";
    EXPECT_DOUBLE_EQ(snr::gaussian_noisy(n, INFINITY), snr::random_walk(n));
  }
}

// Test 3: per-axis σ, eq. 4.16 at random σ and gradients.
TEST(SnrTest, AnisotropicMatchesEq416AtRandomSigmasAndGradients) {
  Rng rng(2024);
  for (std::size_t n = 2; n <= 6; ++n) {
    for (int rep = 0; rep < 3; ++rep) {
      Eigen::VectorXd sig(static_cast<Eigen::Index>(n)), g(static_cast<Eigen::Index>(n));
      for (Eigen::Index i = 0; i < sig.size(); ++i) {
        sig[i] = 0.02 + 0.2 * rng.uniform01();
        g[i] = rng.normal();
      }
      snr::MonteCarloOptions o;
      o.samples = 400000;
      o.seed = 1000 * n + static_cast<std::uint64_t>(rep);
      const auto r = snr::monte_carlo(linear(g), Eigen::VectorXd::Zero(g.size()), g, GaussianSampler(sig), o);
      const double expected = snr::anisotropic(sig, g);
      std::printf("eq 4.16 N = %zu rep %d: MC %.4f ± %.4f, closed %.4f\n", n, rep, r.snr, r.standard_error, expected);
      EXPECT_NEAR(r.snr, expected, 0.05 * expected) << "N = " << n << " rep " << rep << " SE " << r.standard_error;
      EXPECT_LT(r.standard_error, 0.0167 * expected) << "N = " << n << ": tolerance is not 3 SE wide";
    }
  }
}

// Eqs. 4.16 and A.24 together (per-axis σ_i with additive noise of variance ψ), which the CLI's
// `snr mc` prints as its closed form: checked at random σ, gradients and ψ spanning φ ≈ 0.3..10.
TEST(SnrTest, AnisotropicNoisyMatchesMonteCarlo) {
  Rng rng(77);
  for (std::size_t n : {2u, 3u, 5u}) {
    for (double phi_scale : {0.3, 2.0, 10.0}) {
      Eigen::VectorXd sig(static_cast<Eigen::Index>(n)), g(static_cast<Eigen::Index>(n));
      for (Eigen::Index i = 0; i < sig.size(); ++i) {
        sig[i] = 0.02 + 0.2 * rng.uniform01();
        g[i] = rng.normal();
      }
      const double psi = phi_scale * sig.squaredNorm() / static_cast<double>(n) * g.squaredNorm();
      snr::MonteCarloOptions o;
      o.samples = 300000;
      o.seed = 90 * n + static_cast<std::uint64_t>(phi_scale * 10);
      o.noise_sd = std::sqrt(psi);
      const auto r = snr::monte_carlo(linear(g), Eigen::VectorXd::Zero(g.size()), g, GaussianSampler(sig), o);
      const double expected = snr::anisotropic_noisy(sig, g, psi);
      std::printf("eqs 4.16+A.24 N = %zu: MC %.4f ± %.4f, closed %.4f\n", n, r.snr, r.standard_error, expected);
      EXPECT_NEAR(r.snr, expected, 0.05 * expected) << "N = " << n << " phi ~ " << phi_scale;
      EXPECT_LT(r.standard_error, 0.0167 * expected);
      EXPECT_LT(expected, snr::anisotropic(sig, g)) << "noise must lower the SNR";
    }
  }
}

TEST(SnrTest, ClosedFormsAgreeWhereTheyOverlap) {
  for (std::size_t n = 2; n <= 9; ++n) {
    const Eigen::VectorXd g = Eigen::VectorXd::LinSpaced(static_cast<Eigen::Index>(n), -1.0, 3.0);
    const Eigen::VectorXd s = Eigen::VectorXd::Constant(static_cast<Eigen::Index>(n), 0.3);
    EXPECT_NEAR(snr::anisotropic(s, g), snr::gaussian(n), 1e-12);
    const double psi = 0.7;
    const double phi = psi / (0.09 * g.squaredNorm());
    EXPECT_NEAR(snr::anisotropic_noisy(s, g, psi), snr::gaussian_noisy(n, phi), 1e-12);
  }
  EXPECT_THROW(snr::gaussian(1), std::invalid_argument);
  EXPECT_THROW(snr::anisotropic(Eigen::VectorXd::Ones(3), Eigen::VectorXd::Ones(2)), std::invalid_argument);
}

// Test 6 (Fig. 4-3): shell SNR against radius on a 2-D quadratic with noise.
struct Curve {
  std::vector<double> radius, snr;
};

Curve shell_curve(double noise_variance) {
  Eigen::MatrixXd a(2, 2);
  a << 1.0, 0.0, 0.0, 0.5;
  const Eigen::VectorXd w = Eigen::VectorXd::Ones(2);
  const Eigen::VectorXd grad = 2.0 * a * w;
  Curve c;
  for (int k = 0; k <= 24; ++k) {
    const double r = 0.01 * std::pow(10.0, k / 8.0);  // 0.01 .. 10
    snr::MonteCarloOptions o;
    o.samples = 60000;
    o.seed = 600 + static_cast<std::uint64_t>(k);
    o.noise_sd = std::sqrt(noise_variance);
    c.radius.push_back(r);
    c.snr.push_back(snr::monte_carlo(quadratic(a), w, grad, ShellSampler::with_radius(2, r), o).snr);
  }
  return c;
}

TEST(SnrTest, ShellSnrAgainstRadiusHasOneInteriorMaximumThatMovesWithNoise) {
  const std::vector<double> noise = {0.0, 0.05, 0.2, 0.4, 0.65};
  double last_location = 0.0, last_height = INFINITY;
  for (double nv : noise) {
    const Curve c = shell_curve(nv);
    std::size_t best = 0;
    for (std::size_t i = 1; i < c.snr.size(); ++i)
      if (c.snr[i] > c.snr[best]) best = i;
    if (nv == 0.0) {
      EXPECT_NEAR(c.snr.front(), 3.0, 0.1) << "no noise, small radius: the 2-D value 3/(N-1)";
      // No interior maximum without noise: flat at 3 for small radii, then falling.
      EXPECT_LT(c.snr[best], 1.03 * c.snr.front());
      EXPECT_LT(c.snr.back(), 0.7 * c.snr.front());
      for (std::size_t i = 1; i < c.snr.size(); ++i) EXPECT_LT(c.snr[i], 1.03 * c.snr[i - 1]) << i;
    } else {
      EXPECT_NEAR(c.snr.front(), 1.0, 0.05) << "noise " << nv << ", small radius: the random walk's 1/(N-1)";
      EXPECT_GT(best, 0u);
      EXPECT_LT(best, c.snr.size() - 1);
      // One maximum: rises to it and falls after it (beyond MC wiggle of a few %).
      for (std::size_t i = 1; i <= best; ++i) EXPECT_GT(c.snr[i], 0.97 * c.snr[i - 1]) << nv << " " << i;
      for (std::size_t i = best + 1; i < c.snr.size(); ++i) EXPECT_LT(c.snr[i], 1.03 * c.snr[i - 1]) << nv << " " << i;
      EXPECT_GE(c.radius[best], last_location) << "noise " << nv;
      EXPECT_LT(c.snr[best], last_height) << "noise " << nv;
    }
    std::printf("noise variance %.2f: peak SNR %.3f at radius %.3g\n", nv, c.snr[best], c.radius[best]);
    last_location = c.radius[best];
    last_height = c.snr[best];
  }
}

}  // namespace
}  // namespace heave::learning
