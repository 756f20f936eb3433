// Learning from the model (docs/design.md §6.5) as `heave demo --prior FILE --plant TRUE.toml` runs
// it: a session against the simulated rig (plant, emulated devices, firmware core in lockstep) on a
// "true" plant, the learner started from a model's prior, the mean's noise-free reward on the true
// plant tracked after every trial (OptimumTracker). With the true plant as its own model the run is at
// 95 % of the optimum from its first flap, far sooner than from a start with room to climb (the
// smoothed square, as test/e2e/three_process_test.sh); with a model 30 %
// off, whose optimum is a poor waveform on the true plant, the learner's own estimate takes over and
// still climbs to 95 % of the true plant's optimum. With the true plant as its model the mean also
// stays near the optimum: the model's curvature caps the step (docs/design.md §6.5, "Step"); at the
// thesis' η = 4.4 it wandered off the optimum's kink to 16-76 % within 20 flaps.
#include <algorithm>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "heave/bench/model_prior.hpp"
#include "heave/bench/optimum_tracker.hpp"
#include "heave/session/session.hpp"
#include "heave/sim/plant_file.hpp"
#include "heave/simrig/session_rig.hpp"

namespace heave::bench {
namespace {

constexpr double kStaysNear = 0.9;  // the mean's fraction of the optimum at the end, with the prior
constexpr int kSeeds = 3;
// From the square: the three seeds reach 95 % after 39-66 flaps. From the thesis' start, the sine at
// 88 % of the optimum, the capped learner (learner.max_step) reaches it after 5-12, so there the
// prior saves no more than that (the uncapped learner took 63-145; docs/benchmarks.md).
constexpr int kFlapsWithout = 200;
constexpr int kFlapsWithPrior = 20;  // from the true optimum: at 95 % before the first flap
// From the 30 %-off model: 95 % after 27 flaps; 265 without the step cap (155 before η was capped,
// design.md §6.5).
constexpr int kFlapsFromWrongModel = 400;
constexpr double kFarFewer = 20.0;   // "far fewer flaps": at least 20x (1 flap standing in for 0)
constexpr double kModelError = 0.3;  // the wrong model: each fitted parameter 30 % off

const sim::PlantConfig& truth() {
  static const sim::PlantConfig p = sim::shipped_plant(sim::Wing::Rigid);
  return p;
}

double truth_optimum() {
  static const double r = solve_model_prior(truth(), session::LearnConfig{}).reward;
  return r;
}

// The parameters heave sysid fits (docs/sysid.md), alternately 30 % up and down: a model whose own
// optimum is a poor waveform on the true plant (about half its optimum's reward).
sim::PlantConfig thirty_percent_off() {
  sim::PlantConfig m = truth();
  double* fitted[] = {&m.wing_params.base_drag_coeff,
                      &m.separated_lift_coeff,
                      &m.separated_drag_coeff,
                      &m.wing_params.added_mass_coeff,
                      &m.bearing_viscous_Nmsprad,
                      &m.slip_ring_friction_Nm,
                      &m.wake_decay_s,
                      &m.tank_spin_down_s};
  for (std::size_t i = 0; i < std::size(fitted); ++i) *fitted[i] *= i % 2 == 0 ? 1.0 - kModelError : 1.0 + kModelError;
  return m;
}

struct LearnRun {
  std::optional<std::int64_t> to95;  // budget flaps until the mean reached 95 % of the true optimum
  double start_fraction = 0.0, final_fraction = 0.0;
};

LearnRun learn(const sim::PlantConfig* model, int flaps, std::uint64_t seed, Preset start = Preset::Sine) {
  session::LearnConfig cfg;
  cfg.policy.start = Waveform::preset_params(start);
  cfg.policy.start_name = std::string(preset_name(start));
  cfg.run_id = static_cast<std::int64_t>(seed);
  cfg.learner.seed = seed;
  cfg.stop.max_flaps = flaps;
  if (model) apply_prior(cfg, solve_model_prior(*model, cfg), "model");
  simrig::SessionRigOptions ro;
  ro.plant = truth();
  ro.seed = seed;
  ro.raw = false;
  simrig::SessionRig rig(ro);
  OptimumTracker tracker(truth(), cfg.policy, truth_optimum());
  session::Session s(cfg, nullptr, rig, &tracker);
  tracker.attach(s);
  EXPECT_TRUE(rig.run(s, cfg.policy.period_s * (2.0 * flaps + cfg.priming.max_flaps + 200.0)));
  EXPECT_EQ(s.phase(), session::Session::Phase::Done) << s.outcome();
  LearnRun r;
  r.to95 = tracker.flaps_to_target();
  r.start_fraction = tracker.points().front().fraction;
  r.final_fraction = tracker.points().back().fraction;
  return r;
}

TEST(PriorLearning, WithTheTruePlantAsItsModelTheRunReaches95PercentFarSooner) {
  std::vector<double> without;
  for (std::uint64_t seed = 1; seed <= kSeeds; ++seed) {
    const LearnRun a = learn(nullptr, kFlapsWithout, seed, Preset::Square), b = learn(&truth(), kFlapsWithPrior, seed);
    std::printf(
        "seed %llu: without a prior %lld flaps to 95 %% (start %.3f, end %.3f); with %lld (start %.3f, end %.3f)\n",
        static_cast<unsigned long long>(seed), static_cast<long long>(a.to95.value_or(-1)), a.start_fraction,
        a.final_fraction, static_cast<long long>(b.to95.value_or(-1)), b.start_fraction, b.final_fraction);
    ASSERT_TRUE(b.to95.has_value());
    EXPECT_EQ(*b.to95, 0) << "the model's optimum is the true plant's: 95 % before the first flap";
    EXPECT_GE(b.final_fraction, kStaysNear) << "the capped step keeps the mean near the optimum it started at";
    EXPECT_LT(a.start_fraction, 0.95) << "the square is below the target";
    without.push_back(a.to95 ? static_cast<double>(*a.to95) : static_cast<double>(kFlapsWithout));
  }
  std::sort(without.begin(), without.end());
  EXPECT_GE(without[kSeeds / 2], kFarFewer * 1.0) << "median flaps to 95 % without a prior, against 0 with it";
}

TEST(PriorLearning, FromAModelThirtyPercentOffLearningStillConvergesToTheTruePlantsOptimum) {
  const sim::PlantConfig model = thirty_percent_off();
  const LearnRun r = learn(&model, kFlapsFromWrongModel, 1);
  std::printf("30 %% off: start %.3f of the true optimum, 95 %% after %lld flaps, end %.3f\n", r.start_fraction,
              static_cast<long long>(r.to95.value_or(-1)), r.final_fraction);
  EXPECT_LT(r.start_fraction, 0.8) << "the wrong model's optimum is a poor waveform on the true plant";
  EXPECT_TRUE(r.to95.has_value()) << "the learner's own estimate must take over and climb";
}

}  // namespace
}  // namespace heave::bench
