// Online learning on the whole simulated rig in one process (thesis ch. 5): plant + emulated CAN
// devices + firmware core in lockstep, the session and the learner on top, one flap per trial.
// Yardstick: the best noise-free reward the plant allows at this T and A, found offline by NLopt
// LN_BOBYQA over the five knots (z prescribed). Numbers are printed for the report.
#include <algorithm>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>

#include "heave/bench/yardsticks.hpp"
#include "heave/common/rig_spec.hpp"
#include "heave/simrig/session_rig.hpp"

namespace heave {
namespace {

constexpr int kFlaps = 1000;
constexpr int kSeeds = 10;
constexpr int kEvalEvery = 10;  // trials between noise-free evaluations of the mean

struct Outcome {
  double final_reward = 0.0;  // noise-free reward of the final mean policy
  Waveform final_waveform;
  Waveform start_waveform;
  int flaps_to_90 = -1;  // first evaluated trial whose mean reaches 90 % of the best
};

// Watches the mean after every trial and evaluates it noise-free every kEvalEvery trials.
class MeanTracker final : public session::SessionObserver {
 public:
  MeanTracker(sim::Wing wing, double target) : wing_(wing), target_(target) {}
  void attach(const session::Session* s) { s_ = s; }
  void on_progress(const session::Progress& p) override {
    if (flaps_to_90 >= 0 || p.trials == 0 || p.trials % kEvalEvery != 0 || p.trials == last_) return;
    last_ = p.trials;
    if (bench::noise_free_reward(wing_, s_->mean_waveform()) >= target_) flaps_to_90 = static_cast<int>(p.flaps);
  }
  int flaps_to_90 = -1;

