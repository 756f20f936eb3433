// WeightPerturbation's exact text checkpoint (weight_perturbation_state.cpp): every baseline and
// sampler resumes to the bit-identical next ask, the whole config travels in the text, and a
// truncated, corrupted or self-inconsistent text is refused with a message naming the field.
// (Online x sampler x estimate and mid-pair antithetic continuation are in the sibling tests.)
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <filesystem>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "heave/learning/weight_perturbation.hpp"

namespace heave::learning {
namespace {

bool same_bits(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }

bool same_bits(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return a.size() == b.size() &&
         std::equal(a.begin(), a.end(), b.begin(), [](double x, double y) { return same_bits(x, y); });
}

// Non-default values everywhere, so a field that is not saved (or saved rounded) shows.
WeightPerturbationConfig odd_config(BaselineMode mode, SamplerKind kind) {
  WeightPerturbationConfig c;
  c.initial = Eigen::VectorXd::LinSpaced(4, 0.1, 0.7);
  c.lower = Eigen::VectorXd::Constant(4, -0.3);
  c.upper = Eigen::VectorXd::Constant(4, 0.9);
  c.sigma = 0.1 + 0x1p-40;
  c.learning_rate = 1.0 / 3.0;
  c.relative_step = false;  // not the default (true)
  c.baseline = mode;
  c.baseline_decay = 0.7;
  c.sampler = kind;
  c.floor_fraction = 0.125;
  c.max_reshape_dims = 3;
  c.first_reshaped_trial = 3;
  c.momentum_decay = 0.6;
  c.seed = 0xFFFFFFFFFFFFFF01ull;  // above 2^63: the integer parser must take all 64 bits
  return c;
}

double reward_of(const Eigen::VectorXd& p) {
  return 1.0 - (p - Eigen::VectorXd::LinSpaced(p.size(), 0.5, 0.2)).squaredNorm();
}

void steps(WeightPerturbation& wp, int n) {
  for (int i = 0; i < n; ++i) {
    const Ask a = wp.ask();
    wp.tell(a, reward_of(a.policy));
  }
}

const BaselineMode kModes[] = {BaselineMode::Episodic, BaselineMode::Online, BaselineMode::Antithetic};
const SamplerKind kKinds[] = {SamplerKind::Gaussian, SamplerKind::Shell, SamplerKind::ReshapedGaussian,
                              SamplerKind::ReshapedShell};

TEST(WeightPerturbationStateTest, EveryBaselineAndSamplerResumesToTheSameNextAsk) {
  for (auto mode : kModes)
    for (auto kind : kKinds)
      for (int n : {12, 13}) {  // both phases: nominal/perturbed due (episodic), pair start/mirror due
        const std::string what = to_string(mode) + "/" + to_string(kind) + " after " + std::to_string(n);
        WeightPerturbation wp(odd_config(mode, kind));
        steps(wp, n);
        WeightPerturbation back = WeightPerturbation::restore(wp.save());
        EXPECT_TRUE(same_bits(back.mean(), wp.mean()) && same_bits(back.baseline(), wp.baseline())) << what;
        EXPECT_TRUE(same_bits(back.sampler().sigmas(), wp.sampler().sigmas())) << what;
        EXPECT_EQ(back.has_baseline(), wp.has_baseline()) << what;
        EXPECT_EQ((std::vector{back.asks(), back.tells(), back.updates()}),
                  (std::vector{wp.asks(), wp.tells(), wp.updates()}))
            << what;
        for (int k = 0; k < 4; ++k) {  // the next asks and what they do to the mean
          const Ask a = wp.ask(), b = back.ask();
          EXPECT_EQ(a.kind, b.kind) << what;
          EXPECT_EQ(a.trial, b.trial) << what;
          EXPECT_TRUE(same_bits(a.z, b.z)) << what;
          EXPECT_TRUE(same_bits(a.policy, b.policy)) << what;
          wp.tell(a, reward_of(a.policy));
          back.tell(b, reward_of(b.policy));
          EXPECT_TRUE(same_bits(back.mean(), wp.mean())) << what;
        }
      }
}

TEST(WeightPerturbationStateTest, TheWholeConfigTravelsInTheText) {
  for (auto loss : {RobustLoss::Huber, RobustLoss::Cauchy, RobustLoss::None}) {
    auto c = odd_config(BaselineMode::Online, SamplerKind::ReshapedShell);
    c.estimate = EstimateKind::Regression;
    c.regression_window = 9;
    c.regression_loss = loss;
    WeightPerturbation wp(c);
    steps(wp, 11);
    const WeightPerturbation back = WeightPerturbation::restore(wp.save());
    const WeightPerturbationConfig& r = back.config();
    EXPECT_TRUE(same_bits(r.initial, c.initial) && same_bits(r.lower, c.lower) && same_bits(r.upper, c.upper));
    for (auto [got, want] : {std::pair{r.sigma, c.sigma},
                             {r.learning_rate, c.learning_rate},
                             {r.baseline_decay, c.baseline_decay},
                             {r.floor_fraction, c.floor_fraction},
                             {r.momentum_decay, c.momentum_decay}})
      EXPECT_TRUE(same_bits(got, want)) << got << " for " << want;
    EXPECT_EQ(r.relative_step, c.relative_step);
    EXPECT_EQ(r.baseline, c.baseline);
    EXPECT_EQ(r.sampler, c.sampler);
    EXPECT_EQ(r.estimate, c.estimate);
    EXPECT_EQ(r.regression_loss, loss);
    EXPECT_EQ(r.max_reshape_dims, c.max_reshape_dims);
    EXPECT_EQ(r.first_reshaped_trial, c.first_reshaped_trial);
    EXPECT_EQ(r.regression_window, c.regression_window);
    EXPECT_EQ(r.seed, c.seed);
  }
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream is(text);
  for (std::string l; std::getline(is, l);) out.push_back(l);
  return out;
}

std::string join(const std::vector<std::string>& lines) {
  std::string s;
  for (const auto& l : lines) s += l + '\n';
  return s;
}

// The message restore() gives for `text`, or "" when it accepts it.
std::string refusal(const std::string& text) {
  try {
    WeightPerturbation::restore(text);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

std::string with_field(const std::string& state, const std::string& key, const std::string& value) {
  auto lines = lines_of(state);
  for (auto& l : lines)
    if (l.rfind(key + ' ', 0) == 0) l = key + ' ' + value;
  return join(lines);
}

std::string field(const std::string& state, const std::string& key) {
  for (const auto& l : lines_of(state))
    if (l.rfind(key + ' ', 0) == 0) return l.substr(key.size() + 1);
  return "";
}

TEST(WeightPerturbationStateTest, ALineLeftOutIsRefusedByName) {
  WeightPerturbation wp(odd_config(BaselineMode::Antithetic, SamplerKind::ReshapedShell));
  steps(wp, 7);
  const auto lines = lines_of(wp.save());
  ASSERT_GT(lines.size(), 30u);
  for (std::size_t drop = 1; drop < lines.size(); ++drop) {
    auto cut = lines;
    cut.erase(cut.begin() + static_cast<long>(drop));
    const std::string key = lines[drop].substr(0, lines[drop].find(' '));
    EXPECT_NE(refusal(join(cut)).find("missing field '" + key + "'"), std::string::npos) << key;
  }
  // Cut off after any whole line: some field is missing.
  for (std::size_t keep = 0; keep < lines.size(); ++keep)
    EXPECT_NE(refusal(join({lines.begin(), lines.begin() + static_cast<long>(keep)})), "") << keep << " lines";
}

TEST(WeightPerturbationStateTest, ACorruptedValueIsRefusedNamingWhatWasWrong) {
  WeightPerturbation wp(odd_config(BaselineMode::Online, SamplerKind::ReshapedGaussian));
  steps(wp, 9);
  const std::string s = wp.save();
  struct Case {
    std::string key, value, expect;
  };
  const Case cases[] = {
      {"w", "4 0x1p-1 0x1p-2", "'w' is short of values"},
      {"initial", "-2", "'initial' has no element count"},
      {"sigma", "0x1.zzp-3", "sigma: '0x1.zzp-3' is not a number"},
      {"sigma", "-0x1p-3", "sigma"},  // parses, but the config check refuses it
      {"sampler", "bogus", "unknown sampler 'bogus'"},
      {"baseline_mode", "sometimes", "unknown baseline 'sometimes'"},
      {"estimate", "guess", "estimate 'guess'"},
      {"regression_loss", "l2", "regression_loss 'l2'"},
      {"rng", "not an engine", "Rng::restore"},
      {"asks", "12x", "'asks' is not an integer"},
  };
  for (const auto& c : cases) {
    const std::string why = refusal(with_field(s, c.key, c.value));
    EXPECT_NE(why.find(c.expect), std::string::npos) << c.key << " = " << c.value << ": " << why;
  }
  // A version this build does not know (version 3 added max_step, 2 relative_step; 1 is read as the
  // absolute step, 1 and 2 uncapped).
  EXPECT_NE(refusal("heave-weight-perturbation 4\n" + s.substr(s.find('\n') + 1)).find("first line"),
            std::string::npos);
}

WeightPerturbation regression_learner(Eigen::Index n) {
  auto c = odd_config(BaselineMode::Online, SamplerKind::Shell);
  c.estimate = EstimateKind::Regression;
  c.initial = Eigen::VectorXd::LinSpaced(n, 0.1, 0.7);
  c.lower = c.upper = Eigen::VectorXd();
  WeightPerturbation wp(c);
  steps(wp, 6);
  return wp;
}

TEST(WeightPerturbationStateTest, PartsOfAnotherDimensionAreRefused) {
  auto c5 = odd_config(BaselineMode::Antithetic, SamplerKind::ReshapedGaussian);
  c5.initial = Eigen::VectorXd::LinSpaced(5, 0.1, 0.7);
  c5.lower = Eigen::VectorXd::Constant(5, -0.3);
  c5.upper = Eigen::VectorXd::Constant(5, 0.9);
  WeightPerturbation four(odd_config(BaselineMode::Antithetic, SamplerKind::ReshapedGaussian)), five(c5);
  steps(four, 9);  // odd: the mirror of a pair is due, so the pair's vectors are live state
  steps(five, 9);
  const std::string s = four.save(), other = five.save();
  ASSERT_EQ(refusal(s), "");
  EXPECT_NE(refusal(with_field(s, "w", field(other, "w"))).find("w and initial differ in size"), std::string::npos);
  EXPECT_NE(refusal(with_field(s, "lower", field(other, "lower"))).find("bounds"), std::string::npos);
  EXPECT_NE(refusal(with_field(s, "sampler_state", field(other, "sampler_state"))).find("expected 4 variances"),
            std::string::npos);
  EXPECT_NE(refusal(with_field(s, "estimate_state", field(other, "estimate_state"))).find("expected 4 components"),
            std::string::npos);
  EXPECT_NE(refusal(with_field(s, "pair_z", field(other, "pair_z"))).find("antithetic pair"), std::string::npos);
  const std::string r4 = regression_learner(4).save(), r3 = regression_learner(3).save();
  EXPECT_NE(refusal(with_field(r4, "estimate_state", field(r3, "estimate_state"))).find("RegressionEstimate"),
            std::string::npos);
}

TEST(WeightPerturbationStateTest, SaveFileLeavesNoTemporaryAndAMissingFileIsNamed) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("heave_wp_state_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path path = dir / "learner.txt";
  WeightPerturbation wp(odd_config(BaselineMode::Episodic, SamplerKind::Shell));
  wp.save_file(path);
  steps(wp, 5);
  wp.save_file(path);  // replaces the first
  EXPECT_EQ(WeightPerturbation::restore_file(path).save(), wp.save());
  EXPECT_FALSE(fs::exists(path.string() + ".tmp"));
  try {
    WeightPerturbation::restore_file(dir / "absent.txt");
    ADD_FAILURE() << "a missing file was restored";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("absent.txt"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace heave::learning
