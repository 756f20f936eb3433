// A session with a model prior (config [prior], docs/design.md §6.5): the learner starts at the
// prior's optimum with the prior's gradient, the run directory's config.toml keeps the solved prior,
// and a resume restores the learner, prior included, exactly.
#include <unistd.h>

#include <cmath>

#include <gtest/gtest.h>

#include "fake_rig.hpp"

namespace heave::session {
namespace {
namespace fs = std::filesystem;
using testing::FakeRig;

LearnConfig prior_config() {
  LearnConfig c;
  c.run_id = 41;
  c.priming.max_flaps = 0;
  c.stop.max_flaps = 100;
  c.policy.start = {0.45, 0.79, 1.0, 0.88, 0.44};  // a solved prior's optimum (peak knot 1)
  c.policy.start_name = "prior";
  c.prior.path = "fitted.toml";
  c.prior.solved = true;
  c.prior.model_reward = 3.08;
  c.prior.gradient = {-3.5, -0.2, 2.2, -1.9, 4.6};
  c.prior.curvature = {364.0, 357.0, 197.0, 131.0, 248.0};
  return c;
}

// The step cap (docs/design.md §6.5, "Step"): at the capped rate the stationary loss the model
// predicts along its stiffest knot is exactly the target; a flat model leaves the rate alone.
TEST(SessionPrior, TheModelsCurvatureCapsTheLearningRateAtTheTargetLoss) {
  LearnConfig c = prior_config();
  const double cap = Session::prior_learning_rate_cap(c);
  const double h = 364.0, b = 3.08, s2 = c.learner.sigma * c.learner.sigma;
  const double kappa = s2 * h / b, a = cap * kappa;
  EXPECT_NEAR(kappa * a / (4.0 * (2.0 - a)), Session::kPriorStationaryLoss, 1e-12) << "the predicted stationary loss";
  ASSERT_LT(cap, c.learner.learning_rate) << "the thesis' eta = 4.4 loses more than 2 % on this curvature";
  EXPECT_DOUBLE_EQ(Session::learner_config(c).learning_rate, cap);
  const double loss_at_eta =
      kappa * (c.learner.learning_rate * kappa) / (4.0 * (2.0 - c.learner.learning_rate * kappa));
  EXPECT_GT(loss_at_eta, 0.1) << "eta = 4.4 is predicted to lose over 10 %";
  c.prior.curvature = {1.0, 1.0, 1.0, 1.0, 1.0};  // a flat model: the thesis' rate is safe
  EXPECT_GT(Session::prior_learning_rate_cap(c), c.learner.learning_rate);
  EXPECT_DOUBLE_EQ(Session::learner_config(c).learning_rate, c.learner.learning_rate);
  c.learner.relative_step = false;  // eta sigma^2 h is then the contraction itself
  c.prior.curvature = {364.0, 357.0, 197.0, 131.0, 248.0};
  EXPECT_NEAR(Session::prior_learning_rate_cap(c) * s2 * h, a, 1e-12);
  c.prior.solved = false;
  EXPECT_TRUE(std::isinf(Session::prior_learning_rate_cap(c)));
}

TEST(SessionPrior, TheLearnerStartsAtThePriorWithItsGradientAndResumesExactly) {
  const fs::path d = fs::temp_directory_path() / ("heave_session_prior_" + std::to_string(::getpid()));
  fs::remove_all(d);
  const LearnConfig c = prior_config();
  std::string learner_text;
  {
    auto dir = RunDirectory::create(d, c);
    FakeRig rig;
    Session s(c, dir.get(), rig);
    const auto& wc = s.learner().config();
    ASSERT_EQ(wc.prior_gradient.size(), 5);
    for (int i = 0; i < 5; ++i) {
      EXPECT_EQ(s.learner().mean()[i], c.policy.start[static_cast<std::size_t>(i)]);
      const double g = c.prior.gradient[static_cast<std::size_t>(i)];
      const double h = c.prior.offset_knots * c.prior.curvature[static_cast<std::size_t>(i)];
      EXPECT_DOUBLE_EQ(wc.prior_gradient[i], wc.learning_rate / c.prior.model_reward * std::sqrt(g * g + h * h));
    }
    EXPECT_GT(s.learner().sampler().sigmas()[0], s.learner().sampler().sigmas()[3])
        << "reshaped by the prior before the first flap (knot 1 is the most curved)";
    double t = 0.0;
    s.start(t);
    for (int i = 0; i < 40 && s.progress().flaps < 20; ++i) {
      s.on_status(rig.status(), t);
      s.poll(t);
      s.on_status(rig.status(), t);
      if (auto tr = rig.period()) s.on_trial(*tr, t);
      t += rig.state() == heave::status_t::RUNNING ? 1.0 : 0.1;
    }
    ASSERT_GE(s.progress().trials, 10);
    learner_text = s.learner().save();
  }  // killed
  auto dir = RunDirectory::open_existing(d);
  EXPECT_TRUE(dir->config().prior.solved);
  EXPECT_EQ(dir->config().prior.gradient, c.prior.gradient);
  EXPECT_EQ(dir->config().prior.curvature, c.prior.curvature);
  FakeRig rig2;
  auto s = Session::resume(*dir, rig2);
  EXPECT_EQ(s->learner().save(), learner_text);
  EXPECT_EQ(s->learner().config().prior_gradient.size(), 5);
  testing::drive(*s, rig2);
  EXPECT_EQ(s->phase(), Session::Phase::Done) << s->outcome();
  if (!::testing::Test::HasFailure()) fs::remove_all(d);
}

}  // namespace
}  // namespace heave::session
