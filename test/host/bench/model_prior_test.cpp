// The model prior (model_prior.hpp, docs/design.md §6.5): the optimum it finds beats the thesis'
// start and every feasible point near it, within its stated budget; its gradient and Hessian are
// the model's (checked against the plant's own scale invariance and a quadratic prediction); the
// config carries it to the learner and back through the run directory's config.toml.
#include "heave/bench/model_prior.hpp"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "heave/bench/yardsticks.hpp"
#include "heave/session/session.hpp"
#include "heave/sim/plant_file.hpp"

namespace heave::bench {
namespace {

constexpr int kNeighbours = 24;
constexpr double kNeighbourDistance = 0.05;  // knots: the learner's σ, the reach of one draw

session::LearnConfig thesis_config() { return session::LearnConfig{}; }  // sine start, T = 1 s, A = 0.05 m

Waveform waveform(const Eigen::VectorXd& w, const session::LearnConfig& c) {
  return Waveform(Waveform::to_params(std::span<const double>(w.data(), 5)), c.policy.period_s, c.policy.amplitude_m);
}

// Solved once: each solve is some 450 evaluations of the steady reward.
const ModelPrior& rigid_prior() {
  static const ModelPrior p = solve_model_prior(sim::shipped_plant(sim::Wing::Rigid), thesis_config());
  return p;
}

TEST(ModelPrior, TheOptimumBeatsTheThesisStartAndEveryFeasiblePointNearIt) {
  const auto cfg = thesis_config();
  const auto plant = sim::shipped_plant(sim::Wing::Rigid);
  const ModelPrior& p = rigid_prior();
  std::printf("rigid: start %.4f, optimum %.4f (%d + %d evaluations), on limit %d\n", p.start_reward, p.reward,
              p.optimiser_evaluations, p.difference_evaluations, p.on_limit ? 1 : 0);
  const double sine = noise_free_reward(plant, Waveform::from_preset(Preset::Sine, 1.0, 0.05));
  EXPECT_EQ(p.start_reward, sine);
  EXPECT_GT(p.reward, 1.02 * sine) << "the thesis' start is not the model's optimum";
  EXPECT_TRUE(waveform(p.optimum, cfg).validate(cfg.policy.limits).empty()) << "the rig would refuse the optimum";
  EXPECT_DOUBLE_EQ(p.optimum.cwiseAbs().maxCoeff(), 1.0) << "peak-normalised, as the session's w0";
  std::mt19937_64 g(7);
  std::normal_distribution<double> n(0.0, 1.0);
  int feasible = 0;
  for (int k = 0; k < kNeighbours; ++k) {
    Eigen::VectorXd d(5);
    for (int i = 0; i < 5; ++i) d[i] = n(g);
    const Eigen::VectorXd w = p.optimum + kNeighbourDistance * d.normalized();
    if (!waveform(w, cfg).validate(cfg.policy.limits).empty()) continue;
    ++feasible;
    EXPECT_LE(noise_free_reward(plant, waveform(w, cfg)), p.reward * (1.0 + 1e-4)) << "neighbour " << k;
  }
  EXPECT_GE(feasible, kNeighbours / 3) << "too few feasible neighbours to say anything";
}

TEST(ModelPrior, KeepsItsEvaluationBudget) {
  const ModelPrior& p = rigid_prior();
  // The start's reward, the optimiser's share per start, the normalised optimum's re-evaluation.
  EXPECT_LE(p.optimiser_evaluations, kPriorMaxEvaluations + 1);
  EXPECT_EQ(p.difference_evaluations, 2 * 5 + 4 * 10) << "central differences: 2N + 4 N(N-1)/2";
  PriorOptions small;
  small.max_evaluations = 40;
  const ModelPrior q = solve_model_prior(sim::shipped_plant(sim::Wing::Rigid), thesis_config(), small);
  EXPECT_LE(q.optimiser_evaluations, 41);
  EXPECT_GE(q.reward, q.start_reward) << "the best point seen is never worse than the start";
}

// At an interior optimum every axis's central second difference is ≤ 0 (it is a maximum at the
// draws' scale), the Hessian is symmetric, and the curvature is its rows' norms.
TEST(ModelPrior, TheHessianShowsAMaximumAtTheDrawsScale) {
  const ModelPrior& p = rigid_prior();
  ASSERT_FALSE(p.on_limit) << "the rigid plant's optimum is inside the limits; the checks below assume it";
  std::printf("gradient [%g %g %g %g %g], Hessian diagonal [%g %g %g %g %g]\n", p.gradient[0], p.gradient[1],
              p.gradient[2], p.gradient[3], p.gradient[4], p.hessian(0, 0), p.hessian(1, 1), p.hessian(2, 2),
              p.hessian(3, 3), p.hessian(4, 4));
  for (int i = 0; i < 5; ++i) EXPECT_LE(p.hessian(i, i), 0.0) << "knot " << i + 1;
  EXPECT_EQ((p.hessian - p.hessian.transpose()).norm(), 0.0);
  for (int i = 0; i < 5; ++i) EXPECT_NEAR(p.curvature[i], p.hessian.row(i).norm(), 1e-9 * p.hessian.norm());
}

// The differences are the model's: the second difference along the knot of largest curvature
// predicts the reward a step away on that axis, and the optimum's reward is the model's own.
TEST(ModelPrior, TheDifferencesAreTheModelsOwn) {
  const auto cfg = thesis_config();
  const auto plant = sim::shipped_plant(sim::Wing::Rigid);
  const ModelPrior& p = rigid_prior();
  EXPECT_EQ(p.reward, noise_free_reward(plant, waveform(p.optimum, cfg)));
  Eigen::Index k = 0;
  p.curvature.maxCoeff(&k);
  const double h = kPriorDifferenceStep;
  Eigen::VectorXd up = p.optimum, down = p.optimum;
  up[k] += h;
  down[k] -= h;
  const double r_up = noise_free_reward(plant, waveform(up, cfg)),
               r_down = noise_free_reward(plant, waveform(down, cfg));
  EXPECT_NEAR(p.gradient[k], (r_up - r_down) / (2 * h), 1e-12);
  EXPECT_NEAR(p.hessian(k, k), (r_up - 2 * p.reward + r_down) / (h * h), 1e-9);
  // The learner's prior is largest on that knot too (the offset's pull dominates a ~0 gradient).
  auto with = cfg;
  apply_prior(with, p, "m");
  Eigen::Index j = 0;
  session::Session::learner_config(with).prior_gradient.maxCoeff(&j);
  EXPECT_EQ(j, k);
}

TEST(ModelPrior, LimitsThatNoStartMeetsAreRefusedByName) {
  auto cfg = thesis_config();
  cfg.policy.limits.max_speed_mps = 0.05;  // slower than any shape at A = 0.05 m, T = 1 s
  try {
    (void)solve_model_prior(sim::shipped_plant(sim::Wing::Rigid), cfg);
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("limits"), std::string::npos) << e.what();
  }
}

TEST(ModelPrior, TheConfigCarriesThePriorToTheLearnerAndThroughConfigToml) {
  auto cfg = thesis_config();
  const ModelPrior& p = rigid_prior();
  apply_prior(cfg, p, "fitted.toml");
  const auto back = session::parse_config(session::to_toml(cfg), "config.toml");
  ASSERT_TRUE(back.prior.solved);
  EXPECT_EQ(back.prior.path, "fitted.toml");
  EXPECT_EQ(back.policy.start, cfg.policy.start);
  EXPECT_EQ(back.prior.gradient, cfg.prior.gradient);
  EXPECT_EQ(back.prior.curvature, cfg.prior.curvature);
  EXPECT_EQ(back.prior.model_reward, p.reward);
  const auto wc = session::Session::learner_config(back);
  ASSERT_EQ(wc.prior_gradient.size(), 5);
  for (int i = 0; i < 5; ++i) {
    EXPECT_DOUBLE_EQ(wc.initial[i], p.optimum[i]) << "the mean starts at the model's optimum";
    const double h = cfg.prior.offset_knots * p.curvature[i];
    EXPECT_DOUBLE_EQ(wc.prior_gradient[i],
                     wc.learning_rate / p.reward * std::sqrt(p.gradient[i] * p.gradient[i] + h * h));
  }
  EXPECT_EQ(wc.prior_trials, cfg.prior.trust_trials);
  // Without a prior the learner has none.
  EXPECT_EQ(session::Session::learner_config(thesis_config()).prior_gradient.size(), 0);
}

TEST(ModelPrior, APartlySolvedPriorInAConfigIsRefused) {
  EXPECT_THROW(session::parse_config("[prior]\npath = \"f.toml\"\nmodel_reward = 2.0\n", "learn.toml"),
               session::ConfigError);
  EXPECT_THROW(session::parse_config("[prior]\ntrust_trials = 0\n", "learn.toml"), session::ConfigError);
  EXPECT_THROW(session::parse_config("[prior]\nbogus = 1\n", "learn.toml"), session::ConfigError);
  const auto c = session::parse_config("[prior]\npath = \"f.toml\"\ntrust_trials = 5\n", "learn.toml");
  EXPECT_EQ(c.prior.path, "f.toml");
  EXPECT_FALSE(c.prior.solved);
  EXPECT_EQ(c.prior.trust_trials, 5.0);
}

}  // namespace
}  // namespace heave::bench
