// Learn config: thesis defaults, every bad value named with what would be right, TOML round trip.
#include "heave/session/config.hpp"

#include <gtest/gtest.h>

#include "heave/session/session.hpp"

namespace heave::session {
namespace {

std::string error_of(const std::string& text) {
  try {
    parse_config(text, "t.toml");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(LearnConfig, DefaultsAreTheThesisSetting) {
  const LearnConfig c = parse_config("", "empty");
  EXPECT_EQ(c.policy.period_s, 1.0);
  EXPECT_EQ(c.policy.start_name, "sine");
  EXPECT_EQ(c.learner.sampler, "shell");
  EXPECT_TRUE(c.learner.reshape);
  EXPECT_EQ(c.learner.baseline, "online");
  // One learner for every wing: the step relative to the baseline, at the thesis' η re-expressed
  // for the rigid wing's reward (weight_perturbation.hpp).
  EXPECT_TRUE(c.learner.relative_step);
  EXPECT_DOUBLE_EQ(c.learner.learning_rate, 2.0 * 2.2);
  EXPECT_TRUE(Session::learner_config(c).relative_step);
  // ... with its step capped at half a perturbation (weight_perturbation.hpp, "Step cap").
  EXPECT_EQ(c.learner.max_step, 0.5);
  EXPECT_EQ(Session::learner_config(c).max_step, 0.5);
  EXPECT_EQ(c.trial.flaps_per_trial, 1);
  EXPECT_EQ(c.trial.settle_flaps, 0);
  EXPECT_EQ(c.flaps_per_candidate(), 1);
  EXPECT_EQ(c.stop.max_flaps, 1000);
  EXPECT_NE(c.link.lcm_url.find("ttl=0"), std::string::npos);
}

TEST(LearnConfig, ReadsEverySection) {
  const LearnConfig c = parse_config(R"(
run_id = 5
[policy]
period_s = 2.0
start = "square"
[trial]
flaps_per_trial = 30
settle_flaps = 15
transient = "downweight"
transient_weight = 0.3
[learner]
sampler = "gaussian"
reshape = false
baseline = "antithetic"
learning_rate = 2.0
relative_step = false
seed = 9
[stop]
max_flaps = 200
convergence_window = 40
[link]
lcm_url = "udpm://239.255.76.67:7667?ttl=0"
trial_channel = "T"
)");
  EXPECT_EQ(c.run_id, 5);
  EXPECT_EQ(c.policy.period_s, 2.0);
  EXPECT_EQ(c.policy.start, Waveform::preset_params(Preset::Square));
  EXPECT_EQ(c.trial.transient, TransientMode::DownWeight);
  EXPECT_EQ(c.flaps_per_candidate(), 45);
  EXPECT_EQ(c.learner.seed, 9u);
  EXPECT_FALSE(c.learner.reshape);
  EXPECT_EQ(c.learner.baseline, "antithetic");
  EXPECT_EQ(Session::learner_config(c).baseline, heave::learning::BaselineMode::Antithetic);
  EXPECT_FALSE(c.learner.relative_step);
  EXPECT_FALSE(Session::learner_config(c).relative_step);
  EXPECT_EQ(Session::learner_config(c).learning_rate, 2.0);
  EXPECT_EQ(c.stop.convergence_window, 40);
  EXPECT_EQ(c.link.trial_channel, "T");
}

// Priming (docs/design.md §6.2): on by default with priming.hpp's constants, settable, 0 disables.
TEST(LearnConfig, ThePrimingTableSetsTheSteadinessTest) {
  const LearnConfig d = parse_config("", "empty");
  EXPECT_TRUE(d.priming.enabled());
  EXPECT_EQ(d.priming.max_flaps, kPrimingMaxFlaps);
  EXPECT_EQ(d.priming.min_flaps, kPrimingMinFlaps);
  EXPECT_EQ(d.priming.window_flaps, kPrimingWindowFlaps);
  EXPECT_EQ(d.priming.tolerance, kPrimingTolerance);
  const LearnConfig c =
      parse_config("[priming]\nmax_flaps = 120\nmin_flaps = 20\nwindow_flaps = 8\ntolerance = 0.01\n", "t.toml");
  EXPECT_EQ(c.priming.max_flaps, 120);
  EXPECT_EQ(c.priming.min_flaps, 20);
  EXPECT_EQ(c.priming.window_flaps, 8);
  EXPECT_EQ(c.priming.tolerance, 0.01);
  const LearnConfig back = parse_config(to_toml(c), "roundtrip");
  EXPECT_EQ(back.priming.max_flaps, 120);
  EXPECT_EQ(back.priming.window_flaps, 8);
  EXPECT_EQ(back.priming.tolerance, 0.01);
  EXPECT_FALSE(parse_config("[priming]\nmax_flaps = 0\n", "t.toml").priming.enabled());
  EXPECT_NE(error_of("[priming]\nwindow_flaps = 0").find("priming: window_flaps"), std::string::npos);
  EXPECT_NE(error_of("[priming]\nmax_flaps = 5").find("priming: max_flaps"), std::string::npos);
  EXPECT_NE(error_of("[priming]\ntolerance = 2.0").find("priming: tolerance"), std::string::npos);
  EXPECT_NE(error_of("[priming]\nflaps = 3").find("is not a known key"), std::string::npos);
}

TEST(LearnConfig, SkipMeansAtLeastOneSettleFlap) {
  LearnConfig c;
  c.trial.transient = TransientMode::Skip;
  EXPECT_EQ(c.flaps_per_candidate(), 2);
  c.trial.settle_flaps = 3;
  EXPECT_EQ(c.flaps_per_candidate(), 4);
}

TEST(LearnConfig, BadInputNamesTheKeyAndWhatIsRight) {
  EXPECT_NE(error_of("[policy]\nstart = \"sawtooth\"").find("policy.start"), std::string::npos);
  EXPECT_NE(error_of("[policy]\nstart = \"sawtooth\"").find("sine, square or triangle"), std::string::npos);
  EXPECT_NE(error_of("[trial]\nflaps_per_trial = 0").find("trial.flaps_per_trial"), std::string::npos);
  EXPECT_NE(error_of("[trial]\ntransient = \"maybe\"").find("use, downweight or skip"), std::string::npos);
  EXPECT_NE(error_of("[learner]\nsigma = -1.0").find("learner.sigma"), std::string::npos);
  EXPECT_NE(error_of("[learner]\nsampler = \"uniform\"").find("gaussian or shell"), std::string::npos);
  EXPECT_NE(error_of("[learner]\nbaseline = \"paired\"").find("learner.baseline"), std::string::npos);
  EXPECT_NE(error_of("[learner]\nbaseline = \"paired\"").find("online, episodic or antithetic"), std::string::npos);
  EXPECT_NE(error_of("[policy]\nperiod = 1.0").find("policy.period is not a known key"), std::string::npos);
  EXPECT_NE(error_of("[policy]\nperiod = 1.0").find("params"), std::string::npos);  // the known list
  EXPECT_NE(error_of("[stop]\nmax_flapz = 3").find("is not a known key"), std::string::npos);
  EXPECT_NE(error_of("[stop]\nmax_flapz = 3").find("max_flaps"), std::string::npos);
  EXPECT_NE(error_of("[policy]\nparams = [1, 2]").find("exactly 5"), std::string::npos);
  EXPECT_NE(error_of("[policy]\namplitude_m = 0.2").find("start waveform"), std::string::npos);
  EXPECT_NE(error_of("[policy\n").find("t.toml:"), std::string::npos);
  EXPECT_NE(error_of("[stop]\nmax_flaps = \"many\"").find("must be an integer"), std::string::npos);
  EXPECT_NE(error_of("[learner]\nrelative_step = 1").find("learner.relative_step"), std::string::npos);
  EXPECT_NE(error_of("[learner]\nmax_step = -0.5").find("learner.max_step"), std::string::npos);
}

TEST(LearnConfig, TheConfigAsRunReadsBackTheSame) {
  LearnConfig c;
  c.run_id = 123;
  c.policy.start = {0.1, 0.2, 0.3, 0.25, 0.125};
  c.trial.transient = TransientMode::Skip;
  c.learner.sigma = 0.07;
  c.learner.baseline = "episodic";
  c.learner.relative_step = false;
  c.learner.max_step = 0.0;
  c.stop.max_flaps = 321;
  const LearnConfig back = parse_config(to_toml(c), "roundtrip");
  EXPECT_EQ(back.learner.max_step, 0.0);
  EXPECT_FALSE(back.learner.relative_step);
  EXPECT_EQ(back.run_id, 123);
  EXPECT_EQ(back.policy.start, c.policy.start);
  EXPECT_EQ(back.trial.transient, TransientMode::Skip);
  EXPECT_EQ(back.learner.sigma, 0.07);
  EXPECT_EQ(back.learner.baseline, "episodic");
  EXPECT_EQ(back.stop.max_flaps, 321);
  EXPECT_EQ(to_toml(back), to_toml(c));
}

}  // namespace
}  // namespace heave::session
