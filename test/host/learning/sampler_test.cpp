// Gaussian and shell samplers.
#include <cmath>

#include <gtest/gtest.h>

#include "heave/learning/gaussian_sampler.hpp"
#include "heave/learning/shell_sampler.hpp"

namespace heave::learning {
namespace {

TEST(ShellSamplerTest, RadiusIsTheGaussiansMeanNorm) {
  // N = 1: E|z| = σ√(2/π); N = 2: σ√(π/2).
  EXPECT_NEAR(expected_gaussian_norm(1, 2.0), 2.0 * std::sqrt(2.0 / M_PI), 1e-12);
  EXPECT_NEAR(expected_gaussian_norm(2, 1.0), std::sqrt(M_PI / 2.0), 1e-12);
  for (std::size_t n : {1u, 3u, 5u, 12u}) {
    GaussianSampler g(n, 0.3);
    Rng rng(n);
    Eigen::VectorXd z(static_cast<Eigen::Index>(n));
    double sum = 0.0, sum2 = 0.0;
    const int m = 200000;
    for (int i = 0; i < m; ++i) {
      g.sample(rng, z);
      sum += z.norm();
      sum2 += z.squaredNorm();
    }
    const double mean = sum / m, sd = std::sqrt(sum2 / m - mean * mean);
    EXPECT_NEAR(ShellSampler(n, 0.3).radius(), mean, 5.0 * sd / std::sqrt(m)) << "N = " << n;
  }
}

TEST(ShellSamplerTest, DirectionIsUniformAndMagnitudeFixed) {
  const std::size_t n = 4;
  ShellSampler s = ShellSampler::with_radius(n, 0.7);
  Rng rng(2);
  Eigen::VectorXd z(4), mean = Eigen::VectorXd::Zero(4);
  Eigen::MatrixXd second = Eigen::MatrixXd::Zero(4, 4);
  const int m = 200000;
  for (int i = 0; i < m; ++i) {
    s.sample(rng, z);
    ASSERT_NEAR(z.norm(), 0.7, 1e-12);
    mean += z;
    second += z * z.transpose();
  }
  mean /= m;
  second /= m;
  // Uniform on the sphere: mean 0, E[z zᵀ] = R²/N · I.
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(mean[i], 0.0, 5.0 * 0.35 / std::sqrt(m));
    for (int j = 0; j < 4; ++j) EXPECT_NEAR(second(i, j), i == j ? 0.49 / 4 : 0.0, 0.003);
  }
}

TEST(GaussianSamplerTest, PerAxisVarianceAndErrors) {
  Eigen::VectorXd s(3);
  s << 0.1, 0.0, 2.0;
  GaussianSampler g(s);
  Rng rng(4);
  Eigen::VectorXd z(3), v = Eigen::VectorXd::Zero(3);
  const int m = 200000;
  for (int i = 0; i < m; ++i) {
    g.sample(rng, z);
    v += z.cwiseProduct(z);
  }
  v /= m;
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(v[i], s[i] * s[i], 5.0 * s[i] * s[i] * std::sqrt(2.0 / m));
  EXPECT_THROW(GaussianSampler(0, 1.0), std::invalid_argument);
  EXPECT_THROW(GaussianSampler(3, -1.0), std::invalid_argument);
  EXPECT_THROW(GaussianSampler(Eigen::VectorXd::Zero(2)), std::invalid_argument);
  EXPECT_THROW(ShellSampler::with_radius(3, 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace heave::learning
