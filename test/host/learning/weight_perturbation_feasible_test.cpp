// The learner's feasible set (weight_perturbation.hpp, "Feasible set"; docs/design.md §6.1): a mean
// whose reward rises out of the set stops at its edge instead of walking past it.
#include <cmath>

#include <gtest/gtest.h>

#include "heave/learning/weight_perturbation.hpp"

namespace heave::learning {
namespace {

constexpr double kEdge = 1.5;  // the set is w[0] <= kEdge; the reward keeps rising beyond it

WeightPerturbationConfig rising_out_of_the_set(std::uint64_t seed) {
  WeightPerturbationConfig c;
  c.relative_step = false;
  c.initial = Eigen::VectorXd::Ones(3);
  c.sampler = SamplerKind::Gaussian;
  c.baseline = BaselineMode::Online;
  c.seed = seed;
  return c;
}

double reward(const Eigen::VectorXd& w) { return w[0] - 0.1 * (w[1] * w[1] + w[2] * w[2]); }

bool inside(const Eigen::VectorXd& w) { return w[0] <= kEdge; }

TEST(WeightPerturbationFeasibleTest, TheMeanStopsAtTheEdgeOfTheSet) {
  WeightPerturbation wp(rising_out_of_the_set(5));
  wp.set_feasible(inside);
  for (int t = 0; t < 2000; ++t) {
    const Ask a = wp.ask();
    wp.tell(a, reward(a.policy));
    ASSERT_TRUE(inside(wp.mean())) << "trial " << t << ": w[0] = " << wp.mean()[0];
  }
  // It still learned: the mean went from 1 to the edge, whose reward is the set's best.
  EXPECT_GT(wp.mean()[0], kEdge - 0.05);
  EXPECT_GT(wp.shortened_updates() + wp.dropped_updates(), 0u);
}

TEST(WeightPerturbationFeasibleTest, WithoutTheSetTheSameRunWalksPastTheEdge) {
  WeightPerturbation wp(rising_out_of_the_set(5));
  for (int t = 0; t < 2000; ++t) {
    const Ask a = wp.ask();
    wp.tell(a, reward(a.policy));
  }
  EXPECT_GT(wp.mean()[0], kEdge + 1.0);  // what the set prevents
  EXPECT_EQ(wp.shortened_updates() + wp.dropped_updates(), 0u);
}

TEST(WeightPerturbationFeasibleTest, ARestoredLearnerGivenTheSetAgainContinuesBitForBit) {
  WeightPerturbation a(rising_out_of_the_set(9));
  a.set_feasible(inside);
  for (int t = 0; t < 300; ++t) {
    const Ask ask = a.ask();
    a.tell(ask, reward(ask.policy));
  }
  WeightPerturbation b = WeightPerturbation::restore(a.save());
  b.set_feasible(inside);
  for (int t = 0; t < 300; ++t) {
    const Ask x = a.ask();
    const Ask y = b.ask();
    ASSERT_EQ(x.policy, y.policy) << "trial " << t;
    a.tell(x, reward(x.policy));
    b.tell(y, reward(y.policy));
    ASSERT_EQ(a.mean(), b.mean()) << "trial " << t;
  }
}

TEST(WeightPerturbationFeasibleTest, AMeanOutsideTheSetStillMoves) {
  // A start (or an old checkpoint's mean) outside the set: dropping every step would freeze it there.
  auto c = rising_out_of_the_set(3);
  c.initial[0] = kEdge + 1.0;
  WeightPerturbation wp(c);
  wp.set_feasible(inside);
  const Eigen::VectorXd start = wp.mean();
  for (int t = 0; t < 50; ++t) {
    const Ask a = wp.ask();
    wp.tell(a, reward(a.policy));
  }
  EXPECT_NE(wp.mean(), start);
  EXPECT_EQ(wp.dropped_updates(), 0u);
}

}  // namespace
}  // namespace heave::learning
