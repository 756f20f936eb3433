// The model prior in the learner (weight_perturbation.hpp, "Model prior"; docs/design.md §6.5): the
// reshaping sampler is shaped by the prior from the first draw (no isotropic warm-up), the prior's
// weight decays as 1/(1 + n/n0), the learner's own estimate takes over the shape, and save/restore
// stay exact with a prior.
#include <cmath>

#include <gtest/gtest.h>

#include "heave/learning/reshape.hpp"
#include "heave/learning/weight_perturbation.hpp"

namespace heave::learning {
namespace {

constexpr int kN = 5;

WeightPerturbationConfig config_with_prior(const Eigen::VectorXd& prior) {
  auto c = WeightPerturbation::thesis_default(Eigen::VectorXd::Constant(kN, 0.5));
  c.prior_gradient = prior;
  c.prior_trials = 10.0;
  return c;
}

Eigen::VectorXd axis(int i, double v = 1.0) {
  Eigen::VectorXd e = Eigen::VectorXd::Zero(kN);
  e[i] = v;
  return e;
}

// A noise-free linear reward that rises along knot `i` only.
double linear_reward(const Eigen::VectorXd& w, int i) { return 2.0 + 4.0 * w[i]; }

TEST(WeightPerturbationPrior, ReshapesFromTheFirstDrawAlongThePrior) {
  WeightPerturbation with(config_with_prior(axis(1)));
  WeightPerturbation without(WeightPerturbation::thesis_default(Eigen::VectorXd::Constant(kN, 0.5)));
  const Eigen::VectorXd s = with.sampler().sigmas();
  EXPECT_GT(s[1], 2.0 * s[0]) << "the prior's axis gets the variance before any trial";
  const Eigen::VectorXd iso = without.sampler().sigmas();
  EXPECT_NEAR(iso[1], iso[0], 1e-15) << "without a prior the first draws are isotropic (the warm-up)";
  EXPECT_NEAR(s.squaredNorm(), iso.squaredNorm(), 1e-9) << "the same total variance C";
}

TEST(WeightPerturbationPrior, ThePriorsWeightDecaysAsOneOverOnePlusNOverN0) {
  WeightPerturbation wp(config_with_prior(axis(1)));
  EXPECT_DOUBLE_EQ(wp.prior_weight(0), 1.0);
  EXPECT_DOUBLE_EQ(wp.prior_weight(10), 0.5);
  EXPECT_DOUBLE_EQ(wp.prior_weight(30), 0.25);
  WeightPerturbation none(WeightPerturbation::thesis_default(Eigen::VectorXd::Constant(kN, 0.5)));
  EXPECT_EQ(none.prior_weight(0), 0.0);
}

// After n trials the sampler is reshaped from exactly √(λ p² + (1 − λ) m²), λ = 1/(1 + n/n0).
TEST(WeightPerturbationPrior, TheSamplerFollowsTheStatedBlend) {
  const auto cfg = config_with_prior(axis(1, 2.0));
  WeightPerturbation wp(cfg);
  for (int t = 0; t < 25; ++t) {
    const Ask a = wp.ask();
    wp.tell(a, linear_reward(a.policy, 3));
  }
  const double lambda = 1.0 / (1.0 + 25.0 / cfg.prior_trials);
  ASSERT_DOUBLE_EQ(wp.prior_weight(25), lambda);
  const Eigen::VectorXd m = wp.estimate().gradient();
  const Eigen::VectorXd blend = (lambda * cfg.prior_gradient.cwiseAbs2() / cfg.prior_gradient.squaredNorm() +
                                 (1.0 - lambda) * m.cwiseAbs2() / m.squaredNorm())
                                    .cwiseSqrt();
  ReshapeOptions o;
  o.total_variance = kN * cfg.sigma * cfg.sigma;
  o.floor_variance = cfg.floor_fraction * cfg.sigma * cfg.sigma;
  const Eigen::VectorXd expected = reshape_variances(blend, o).variances.cwiseSqrt();
  for (int i = 0; i < kN; ++i) EXPECT_NEAR(wp.sampler().sigmas()[i], expected[i], 1e-12) << "knot " << i;
}

// A wrong prior (all on knot 1) on a reward that rises along knot 3: knot 1 holds most of the variance
// at first, and once the learner's own estimate has taken over (λ ≤ 1/21) it holds no more than its
// share of it.
TEST(WeightPerturbationPrior, TheLearnersOwnEstimateTakesOverAWrongPrior) {
  WeightPerturbation wp(config_with_prior(axis(1, 2.0)));
  const double total = wp.sampler().sigmas().squaredNorm();
  EXPECT_GT(wp.sampler().sigmas()[1] * wp.sampler().sigmas()[1] / total, 0.5);
  double late_share = 0.0;
  int late = 0;
  for (int t = 0; t < 400; ++t) {
    const Ask a = wp.ask();
    wp.tell(a, linear_reward(a.policy, 3));
    if (t >= 200) {
      late_share += wp.sampler().sigmas()[1] * wp.sampler().sigmas()[1] / total;
      ++late;
    }
  }
  EXPECT_LT(late_share / late, 0.35) << "knot 1's mean variance share over trials 200-400 (1/5 = no preference)";
}

TEST(WeightPerturbationPrior, SaveAndRestoreWithAPriorContinueBitForBit) {
  WeightPerturbation a(config_with_prior(axis(2)));
  for (int t = 0; t < 7; ++t) {
    const Ask k = a.ask();
    a.tell(k, linear_reward(k.policy, 2));
  }
  WeightPerturbation b = WeightPerturbation::restore(a.save());
  EXPECT_EQ(b.config().prior_gradient, a.config().prior_gradient);
  EXPECT_EQ(b.config().prior_trials, a.config().prior_trials);
  for (int t = 0; t < 20; ++t) {
    const Ask ka = a.ask(), kb = b.ask();
    ASSERT_EQ(ka.policy, kb.policy) << "trial " << t;
    a.tell(ka, linear_reward(ka.policy, 2));
    b.tell(kb, linear_reward(kb.policy, 2));
  }
  EXPECT_EQ(a.mean(), b.mean());
  EXPECT_EQ(a.save(), b.save());
  // A text without a prior restores to a learner without one.
  WeightPerturbation c(WeightPerturbation::thesis_default(Eigen::VectorXd::Constant(kN, 0.5)));
  EXPECT_EQ(WeightPerturbation::restore(c.save()).config().prior_gradient.size(), 0);
}

TEST(WeightPerturbationPrior, ABadPriorIsRefusedByName) {
  auto c = config_with_prior(Eigen::VectorXd::Ones(3));
  EXPECT_THROW(WeightPerturbation{c}, std::invalid_argument);
  c = config_with_prior(axis(0, std::nan("")));
  EXPECT_THROW(WeightPerturbation{c}, std::invalid_argument);
  c = config_with_prior(axis(0));
  c.prior_trials = 0.0;
  try {
    WeightPerturbation wp(c);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("prior trials"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace heave::learning