 private:
  sim::Wing wing_;
  double target_;
  const session::Session* s_ = nullptr;
  std::int64_t last_ = -1;
};

Outcome learn(sim::Wing wing, Preset start, std::uint64_t seed, double target) {
  session::LearnConfig cfg;
  cfg.run_id = static_cast<std::int64_t>(seed);
  cfg.policy.period_s = wing == sim::Wing::Pitching ? rig_spec::kPitchingPeriod_s : rig_spec::kNominalPeriod_s;
  cfg.policy.amplitude_m = rig_spec::kNominalAmplitude_m;
  cfg.policy.start = Waveform::preset_params(start);
  cfg.learner.seed = seed;
  // Each wing's reward in the rigid wing's units at the start (bench::learning_rate_scale says why).
  cfg.learner.learning_rate *= bench::learning_rate_scale(wing, cfg.policy.start, cfg.policy.period_s);
  cfg.stop.max_flaps = kFlaps;
  simrig::SessionRigOptions ro;
  ro.wing = wing;
  ro.seed = seed;
  simrig::SessionRig rig(ro);
  MeanTracker tracker(wing, target);
  session::Session s(cfg, nullptr, rig, &tracker);
  tracker.attach(&s);
  EXPECT_TRUE(rig.run(s, cfg.policy.period_s * (3.0 * kFlaps)));
  EXPECT_EQ(s.phase(), session::Session::Phase::Done) << s.outcome();
  EXPECT_EQ(rig.rejected_policies(), 0) << rig.last_rejection();
  Outcome o;
  o.final_waveform = s.mean_waveform();
  o.start_waveform = Waveform(cfg.policy.start, cfg.policy.period_s, cfg.policy.amplitude_m);
  o.final_reward = bench::noise_free_reward(wing, o.final_waveform);
  o.flaps_to_90 = tracker.flaps_to_90;
  return o;
}

const bench::Optimum& rigid_optimum() {
  static const bench::Optimum best =
      bench::best_noise_free(sim::Wing::Rigid, rig_spec::kNominalPeriod_s, rig_spec::kNominalAmplitude_m);
  return best;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const auto i = static_cast<std::size_t>(pos);
  const double f = pos - static_cast<double>(i);
  return i + 1 < v.size() ? v[i] * (1.0 - f) + v[i + 1] * f : v[i];
}

// The waveform whose knots are the mean of the runs' normalised knots (seed 0 when printed).
Waveform centroid(const std::vector<Waveform>& runs, double period_s, double amplitude_m) {
  Waveform::Params mean{};
  for (const Waveform& w : runs) {
    const Waveform::Params p = w.normalized_params();
    for (std::size_t k = 0; k < mean.size(); ++k) mean[k] += p[k] / static_cast<double>(runs.size());
  }
  return Waveform(mean, period_s, amplitude_m);
}

class RigidLearning : public ::testing::TestWithParam<Preset> {};

TEST_P(RigidLearning, ReachesNinetyPercentOfTheOptimumAndMovesTowardTheTriangle) {
  const bench::Optimum& best = rigid_optimum();
  const Waveform tri = Waveform::from_preset(Preset::Triangle, 1.0, 1.0);
  std::printf("noise-free optimum (LN_BOBYQA, %d evaluations): reward %.4f, knots", best.evaluations, best.reward);
  for (double k : Waveform(best.params, 1.0, 1.0).normalized_params()) std::printf(" %.3f", k);
  std::printf("\n");
  ASSERT_GT(best.reward, 0.0);
  std::vector<double> finals, to90;
  int closer = 0;
  for (int seed = 1; seed <= kSeeds; ++seed) {
    const Outcome o = learn(sim::Wing::Rigid, GetParam(), static_cast<std::uint64_t>(seed), 0.9 * best.reward);
    const double d_tri = shape_distance(o.final_waveform, tri),
                 d_start = shape_distance(o.final_waveform, o.start_waveform);
    std::printf("seed %2d: final %.4f (%.1f %% of best), to-90%% %5d flaps, d(triangle) %.4f, d(start) %.4f\n", seed,
                o.final_reward, 100.0 * o.final_reward / best.reward, o.flaps_to_90, d_tri, d_start);
    finals.push_back(o.final_reward);
    to90.push_back(o.flaps_to_90 < 0 ? 1e9 : o.flaps_to_90);  // never: counts as beyond the budget
    closer += d_tri < d_start ? 1 : 0;
  }
  const double med = median(finals);
  std::printf("%s: median final %.4f = %.1f %% of best; flaps to 90 %%: median %.0f, IQR %.0f..%.0f\n",
              std::string(preset_name(GetParam())).c_str(), med, 100.0 * med / best.reward, median(to90),
              quantile(to90, 0.25), quantile(to90, 0.75));
  EXPECT_GE(med, 0.9 * best.reward);
  EXPECT_GE(closer, kSeeds / 2 + 1) << "the median run must end closer to the triangle than to its start";
}

INSTANTIATE_TEST_SUITE_P(Starts, RigidLearning, ::testing::Values(Preset::Sine, Preset::Square),
                         [](const auto& info) { return std::string(preset_name(info.param)); });

// Thesis §5.1.1: the same learner, on a wing free to pitch, finds a different optimal waveform.
// The rigid wing starts from the sine and the pitching wing from the triangle (the rigid wing's
// answer), so each has to move, the pitching one away from the triangle.
// Three ways of saying "clearly": (1) every pitching result is farther from every rigid result than
// the rigid results (or the pitching ones) are from each other; (2) each wing's centroid (the mean
// of its runs' knots) sits on its side of the sine/triangle pair (rigid nearer the triangle, pitching
// nearer the sine; docs/sim.md §4 has the plant's optima; the pitching margin is small); (3) on the
// pitching wing its own learned waveform beats the rigid wing's by
// more than one flap's reward noise (3-4 %), so the rig itself could tell them apart. (On the rigid
// wing the landscape is flat along that direction: the figure is printed, not asserted.)
TEST(PitchingLearning, EndsAtAWaveformClearlyDifferentFromTheRigidWings) {
  constexpr int kPairs = 3;
  constexpr double kFlapNoise = 0.03;  // flap-to-flap reward noise at noise level 1 (test/sim)
  const double T_r = rig_spec::kNominalPeriod_s, T_p = rig_spec::kPitchingPeriod_s, A = rig_spec::kNominalAmplitude_m;
  std::vector<Waveform> rigid, pitching;
  for (int seed = 1; seed <= kPairs; ++seed) {
    rigid.push_back(learn(sim::Wing::Rigid, Preset::Sine, static_cast<std::uint64_t>(seed), 1e9).final_waveform);
    pitching.push_back(
        learn(sim::Wing::Pitching, Preset::Triangle, static_cast<std::uint64_t>(seed), 1e9).final_waveform);
  }
  double spread = 0.0, apart = 1e9;
  for (int i = 0; i < kPairs; ++i)
    for (int j = 0; j < kPairs; ++j) {
      if (i < j)
        spread = std::max({spread, shape_distance(rigid[i], rigid[j]), shape_distance(pitching[i], pitching[j])});
      apart = std::min(apart, shape_distance(rigid[i], pitching[j]));
    }
  std::printf("pitching vs rigid: closest pair %.4f apart, largest same-wing spread %.4f\n", apart, spread);
  EXPECT_GT(apart, spread);

  const Waveform tri = Waveform::from_preset(Preset::Triangle, T_r, A),
                 sine = Waveform::from_preset(Preset::Sine, T_r, A);
  auto print = [&](const char* what, int seed, const Waveform& w) {
    std::printf("seed %d %-9s knots", seed, what);
    for (double k : w.normalized_params()) std::printf(" %.3f", k);
    std::printf("  d(triangle) %.3f d(sine) %.3f\n", shape_distance(w, tri), shape_distance(w, sine));
  };
  for (int i = 0; i < kPairs; ++i) {
    print("rigid", i + 1, rigid[i]);
    print("pitching", i + 1, pitching[i]);
  }
  // (2) on each wing's centroid, not per run: on the pitching wing one run's end point moves with its
  // noise across the midpoint (with the plant's polar-method normals seed 3 ends nearer the triangle).
  const Waveform rigid_mean = centroid(rigid, T_r, A), pitching_mean = centroid(pitching, T_r, A);
  print("rigid", 0, rigid_mean);
  print("pitching", 0, pitching_mean);
  EXPECT_LT(shape_distance(rigid_mean, tri), shape_distance(rigid_mean, sine));
  EXPECT_LT(shape_distance(pitching_mean, sine), shape_distance(pitching_mean, tri));

  auto on = [A](sim::Wing wing, const Waveform& w, double period_s) {
    return bench::noise_free_reward(wing, Waveform(w.params(), period_s, A));
  };
  double lead_pitching = 1e9, lead_rigid = 1e9;  // smallest relative lead of the wing's own result
  for (int i = 0; i < kPairs; ++i)
    for (int j = 0; j < kPairs; ++j) {
      lead_pitching = std::min(
          lead_pitching, on(sim::Wing::Pitching, pitching[j], T_p) / on(sim::Wing::Pitching, rigid[i], T_p) - 1.0);
      lead_rigid =
          std::min(lead_rigid, on(sim::Wing::Rigid, rigid[i], T_r) / on(sim::Wing::Rigid, pitching[j], T_r) - 1.0);
    }
  std::printf(
      "own learned waveform ahead of the other wing's: on the pitching wing by >= %.1f %%, on the rigid wing by >= "
      "%.1f %%\n",
      100.0 * lead_pitching, 100.0 * lead_rigid);
  EXPECT_GT(lead_pitching, kFlapNoise);
}

}  // namespace
}  // namespace heave
