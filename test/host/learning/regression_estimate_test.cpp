// Ceres robust regression r ≈ a + gᵀz (thesis §4.3.1.2) and the momentum estimate.
#include <cmath>
#include <cstdio>

#include <Eigen/Cholesky>
#include <gtest/gtest.h>

#include "heave/learning/gradient_estimate.hpp"
#include "heave/learning/random.hpp"

namespace heave::learning {
namespace {

struct Data {
  Eigen::MatrixXd z;
  Eigen::VectorXd r;
};

Data make_data(Rng& rng, const Eigen::VectorXd& g, double a, int m, double noise_sd, double outlier_fraction) {
  Data d{Eigen::MatrixXd(m, g.size()), Eigen::VectorXd(m)};
  for (int i = 0; i < m; ++i) {
    for (Eigen::Index j = 0; j < g.size(); ++j) d.z(i, j) = 0.1 * rng.normal();
    d.r[i] = a + g.dot(d.z.row(i).transpose()) + noise_sd * rng.normal();
    if (rng.uniform01() < outlier_fraction)
      d.r[i] += (rng.uniform01() < 0.5 ? -1.0 : 1.0) * (2.0 + 3.0 * rng.uniform01());
  }
  return d;
}

// Mahalanobis distance² of the error, χ²(N) if the reported covariance is right.
double mahalanobis2(const RegressionFit& f, const Eigen::VectorXd& g) {
  const Eigen::VectorXd e = f.gradient - g;
  return e.dot(f.covariance.ldlt().solve(e));
}

TEST(RegressionEstimateTest, RecoversGradientWithinReportedUncertainty) {
  Rng rng(8);
  const Eigen::Index n = 5;
  Eigen::VectorXd g(n);
  g << 1.0, -2.0, 0.5, 0.0, 3.0;
  // Over many data sets the error's Mahalanobis² should average N (χ² mean) and rarely be large.
  for (auto loss : {RobustLoss::Huber, RobustLoss::Cauchy}) {
    double sum = 0.0;
    int large = 0;
    const int sets = 200;
    for (int s = 0; s < sets; ++s) {
      const Data d = make_data(rng, g, 0.3, 60, 0.05, 0.0);
      const auto f = fit_linear_reward(d.z, d.r, loss);
      const double m2 = mahalanobis2(f, g);
      sum += m2;
      large += m2 > 20.5;  // χ²(5) 99.9 % point
      EXPECT_NEAR(f.intercept, 0.3, 0.05);
    }
    std::printf("%s: mean Mahalanobis² %.2f (χ²(5) mean 5), %d of %d beyond the 99.9 %% point\n",
                loss == RobustLoss::Huber ? "huber" : "cauchy", sum / sets, large, sets);
    // The mean of 200 χ²(5) draws has SE 0.22; allow for the small-sample scale estimate too.
    EXPECT_NEAR(sum / sets, 5.0, 1.0);
    EXPECT_LE(large, 3);
  }
}

TEST(RegressionEstimateTest, NotThrownByTenPercentOutliers) {
  Rng rng(18);
  Eigen::VectorXd g(4);
  g << 2.0, -1.0, 0.5, 1.5;
  double robust_err = 0.0, plain_err = 0.0;
  int within = 0;
  const int sets = 100;
  for (int s = 0; s < sets; ++s) {
    const Data d = make_data(rng, g, 0.0, 80, 0.05, 0.10);
    const auto robust = fit_linear_reward(d.z, d.r, RobustLoss::Cauchy);
    const auto plain = fit_linear_reward(d.z, d.r, RobustLoss::None);
    robust_err += (robust.gradient - g).norm();
    plain_err += (plain.gradient - g).norm();
    within += mahalanobis2(robust, g) < 18.5;  // χ²(4) 99.9 % point
  }
  std::printf("mean |g error|: cauchy %.4f, plain least squares %.4f; %d of %d within the 99.9 %% ellipse\n",
              robust_err / sets, plain_err / sets, within, sets);
  EXPECT_LT(robust_err, 0.2 * plain_err);
  EXPECT_GE(within, 95);
}

TEST(RegressionEstimateTest, WindowAndErrors) {
  RegressionEstimate est(2, 6);
  Rng rng(1);
  EXPECT_FALSE(est.ready());
  for (int i = 0; i < 10; ++i) {
    Eigen::VectorXd z(2);
    z << rng.normal(), rng.normal();
    est.observe(z, 3.0 * z[0] - z[1], Eigen::VectorXd::Zero(2));
  }
  EXPECT_TRUE(est.ready());
  EXPECT_TRUE(est.gradient().isApprox(Eigen::Vector2d(3.0, -1.0), 1e-6));
  RegressionEstimate copy(2, 6);
  copy.restore_state(est.save_state());
  EXPECT_EQ(copy.save_state(), est.save_state());
  EXPECT_THROW(fit_linear_reward(Eigen::MatrixXd::Zero(3, 2), Eigen::VectorXd::Zero(3)), std::invalid_argument);
  EXPECT_THROW(RegressionEstimate(5, 4), std::invalid_argument);
}

TEST(MomentumEstimateTest, DecayingAverageOfUpdates) {
  MomentumEstimate m(2, 0.5);
  m.observe(Eigen::VectorXd::Zero(2), 0.0, Eigen::Vector2d(2.0, 0.0));
  EXPECT_EQ(m.gradient(), Eigen::Vector2d(2.0, 0.0));
  m.observe(Eigen::VectorXd::Zero(2), 0.0, Eigen::Vector2d(0.0, 4.0));
  EXPECT_EQ(m.gradient(), Eigen::Vector2d(1.0, 2.0));
  MomentumEstimate copy(2, 0.5);
  copy.restore_state(m.save_state());
  EXPECT_EQ(copy.gradient(), m.gradient());
  EXPECT_THROW(MomentumEstimate(2, 1.0), std::invalid_argument);
}

}  // namespace
}  // namespace heave::learning
