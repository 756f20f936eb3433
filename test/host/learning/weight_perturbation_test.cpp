// The ask/tell weight-perturbation learner: its update rule, baselines, bounds and checkpoint
// (exact), and the thesis' learning claims (thesis ch. 4 and §5.2).
#include "heave/learning/weight_perturbation.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <vector>

#include <gtest/gtest.h>

#include "heave/learning/random.hpp"
#include "heave/learning/reshaped_gaussian.hpp"

namespace heave::learning {
namespace {

// Eq. 4.1 as written (the absolute step): these tests check that rule, many on bowls whose reward −J
// approaches 0, where a step relative to |b| would have no scale to divide by.
WeightPerturbationConfig simple(Eigen::Index n, SamplerKind kind, BaselineMode mode, std::uint64_t seed) {
  WeightPerturbationConfig c;
  c.relative_step = false;
  c.initial = Eigen::VectorXd::Ones(n);
  c.sampler = kind;
  c.baseline = mode;
  c.seed = seed;
  return c;
}

TEST(WeightPerturbationTest, EpisodicUpdateIsEta_RMinusNominal_Z) {
  auto c = simple(3, SamplerKind::Gaussian, BaselineMode::Episodic, 4);
  c.learning_rate = 0.7;
  WeightPerturbation wp(c);
  const Ask nominal = wp.ask();
  EXPECT_EQ(nominal.kind, Ask::Kind::Nominal);
  EXPECT_EQ(nominal.z.squaredNorm(), 0.0);
  wp.tell(nominal, 2.0);
  const Ask probe = wp.ask();
  ASSERT_EQ(probe.kind, Ask::Kind::Perturbed);
  EXPECT_GT(probe.z.norm(), 0.0);
  EXPECT_EQ(probe.policy, Eigen::VectorXd(wp.mean() + probe.z));
  const Eigen::VectorXd before = wp.mean();
  wp.tell(probe, 2.5);
  const Eigen::VectorXd expected = before + 0.7 * (2.5 - 2.0) * probe.z;  // reward maximised
  EXPECT_TRUE(wp.mean().isApprox(expected, 1e-15));
}

TEST(WeightPerturbationTest, OnlineBaselineIsDecayingAverage) {
  auto c = simple(2, SamplerKind::Shell, BaselineMode::Online, 9);
  c.baseline_decay = 0.5;
  c.learning_rate = 1.0;
  WeightPerturbation wp(c);
  Ask a = wp.ask();
  wp.tell(a, 4.0);  // first reward: baseline only
  EXPECT_EQ(wp.mean(), c.initial);
  EXPECT_DOUBLE_EQ(wp.baseline(), 4.0);
  a = wp.ask();
  const Eigen::VectorXd w0 = wp.mean();
  wp.tell(a, 6.0);
  EXPECT_TRUE(wp.mean().isApprox(w0 + (6.0 - 4.0) * a.z, 1e-15));
  EXPECT_DOUBLE_EQ(wp.baseline(), 5.0);
}

TEST(WeightPerturbationTest, BoundsAreEnforcedByProjection) {
  auto c = simple(3, SamplerKind::Gaussian, BaselineMode::Online, 2);
  c.sigma = 1.0;
  c.learning_rate = 50.0;
  c.lower = Eigen::VectorXd::Constant(3, 0.5);
  c.upper = Eigen::VectorXd::Constant(3, 1.2);
  WeightPerturbation wp(c);
  Rng noise(3);
  for (int t = 0; t < 200; ++t) {
    const Ask a = wp.ask();
    EXPECT_TRUE((a.policy.array() >= 0.5).all() && (a.policy.array() <= 1.2).all());
    EXPECT_TRUE(a.policy.isApprox(wp.mean() + a.z, 1e-15));
    wp.tell(a, noise.normal());
    EXPECT_TRUE((wp.mean().array() >= 0.5).all() && (wp.mean().array() <= 1.2).all());
  }
}

TEST(WeightPerturbationTest, BadInputGetsAClearError) {
  auto c = simple(3, SamplerKind::Gaussian, BaselineMode::Episodic, 1);
  WeightPerturbation wp(c);
  wp.ask();
  const Ask probe = wp.ask();
  EXPECT_THROW(wp.tell(probe, 1.0), std::invalid_argument);  // episodic: no nominal reward yet
  EXPECT_THROW(wp.tell(probe, NAN), std::invalid_argument);
  c.sigma = -1.0;
  EXPECT_THROW(WeightPerturbation{c}, std::invalid_argument);
  c.sigma = 0.1;
  c.lower = Eigen::VectorXd::Ones(2);
  try {
    WeightPerturbation bad(c);
    FAIL() << "wrong-size bounds accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("bounds"), std::string::npos) << e.what();
  }
  EXPECT_THROW(WeightPerturbation::restore("not a state"), std::invalid_argument);
}

double bowl(const Eigen::VectorXd& w, const Eigen::MatrixXd& a) { return w.dot(a * w); }

void run_online(WeightPerturbation& wp, const Eigen::MatrixXd& a, Rng& noise, double noise_sd, int trials) {
  for (int t = 0; t < trials; ++t) {
    const Ask ask = wp.ask();
    wp.tell(ask, -bowl(ask.policy, a) + noise_sd * noise.normal());
  }
}

TEST(WeightPerturbationTest, SaveRestoreContinuesBitIdentically) {
  for (auto kind :
       {SamplerKind::Gaussian, SamplerKind::Shell, SamplerKind::ReshapedGaussian, SamplerKind::ReshapedShell}) {
    for (auto est : {EstimateKind::Momentum, EstimateKind::Regression}) {
      auto c = WeightPerturbation::thesis_default(Eigen::VectorXd::LinSpaced(5, 0.2, 1.0));
      c.sampler = kind;
      c.estimate = est;
      c.seed = 11;
      WeightPerturbation wp(c);
      const Eigen::MatrixXd a = Eigen::VectorXd::LinSpaced(5, 1.0, 3.0).asDiagonal();
      Rng noise(1);
      run_online(wp, a, noise, 0.01, 23);
      const auto path = std::filesystem::temp_directory_path() / ("heave_wp_state_" + to_string(kind) + ".txt");
      wp.save_file(path);
      WeightPerturbation resumed = WeightPerturbation::restore_file(path);
      std::filesystem::remove(path);
      EXPECT_EQ(resumed.save(), wp.save());
      Rng n1(99), n2(99);
      run_online(wp, a, n1, 0.01, 17);
      run_online(resumed, a, n2, 0.01, 17);
      for (Eigen::Index i = 0; i < 5; ++i) EXPECT_EQ(wp.mean()[i], resumed.mean()[i]) << to_string(kind);
      EXPECT_EQ(wp.save(), resumed.save());
    }
  }
}

TEST(WeightPerturbationTest, SameSeedSameRunAndAnotherSeedAnotherRun) {
  const Eigen::MatrixXd a = Eigen::VectorXd::LinSpaced(4, 1.0, 2.0).asDiagonal();
  for (auto kind : {SamplerKind::Gaussian, SamplerKind::Shell, SamplerKind::ReshapedShell}) {
    auto c = simple(4, kind, BaselineMode::Online, 21);
    c.sigma = 0.1;
    c.learning_rate = 1.0;
    WeightPerturbation first(c), second(c);
    c.seed = 22;
    WeightPerturbation other(c);
    Rng n1(5), n2(5), n3(5);
    run_online(first, a, n1, 0.01, 40);
    run_online(second, a, n2, 0.01, 40);
    run_online(other, a, n3, 0.01, 40);
    EXPECT_EQ(first.save(), second.save()) << to_string(kind);
    EXPECT_NE(first.mean(), other.mean()) << to_string(kind) << ": the seed must change the draws";
  }
}

// A session keeps one trial in flight while the next is asked for: each tell uses its own Ask's z
// against the baseline current at tell time, and moves the current w.
TEST(WeightPerturbationTest, PipelinedAsksEachApplyTheirOwnPerturbation) {
  auto c = simple(3, SamplerKind::Gaussian, BaselineMode::Online, 6);
  c.learning_rate = 0.5;
  c.baseline_decay = 0.25;
  WeightPerturbation wp(c);
  const Ask first = wp.ask();
  wp.tell(first, 1.0);  // initialises b = 1
  const Ask a = wp.ask();
  const Ask b = wp.ask();  // asked before a is told: drawn around the same w
  EXPECT_EQ(Eigen::VectorXd(a.policy - a.z), Eigen::VectorXd(b.policy - b.z));
  EXPECT_NE(a.z, b.z);
  const Eigen::VectorXd w0 = wp.mean();
  wp.tell(a, 3.0);
  const double b_after_a = 0.25 * 1.0 + 0.75 * 3.0;
  EXPECT_DOUBLE_EQ(wp.baseline(), b_after_a);
  wp.tell(b, 2.0);
  const Eigen::VectorXd expected = w0 + 0.5 * (3.0 - 1.0) * a.z + 0.5 * (2.0 - b_after_a) * b.z;
  EXPECT_TRUE(wp.mean().isApprox(expected, 1e-14)) << wp.mean().transpose() << " vs " << expected.transpose();
  EXPECT_EQ(wp.updates(), 2u);
}

// The relative step (the default): Δw = η (r − b)/|b| z online and episodic, and for a pair
// η (r₊ − r₋)/2 / |(r₊ + r₋)/2| · d.
TEST(WeightPerturbationRelativeStepTest, TheUpdateDividesTheAdvantageByTheBaseline) {
  for (auto mode : {BaselineMode::Online, BaselineMode::Episodic, BaselineMode::Antithetic}) {
    auto c = simple(3, SamplerKind::Gaussian, mode, 5);
    c.relative_step = true;
    c.learning_rate = 0.7;
    WeightPerturbation wp(c);
    const Ask first = wp.ask();
    wp.tell(first, 2.0);  // online: b = 2; episodic: the nominal's 2; antithetic: r₊ = 2
    const Eigen::VectorXd w0 = wp.mean();
    const Ask second = wp.ask();
    wp.tell(second, 2.5);
    const Eigen::VectorXd expected = mode == BaselineMode::Antithetic
                                         ? Eigen::VectorXd(w0 + 0.7 * (-0.25 / 2.25) * first.z)
                                         : Eigen::VectorXd(w0 + 0.7 * (0.5 / 2.0) * second.z);
    EXPECT_TRUE(wp.mean().isApprox(expected, 1e-15)) << to_string(mode) << ": " << wp.mean().transpose();
  }
}

// Positive rewards (an inverse cost of transport, as on the rig) with seeded noise, scaled by k.
std::vector<Eigen::VectorXd> means_under_scaled_rewards(WeightPerturbationConfig c, double k, int tells) {
  WeightPerturbation wp(std::move(c));
  const Eigen::VectorXd best = Eigen::VectorXd::LinSpaced(wp.mean().size(), 0.4, 0.9);
  Rng noise(17);
  std::vector<Eigen::VectorXd> means;
  for (int t = 0; t < tells; ++t) {
    const Ask a = wp.ask();
    wp.tell(a, k * (2.2 * (1.0 - 0.3 * (a.policy - best).squaredNorm()) + 0.05 * noise.normal()));
    means.push_back(wp.mean());
  }
  return means;
}

double largest_difference(const std::vector<Eigen::VectorXd>& a, const std::vector<Eigen::VectorXd>& b) {
  double d = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) d = std::max(d, (a[i] - b[i]).cwiseAbs().maxCoeff());
  return d;
}

// The thesis ran one learner on every wing; a wing whose rewards are 5x another's (the pitching
// wing's against the rigid's) must then take the same steps. In the absolute mode they differ.
// Unreshaped, ×5 changes only roundings (1e-12). Reshaped, SLSQP (tolerance 1e-10, reshape.hpp)
// turns those last-bit differences into ~1e-9, so there the scale is 4: a power of two scales every
// intermediate exactly, and the run must then be bit-identical, optimiser and all.
TEST(WeightPerturbationRelativeStepTest, ScalingEveryRewardGivesTheSameMeans) {
  for (auto mode : {BaselineMode::Online, BaselineMode::Episodic, BaselineMode::Antithetic})
    for (auto est : {EstimateKind::Momentum, EstimateKind::Regression})
      for (auto kind :
           {SamplerKind::Gaussian, SamplerKind::Shell, SamplerKind::ReshapedGaussian, SamplerKind::ReshapedShell}) {
        auto c = WeightPerturbation::thesis_default(Eigen::VectorXd::LinSpaced(5, 0.2, 1.0));
        c.baseline = mode;
        c.estimate = est;
        c.sampler = kind;
        c.seed = 3;
        ASSERT_TRUE(c.relative_step) << "the thesis default is the relative step";
        const bool reshaped = kind == SamplerKind::ReshapedGaussian || kind == SamplerKind::ReshapedShell;
        const double k = reshaped ? 4.0 : 5.0;
        const std::string what =
            to_string(mode) + "/" + to_string(kind) + (est == EstimateKind::Momentum ? "/momentum" : "/regression");
        const auto one = means_under_scaled_rewards(c, 1.0, 80), scaled = means_under_scaled_rewards(c, k, 80);
        if (reshaped)
          EXPECT_EQ(largest_difference(one, scaled), 0.0) << what;
        else
          EXPECT_LE(largest_difference(one, scaled), 1e-12) << what;
        EXPECT_GT((one.back() - c.initial).norm(), 0.01) << what << ": the learner must have moved";
        c.relative_step = false;
        c.learning_rate = kThesisAbsoluteLearningRate;
        const auto abs_one = means_under_scaled_rewards(c, 1.0, 80), abs_k = means_under_scaled_rewards(c, k, 80);
        EXPECT_GT(largest_difference(abs_one, abs_k), 1e-3) << what << ": the absolute step follows the scale";
      }
}

TEST(WeightPerturbationRelativeStepTest, ABaselineNearZeroSkipsTheUpdate) {
  auto c = simple(3, SamplerKind::Gaussian, BaselineMode::Online, 8);
  c.relative_step = true;
  c.baseline_decay = 0.5;
  WeightPerturbation wp(c);
  wp.tell(wp.ask(), 0.0);  // b = 0: no scale
  wp.tell(wp.ask(), 1.0);
  EXPECT_EQ(wp.mean(), c.initial);
  EXPECT_EQ(wp.updates(), 0u);
  EXPECT_DOUBLE_EQ(wp.baseline(), 0.5) << "the average still takes the reward";
  wp.tell(wp.ask(), 2.0);  // b = 0.5 now: an update
  EXPECT_EQ(wp.updates(), 1u);
  EXPECT_NE(wp.mean(), c.initial);
  c.baseline = BaselineMode::Antithetic;  // a pair whose mean reward is 0
  WeightPerturbation pair(c);
  pair.tell(pair.ask(), 1.0);
  pair.tell(pair.ask(), -1.0);
  EXPECT_EQ(pair.mean(), c.initial);
  EXPECT_EQ(pair.updates(), 0u);
}

// The mode is part of the exact checkpoint: a restored relative learner continues bit for bit.
TEST(WeightPerturbationRelativeStepTest, TheModeTravelsInTheCheckpoint) {
  auto c = WeightPerturbation::thesis_default(Eigen::VectorXd::LinSpaced(5, 0.2, 1.0));
  c.seed = 4;
  WeightPerturbation wp(c);
  Rng n0(2);
  for (int t = 0; t < 15; ++t) {
    const Ask a = wp.ask();
    wp.tell(a, 2.0 + 0.1 * n0.normal());
  }
  const std::string text = wp.save();
  EXPECT_NE(text.find("\nrelative_step 1\n"), std::string::npos);
  WeightPerturbation back = WeightPerturbation::restore(text);
  EXPECT_TRUE(back.config().relative_step);
  Rng n1(9), n2(9);
  for (int t = 0; t < 15; ++t) {
    const Ask a = wp.ask(), b = back.ask();
    wp.tell(a, 2.0 + 0.1 * n1.normal());
    back.tell(b, 2.0 + 0.1 * n2.normal());
  }
  EXPECT_EQ(back.save(), wp.save());
}

// A checkpoint written before relative_step existed (format 1: the same lines without it) resumes
// as the absolute step it was taking, bit for bit, though the default is now relative.
TEST(WeightPerturbationRelativeStepTest, AnOldCheckpointResumesWithTheAbsoluteStep) {
  auto c = WeightPerturbation::thesis_default(Eigen::VectorXd::LinSpaced(5, 0.2, 1.0));
  c.relative_step = false;
  c.learning_rate = kThesisAbsoluteLearningRate;  // what the old default was
  c.max_step = 0.0;                               // and no step cap (format 3 added it)
  c.seed = 6;
  WeightPerturbation wp(c);
  Rng n0(3);
  for (int t = 0; t < 12; ++t) {
    const Ask a = wp.ask();
    wp.tell(a, 2.0 + 0.1 * n0.normal());
  }
  std::string old = wp.save();
  const std::string line = "relative_step 0\n";
  ASSERT_NE(old.find(line), std::string::npos);
  old.erase(old.find(line), line.size());
  old.replace(0, old.find('\n'), "heave-weight-perturbation 1");
  WeightPerturbation back = WeightPerturbation::restore(old);
  EXPECT_FALSE(back.config().relative_step);
  Rng n1(5), n2(5);
  for (int t = 0; t < 12; ++t) {
    const Ask a = wp.ask(), b = back.ask();
    wp.tell(a, 2.0 + 0.1 * n1.normal());
    back.tell(b, 2.0 + 0.1 * n2.normal());
  }
  EXPECT_EQ(back.save(), wp.save());
  // Format 2 requires the line: a text cut there is refused, not read as either mode.
  std::string cut = WeightPerturbation(c).save();
  cut.erase(cut.find(line), line.size());
  EXPECT_THROW(WeightPerturbation::restore(cut), std::invalid_argument);
}

// The step cap: a reward far below its baseline moves w by exactly max_step |z|, away from z; one
// near it moves w by η (r − b)/|b| z as before; max_step = 0 is eq. 4.1 uncapped.
TEST(WeightPerturbationStepCapTest, AnOutlierMovesTheMeanByOnePerturbationAtMost) {
  for (const double cap : {1.0, 0.5, 0.0}) {
    auto c = WeightPerturbation::thesis_default(Eigen::VectorXd::LinSpaced(5, 0.2, 1.0));
    c.max_step = cap;
    WeightPerturbation wp(c);
    wp.tell(wp.ask(), 2.0);  // the online baseline starts at 2
    const Eigen::VectorXd w0 = wp.mean();
    const Ask far = wp.ask();
    wp.tell(far, 1.0);  // (r - b)/|b| = -0.5: eta times that is -2.2, past either cap
    const double factor = cap > 0.0 ? -cap : c.learning_rate * -0.5;
    EXPECT_TRUE(wp.mean().isApprox(w0 + factor * far.z, 1e-14)) << "cap " << cap;
    EXPECT_EQ(wp.capped_updates(), cap > 0.0 ? 1u : 0u) << "cap " << cap;
    const Eigen::VectorXd w1 = wp.mean();
    const double b = wp.baseline();
    const Ask near = wp.ask();
    wp.tell(near, b * 1.01);  // eta * 0.01 = 0.044: under either cap
    EXPECT_TRUE(wp.mean().isApprox(w1 + c.learning_rate * 0.01 * near.z, 1e-12)) << "cap " << cap;
    EXPECT_EQ(wp.capped_updates(), cap > 0.0 ? 1u : 0u) << "cap " << cap;
  }
}

TEST(WeightPerturbationStepCapTest, TheCapTravelsInTheCheckpointAndAVersion2TextRunsUncapped) {
  auto c = WeightPerturbation::thesis_default(Eigen::VectorXd::LinSpaced(5, 0.2, 1.0));
  c.max_step = 0.75;
  WeightPerturbation wp(c);
  const std::string text = wp.save();
  EXPECT_EQ(WeightPerturbation::restore(text).config().max_step, 0.75);
  std::string v2 = text;
  const auto at = v2.find("max_step ");
  ASSERT_NE(at, std::string::npos);
  v2.erase(at, v2.find('\n', at) + 1 - at);
  v2.replace(0, v2.find('\n'), "heave-weight-perturbation 2");
  EXPECT_EQ(WeightPerturbation::restore(v2).config().max_step, 0.0);  // the steps it took
  std::string cut = text;                                             // format 3 requires the line
  cut.erase(at, cut.find('\n', at) + 1 - at);
  EXPECT_THROW(WeightPerturbation::restore(cut), std::invalid_argument);
}

// Both baselines of §2.2.3.1 / eq. 4.1 learn on a noisy bowl from w = 1 (J₀ = N). The episodic
// form spends every other trial on the nominal policy, so it gets half the updates per trial.
TEST(WeightPerturbationTest, EpisodicAndOnlineBaselinesBothDescendANoisyBowl) {
  const Eigen::MatrixXd a = Eigen::MatrixXd::Identity(3, 3);
  for (auto mode : {BaselineMode::Episodic, BaselineMode::Online}) {
    std::vector<double> finals;
    for (std::uint64_t seed = 1; seed <= 21; ++seed) {
      auto c = simple(3, SamplerKind::Gaussian, mode, seed);
      c.sigma = 0.1;
      c.learning_rate = 5.0;
      c.baseline_decay = 0.5;
      WeightPerturbation wp(c);
      Rng noise(seed + 100);
      run_online(wp, a, noise, 0.02, 300);
      finals.push_back(bowl(wp.mean(), a));
    }
    std::nth_element(finals.begin(), finals.begin() + 10, finals.end());
    std::printf("%s baseline: median final cost %.4f after 300 trials (J0 = 3)\n",
                mode == BaselineMode::Online ? "online" : "episodic", finals[10]);
    EXPECT_LT(finals[10], 0.05 * 3.0) << (mode == BaselineMode::Online ? "online" : "episodic");
  }
}

TEST(WeightPerturbationTest, ReshapingBeginsOnTheEighthTrialByDefault) {
  auto c = WeightPerturbation::thesis_default(Eigen::VectorXd::Ones(5));
  c.sampler = SamplerKind::ReshapedGaussian;
  WeightPerturbation wp(c);
  Eigen::MatrixXd a = Eigen::MatrixXd::Identity(5, 5);
  a(0, 0) = 20.0;
  const Eigen::VectorXd iso = wp.sampler().sigmas();
  for (int t = 1; t <= 7; ++t) {
    EXPECT_EQ(wp.sampler().sigmas(), iso) << "trial " << t << " must be isotropic";
    const Ask ask = wp.ask();
    wp.tell(ask, -bowl(ask.policy, a));
  }
  EXPECT_NE(wp.sampler().sigmas(), iso) << "trial 8 draws from the reshaped Gaussian";
  EXPECT_NEAR(wp.sampler().sigmas().squaredNorm(), iso.squaredNorm(), 1e-12);
}

// Test 4 (Fig. 4-1a): after 100 episodic WP updates on J = wᵀAw from w = 1, the cost reduction
// falls monotonically with N = 2..10, for A = I and for random A. The reduction is measured in
// decades, mean log10(J₀/J₁₀₀), since WP on a bowl converges geometrically. ησ² = 0.02 (a 4 %
// expected step on A = I); random A = (BᵀB/N + I)/2 with B_ij ~ N(0, 1), an SPD bowl with
// eigenvalues in about [0.5, 2.5] (a raw Gaussian A would be indefinite and unbounded below).
struct MeanSe {
  double mean, se;
};

MeanSe mean_log_reduction(Eigen::Index n, bool random_a, int runs) {
  Rng arng(500 + static_cast<std::uint64_t>(n));
  double sum = 0.0, sum2 = 0.0;
  for (int run = 0; run < runs; ++run) {
    Eigen::MatrixXd a = Eigen::MatrixXd::Identity(n, n);
    if (random_a) {
      Eigen::MatrixXd b(n, n);
      for (Eigen::Index i = 0; i < b.size(); ++i) b.data()[i] = arng.normal();
      a = 0.5 * (b.transpose() * b / static_cast<double>(n) + Eigen::MatrixXd::Identity(n, n));
    }
    auto c = simple(n, SamplerKind::Gaussian, BaselineMode::Episodic, 1000 * static_cast<std::uint64_t>(n) + run);
    c.sigma = 0.01;
    c.learning_rate = 0.02 / (c.sigma * c.sigma);
    WeightPerturbation wp(c);
    const double j0 = bowl(wp.mean(), a);
    while (wp.updates() < 100) {
      const Ask ask = wp.ask();
      wp.tell(ask, -bowl(ask.policy, a));
    }
    const double r = std::log10(j0 / bowl(wp.mean(), a));
    sum += r;
    sum2 += r * r;
  }
  const double mean = sum / runs;
  return {mean, std::sqrt((sum2 / runs - mean * mean) / runs)};
}

TEST(WeightPerturbationClaimsTest, CostReductionFallsWithDimension) {
  for (bool random_a : {false, true}) {
    MeanSe previous{INFINITY, 0.0};  // N = 2 has nothing to beat
    for (Eigen::Index n = 2; n <= 10; ++n) {
      const MeanSe r = mean_log_reduction(n, random_a, random_a ? 12000 : 4000);
      std::printf("%s A, N = %ld: %.4f ± %.4f decades\n", random_a ? "random" : "identity", static_cast<long>(n),
                  r.mean, r.se);
      // Each step down is significant: more than 2 combined standard errors.
      EXPECT_LT(r.mean, previous.mean - 2.0 * std::hypot(r.se, previous.se))
          << (random_a ? "random" : "identity") << " A, N = " << n;
      previous = r;
    }
  }
}

// Test 9 (§4.3.2 and Fig. 4-2). Learning on noisy bowls, reward = −J + noise, episodic baseline
// as in the thesis' shell experiment; `trials` perturbed updates; median of the final cost over
// seeds, each seed its own noise stream.
double final_cost(SamplerKind kind, const Eigen::MatrixXd& a, double sigma, double eta, double noise_sd, int updates,
                  EstimateKind est, std::uint64_t seed) {
  auto c = simple(a.rows(), kind, BaselineMode::Episodic, seed);
  c.estimate = est;
  c.sigma = sigma;
  c.learning_rate = eta;
  c.floor_fraction = 0.05;
  WeightPerturbation wp(c);
  Rng noise(seed ^ 0xabcdefULL);
  while (wp.updates() < static_cast<std::uint64_t>(updates)) {
    const Ask ask = wp.ask();
    wp.tell(ask, -bowl(ask.policy, a) + noise_sd * noise.normal());
  }
  return bowl(wp.mean(), a);
}

// Median over seeds; `wins_against` counts seeds on which `kind` ends below the isotropic Gaussian.
double median_final_cost(SamplerKind kind, const Eigen::MatrixXd& a, double sigma, double eta, double noise_sd,
                         int updates, int seeds, EstimateKind est, int* wins_against = nullptr) {
  std::vector<double> costs;
  for (int s = 0; s < seeds; ++s) {
    const auto seed = 7000 + static_cast<std::uint64_t>(s);
    costs.push_back(final_cost(kind, a, sigma, eta, noise_sd, updates, est, seed));
    if (wins_against != nullptr)
      *wins_against += costs.back() < final_cost(SamplerKind::Gaussian, a, sigma, eta, noise_sd, updates, est, seed);
  }
  std::nth_element(costs.begin(), costs.begin() + seeds / 2, costs.end());
  return costs[static_cast<std::size_t>(seeds / 2)];
}

TEST(WeightPerturbationClaimsTest, ShellLearnsFasterThanGaussianOnNoisyBowls) {
  for (Eigen::Index n : {2, 5}) {
    const Eigen::MatrixXd a = Eigen::MatrixXd::Identity(n, n);
    const int seeds = 301;
    int wins = 0;
    const double shell =
        median_final_cost(SamplerKind::Shell, a, 0.1, 5.0, 0.05, 60, seeds, EstimateKind::Momentum, &wins);
    const double gauss = median_final_cost(SamplerKind::Gaussian, a, 0.1, 5.0, 0.05, 60, seeds, EstimateKind::Momentum);
    std::printf("N = %ld: median final cost shell %.4f, gaussian %.4f; shell better on %d of %d seeds\n",
                static_cast<long>(n), shell, gauss, wins, seeds);
    EXPECT_LT(shell, gauss);
    EXPECT_GT(wins, seeds / 2 + static_cast<int>(1.5 * std::sqrt(seeds)));  // > 3 SE of a fair coin
  }
}

// Fig. 4-2's claim on a bowl with two stiff and three soft directions (curvature 100:1): the
// gradient stays concentrated, and reshaping moves the sampling variance onto it. Same total
// variance, same η; reshaping from the eighth trial; both gradient estimates.
TEST(WeightPerturbationClaimsTest, ReshapingBeatsIsotropicOnAnisotropicBowl) {
  Eigen::VectorXd diag = Eigen::VectorXd::Constant(5, 0.01);
  diag.head(2).setOnes();
  const Eigen::MatrixXd a = diag.asDiagonal();
  const int seeds = 201;
  const double iso = median_final_cost(SamplerKind::Gaussian, a, 0.1, 1.0, 0.05, 60, seeds, EstimateKind::Momentum);
  for (auto est : {EstimateKind::Momentum, EstimateKind::Regression}) {
    int wins = 0;
    const double reshaped = median_final_cost(SamplerKind::ReshapedGaussian, a, 0.1, 1.0, 0.05, 60, seeds, est, &wins);
    std::printf("%s estimate: median final cost reshaped %.4f, isotropic %.4f; reshaped better on %d of %d seeds\n",
                est == EstimateKind::Momentum ? "momentum" : "regression", reshaped, iso, wins, seeds);
    EXPECT_LT(reshaped, iso);
    EXPECT_GT(wins, seeds / 2 + static_cast<int>(1.5 * std::sqrt(seeds)));  // > 3 SE of a fair coin
  }
}

}  // namespace
}  // namespace heave::learning
