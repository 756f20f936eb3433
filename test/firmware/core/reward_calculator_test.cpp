#include "heave/rig/reward_calculator.hpp"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

namespace heave::rig {
namespace {

using T = heave::trial_t;

TEST(RewardCalculator, MatchesTheIntegratorOnTheSameSamples) {
  RewardConfig rc;
  rc.mass_kg = 0.5;
  RewardCalculator calc(rc, 1e-3);
  heave::RewardIntegrator ref(0.5, rc.min_work_J);
  calc.begin(3, 11, std::int32_t{T::POLICY_CHANGED});
  double err2 = 0.0;
  for (int i = 0; i <= 1000; ++i) {
    const double t = i * 1e-3;
    const double zdot = 0.2 * std::cos(2 * std::numbers::pi * t);
    const double f = 3.0 * std::sin(2 * std::numbers::pi * t + 0.3);
    const double err = 1e-4 * std::sin(7 * t);
    calc.add(RewardSample{0.1 + 0.01 * t, f, zdot, 0.5, err, false, false});
    ref.add(1e-3, 0.1 + 0.01 * t, f, zdot);
    err2 += err * err;
  }
  const T tr = calc.finish();
  const heave::RewardResult r = ref.result();
  EXPECT_EQ(tr.run_id, 3);
  EXPECT_EQ(tr.policy_seq, 11);
  EXPECT_EQ(tr.num_samples, 1001);
  EXPECT_DOUBLE_EQ(tr.reward, r.reward);
  EXPECT_DOUBLE_EQ(tr.work_J, r.work_J);
  EXPECT_DOUBLE_EQ(tr.distance_m, r.distance_m);
  EXPECT_NEAR(tr.period_s, 1.0, 1e-12);
  EXPECT_NEAR(tr.tracking_rms_m, std::sqrt(err2 / 1001), 1e-15);
  EXPECT_NEAR(tr.mean_rate_radps, 0.5, 1e-12);
  EXPECT_EQ(tr.flags, std::int32_t{T::POLICY_CHANGED});
}

TEST(RewardCalculator, FlagsSaturationLostSamplesAndNoEnergy) {
  RewardCalculator calc(RewardConfig{}, 1e-3);
  calc.begin(1, 1, 0);
  for (int i = 0; i < 10; ++i) calc.add(RewardSample{0.1, 0.0, 0.0, 0.0, 0.0, i == 3, i == 5});
  const T tr = calc.finish();
  EXPECT_TRUE(tr.flags & T::SATURATED);
  EXPECT_TRUE(tr.flags & T::LOST_SAMPLES);
  EXPECT_TRUE(tr.flags & T::NO_ENERGY) << "no work: reward flagged, not divided by zero";
  EXPECT_EQ(tr.reward, 0.0);
}

TEST(RewardCalculator, BeginResets) {
  RewardCalculator calc(RewardConfig{}, 1e-3);
  calc.begin(1, 1, std::int32_t{T::POLICY_LATE});
  calc.add(RewardSample{1, 1, 1, 1, 1, true, true});
  calc.begin(1, 2, 0);
  EXPECT_EQ(calc.num_samples(), 0);
  calc.add(RewardSample{0.1, 2.0, 0.1, 0.0, 0.0, false, false});
  calc.add(RewardSample{0.1, 2.0, 0.1, 0.0, 0.0, false, false});
  const T tr = calc.finish();
  EXPECT_EQ(tr.policy_seq, 2);
  EXPECT_EQ(tr.flags, 0);
  calc.stop();
  EXPECT_FALSE(calc.active());
}

}  // namespace
}  // namespace heave::rig
