// Reshaping the Gaussian by SLSQP on eq. 4.16 (thesis §4.3.1): constraints, optimality, and the
// better first update.
#include "heave/learning/reshape.hpp"

#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "heave/learning/gaussian_sampler.hpp"
#include "heave/learning/random.hpp"
#include "heave/learning/reshaped_gaussian.hpp"
#include "heave/learning/reshaped_shell.hpp"
#include "heave/learning/snr.hpp"

namespace heave::learning {
namespace {

Eigen::VectorXd random_gradient(Rng& rng, Eigen::Index n) {
  Eigen::VectorXd g(n);
  for (Eigen::Index i = 0; i < n; ++i) g[i] = rng.normal() * std::exp(rng.normal());  // spread magnitudes
  return g;
}

// A random point of {Σ v = C, v ≥ floor}: floor plus a uniform point of the scaled simplex.
Eigen::VectorXd random_feasible(Rng& rng, Eigen::Index n, double c, double floor) {
  Eigen::VectorXd e(n);
  for (Eigen::Index i = 0; i < n; ++i) e[i] = -std::log(1.0 - rng.uniform01());
  return Eigen::VectorXd::Constant(n, floor) + (c - floor * static_cast<double>(n)) * e / e.sum();
}

TEST(ReshapeTest, ConstraintsHoldAndSnrNeverFalls) {
  Rng rng(77);
  for (Eigen::Index n : {2, 3, 5, 8, 20, 50}) {
    for (int rep = 0; rep < 20; ++rep) {
      const Eigen::VectorXd g = random_gradient(rng, n);
      ReshapeOptions o;
      o.total_variance = 0.1 * static_cast<double>(n);
      o.floor_variance = 0.002;
      const auto r = reshape_variances(g, o);
      ASSERT_EQ(r.variances.size(), n);
      EXPECT_NEAR(r.variances.sum(), o.total_variance, 1e-9 * o.total_variance) << "N = " << n;
      EXPECT_GE(r.variances.minCoeff(), o.floor_variance * (1.0 - 1e-12)) << "N = " << n;
      EXPECT_GE(r.snr_after, r.snr_before * (1.0 - 1e-12)) << "N = " << n << " rep " << rep;
      EXPECT_NEAR(r.snr_after, snr::anisotropic(r.variances.cwiseSqrt(), g), 1e-9 * r.snr_after);
    }
  }
}

TEST(ReshapeTest, GradientAlongOneAxisPullsVarianceOntoIt) {
  for (Eigen::Index axis = 0; axis < 4; ++axis) {
    Eigen::VectorXd g = Eigen::VectorXd::Constant(4, 0.01);
    g[axis] = 1.0;
    ReshapeOptions o;
    o.total_variance = 0.4;
    o.floor_variance = 0.01;
    const auto r = reshape_variances(g, o);
    Eigen::Index top = 0;
    r.variances.maxCoeff(&top);
    EXPECT_EQ(top, axis);
    EXPECT_GT(r.variances[axis], 0.5 * o.total_variance);
    EXPECT_GT(r.snr_after, 2.0 * r.snr_before);
  }
}

TEST(ReshapeTest, RandomSearchFindsNothingBetterThanSlsqp) {
  Rng rng(5);
  for (Eigen::Index n : {2, 3, 4, 6, 10}) {
    for (int rep = 0; rep < 5; ++rep) {
      const Eigen::VectorXd g = random_gradient(rng, n);
      ReshapeOptions o;
      o.total_variance = 1.0;
      o.floor_variance = 0.2 / static_cast<double>(n);
      const auto r = reshape_variances(g, o);
      double best_random = 0.0;
      for (int k = 0; k < 20000; ++k) {
        Eigen::VectorXd v = random_feasible(rng, n, o.total_variance, o.floor_variance);
        if (k % 2 == 1) v = 0.5 * (v + r.variances);  // also probe the optimum's neighbourhood
        best_random = std::max(best_random, snr::anisotropic(v.cwiseSqrt(), g));
      }
      EXPECT_LE(best_random, r.snr_after * (1.0 + 1e-7)) << "N = " << n << " rep " << rep;
    }
  }
}

TEST(ReshapeTest, LargeNOptimisesOnlyTheKLargestComponents) {
  Rng rng(9);
  const Eigen::VectorXd g = random_gradient(rng, 100);
  ReshapeOptions o;
  o.total_variance = 10.0;
  o.floor_variance = 0.01;
  o.max_dims = 20;
  const auto r = reshape_variances(g, o);
  int above_floor = 0;
  for (Eigen::Index i = 0; i < 100; ++i) above_floor += r.variances[i] > o.floor_variance * (1 + 1e-9);
  EXPECT_LE(above_floor, 20);
  EXPECT_GT(r.snr_after, r.snr_before);
}

TEST(ReshapeTest, BadInputIsRejectedWithAReason) {
  ReshapeOptions o;
  o.total_variance = 1.0;
  o.floor_variance = 0.5;
  EXPECT_THROW(reshape_variances(Eigen::VectorXd::Ones(3), o), std::invalid_argument);  // 3·0.5 > 1
  o.floor_variance = 0.0;
  o.total_variance = -1.0;
  EXPECT_THROW(reshape_variances(Eigen::VectorXd::Ones(3), o), std::invalid_argument);
  o.total_variance = 1.0;
  EXPECT_THROW(reshape_variances(Eigen::VectorXd::Constant(2, NAN), o), std::invalid_argument);
  try {
    o.floor_variance = 0.5;
    reshape_variances(Eigen::VectorXd::Ones(3), o);
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("floor"), std::string::npos) << e.what();
  }
}

// Test 5 (Fig. 4-1b): on the 2-D bowl J = wᵀAw, A = diag(5, 1), at w = 1 the gradient is 5:1;
// with σ₁² + σ₂² = 0.1 the split maximising eq. 4.16 gives the best mean first-update improvement.
// η is small enough for the linearisation behind eq. 4.16 (E[Δw] = 2.5 % of w at the isotropic
// split); every split uses the same normal draws (common random numbers), so neighbours compare
// to much better than their standard errors.
TEST(ReshapeTest, SnrOptimalSplitGivesBestFirstUpdateOnAnisotropicBowl) {
  Eigen::MatrixXd a(2, 2);
  a << 5.0, 0.0, 0.0, 1.0;
  const Eigen::VectorXd w = Eigen::VectorXd::Ones(2);
  const Eigen::VectorXd g = 2.0 * a * w;
  const auto cost = [&](const Eigen::VectorXd& x) { return x.dot(a * x); };
  const double c = 0.1, eta = 0.05;
  const int steps = 40;
  std::vector<double> improvement, snr_v;
  for (int k = 0; k <= steps; ++k) {
    const double v1 = c * k / steps;
    Eigen::VectorXd s(2);
    s << std::sqrt(v1), std::sqrt(c - v1);
    snr_v.push_back(snr::anisotropic(s, g));
    GaussianSampler sampler(s);
    Rng rng(31);
    Eigen::VectorXd z(2);
    double sum = 0.0;
    const int updates = 40000;
    for (int m = 0; m < updates; ++m) {
      sampler.sample(rng, z);
      const Eigen::VectorXd next = w - eta * (cost(w + z) - cost(w)) * z;
      sum += cost(w) - cost(next);
    }
    improvement.push_back(sum / updates);
  }
  const auto argmax = [](const std::vector<double>& v) {
    return static_cast<int>(std::max_element(v.begin(), v.end()) - v.begin());
  };
  ReshapeOptions o;
  o.total_variance = c;
  const auto r = reshape_variances(g, o);
  const int best_snr = argmax(snr_v), best_improvement = argmax(improvement);
  std::printf("SNR-optimal sigma1^2 = %.4f (SLSQP %.4f); best mean improvement at sigma1^2 = %.4f\n",
              c * best_snr / steps, r.variances[0], c * best_improvement / steps);
  EXPECT_NEAR(r.variances[0], c * best_snr / steps, c / steps);
  EXPECT_LE(std::abs(best_snr - best_improvement), 1);
  // The figure's wider claim: over the whole sweep, a split with a higher SNR gives a larger
  // improvement. Kendall's concordance over all pairs of splits (1 = same ordering).
  int concordant = 0, pairs = 0;
  for (std::size_t i = 0; i < snr_v.size(); ++i)
    for (std::size_t j = i + 1; j < snr_v.size(); ++j, ++pairs)
      concordant += (snr_v[i] - snr_v[j]) * (improvement[i] - improvement[j]) > 0.0;
  std::printf("Kendall concordance of SNR and improvement over the sweep: %d of %d pairs\n", concordant, pairs);
  EXPECT_EQ(concordant, pairs);
  for (int k = 0; k <= steps; k += 4) {
    const auto i = static_cast<std::size_t>(k);
    std::printf("  sigma1^2 %.4f: SNR %.4f, improvement %.5f\n", c * k / steps, snr_v[i], improvement[i]);
  }
  // And it is a real gain over the isotropic split (k = steps / 2).
  EXPECT_GT(improvement[static_cast<std::size_t>(best_improvement)], 1.5 * improvement[steps / 2]);
}

TEST(ReshapedSamplersTest, DrawWithTheReshapedVariances) {
  ReshapedGaussian rg(3, 0.2, 0.05);
  Eigen::VectorXd g(3);
  g << 1.0, 0.1, 0.0;
  rg.set_gradient_estimate(g);
  EXPECT_NEAR(rg.sigmas().squaredNorm(), 3 * 0.04, 1e-12);
  Rng rng(1);
  Eigen::VectorXd z(3), sum2 = Eigen::VectorXd::Zero(3);
  const int m = 200000;
  for (int i = 0; i < m; ++i) {
    rg.sample(rng, z);
    sum2 += z.cwiseProduct(z);
  }
  const Eigen::VectorXd v = rg.sigmas().cwiseProduct(rg.sigmas());
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(sum2[i] / m, v[i], 5.0 * v[i] * std::sqrt(2.0 / m)) << i;
  ReshapedShell rs(3, 0.2, 0.05);
  rs.set_gradient_estimate(g);
  for (int i = 0; i < 100; ++i) {
    rs.sample(rng, z);
    EXPECT_NEAR(z.norm(), rs.radius(), 1e-12);
  }
  // State round trip.
  ReshapedGaussian copy(3, 0.2, 0.05);
  copy.restore_state(rg.save_state());
  EXPECT_EQ(copy.sigmas(), rg.sigmas());
  EXPECT_THROW(copy.restore_state("2 0x1p-4 0x1p-4"), std::invalid_argument);  // wrong dimension
  EXPECT_THROW(rg.set_gradient_estimate(Eigen::VectorXd::Ones(2)), std::invalid_argument);
  const Eigen::VectorXd kept = rg.sigmas();
  rg.set_gradient_estimate(Eigen::VectorXd::Constant(3, NAN));  // a poisoned estimate keeps the last shape
  EXPECT_EQ(rg.sigmas(), kept);
}

}  // namespace
}  // namespace heave::learning
