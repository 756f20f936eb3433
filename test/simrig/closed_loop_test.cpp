// run_closed_loop: a waveform through the firmware's own controller on the plant (docs/sim.md §6).
// The CLI on top of it is covered by test/integration/simulate_closed_loop_test.cpp.
#include "heave/simrig/closed_loop.hpp"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "heave/common/rig_spec.hpp"
#include "heave/simrig/sim_rig.hpp"

namespace heave::simrig {
namespace {

namespace spec = heave::rig_spec;
constexpr double kKick_radps = 0.5;  // heave simulate's default: the symmetric rigid wing needs one

sim::PlantConfig rigid(double noise) {
  sim::PlantConfig c = sim::PlantConfig::for_wing(sim::Wing::Rigid);
  c.noise_level = noise;
  return c;
}

Waveform sine(double amplitude_m = spec::kNominalAmplitude_m) {
  return Waveform::from_preset(Preset::Sine, spec::kNominalPeriod_s, amplitude_m);
}

// Bit-for-bit equality, so that NaN == NaN and -0 != +0 do not blur it.
bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

TEST(ClosedLoop, ReturnsOneRecordPerFlapAfterTheWarmUp) {
  const rig::RigConfig cfg = simulated_rig_config();
  const sim::PlantConfig plant = rigid(0.0);
  ClosedLoopStats stats;
  const auto records = run_closed_loop(plant, cfg, sine(), 3, 2, kKick_radps, &stats);
  ASSERT_EQ(records.size(), 3u);
  for (std::size_t i = 0; i < records.size(); ++i) {
    const sim::FlapRecord& r = records[i];
    EXPECT_EQ(r.flap, static_cast<int>(i) + 1);
    EXPECT_TRUE(std::isfinite(r.reward)) << r.flap;
    EXPECT_GT(r.reward, 0.0) << r.flap;
    EXPECT_TRUE(std::isfinite(r.distance_m)) << r.flap;
    EXPECT_GT(r.distance_m, 0.0) << "kicked forward, the wing swims forward: flap " << r.flap;
    EXPECT_GT(r.work_J, 0.0) << r.flap;
    // Derived fields: over one period of 1 s, mean speed is the distance per period.
    EXPECT_NEAR(r.mean_speed_mps, r.distance_m / spec::kNominalPeriod_s, 1e-3 * r.mean_speed_mps) << r.flap;
    EXPECT_NEAR(r.reynolds, r.mean_speed_mps * plant.wing_params.chord_m / plant.kinematic_viscosity_m2ps,
                1e-9 * r.reynolds)
        << r.flap;
    // eq. 3.3: c = m g d / W with the rig's reward mass.
    EXPECT_NEAR(r.reward, cfg.reward.mass_kg * 9.81 * r.distance_m / r.work_J, 2e-3 * r.reward) << r.flap;
  }
  EXPECT_GT(stats.centering_s, 0.0);
  EXPECT_LT(stats.centering_s, cfg.centering.timeout_s);
  // Ticks count centering plus the five periods run (and the few to START): no more, no fewer.
  const auto centering_ticks = static_cast<std::int64_t>(std::llround(stats.centering_s / cfg.control.tick_period_s));
  const std::int64_t run_ticks = stats.ticks - centering_ticks;
  EXPECT_GE(run_ticks, 5 * 1000);
  EXPECT_LE(run_ticks, 6 * 1000);
}

TEST(ClosedLoop, WorksWithTheDefaultRigConfigToo) {
  const auto records = run_closed_loop(rigid(0.0), rig::RigConfig{}, sine(), 1, 1, kKick_radps);
  ASSERT_EQ(records.size(), 1u);
  EXPECT_EQ(records[0].flap, 1);
  EXPECT_TRUE(std::isfinite(records[0].reward));
  EXPECT_GT(records[0].reward, 0.0);
}

// One constant waveform: POLICY_CHANGED on the first flap only. The loop's re-sends of the same
// waveform, which keep the rig from repeating a period late, are no change of policy.
TEST(ClosedLoop, AConstantWaveformIsAChangedPolicyOnTheFirstFlapOnly) {
  const auto tri = Waveform::from_preset(Preset::Triangle, spec::kNominalPeriod_s, spec::kNominalAmplitude_m);
  const auto records = run_closed_loop(rigid(0.0), simulated_rig_config(), tri, 4, 0, kKick_radps);
  ASSERT_EQ(records.size(), 4u);
  constexpr auto kChanged = static_cast<std::uint32_t>(heave::trial_t::POLICY_CHANGED);
  constexpr auto kLate = static_cast<std::uint32_t>(heave::trial_t::POLICY_LATE);
  EXPECT_EQ(records[0].flags & kChanged, kChanged) << "the first flap starts the policy";
  for (std::size_t i = 1; i < records.size(); ++i) {
    EXPECT_EQ(records[i].flags & kChanged, 0u) << "flap " << records[i].flap << " flags " << records[i].flags;
    EXPECT_EQ(records[i].flags & kLate, 0u) << "flap " << records[i].flap << " flags " << records[i].flags;
  }
}

// A fixed schedule (sine, triangle, 3 flaps each): the rig changes policy exactly where the schedule
// does, never late, and runs what it is given — each triangle hold ends on the side of the sine hold
// before it that the two waveforms run alone (as many flaps from the start) put it.
TEST(ClosedLoop, AScheduleChangesPolicyWhereItChangesAndRunsWhatItIsGiven) {
  constexpr int kHold = 3, kWarmup = 2, kFlaps = 4 * kHold;
  const Waveform s = sine();
  const auto tri = Waveform::from_preset(Preset::Triangle, spec::kNominalPeriod_s, spec::kNominalAmplitude_m);
  const auto is_tri = [](int flap_index) { return (flap_index / kHold) % 2 == 1; };  // 0-based, after warm-up
  const PolicySchedule schedule = [&](int period) -> const Waveform& {
    return period >= kWarmup && is_tri(period - kWarmup) ? tri : s;
  };
  const auto records = run_closed_loop(rigid(0.0), simulated_rig_config(), schedule, kFlaps, kWarmup, kKick_radps);
  ASSERT_EQ(records.size(), static_cast<std::size_t>(kFlaps));
  constexpr auto kChanged = static_cast<std::uint32_t>(heave::trial_t::POLICY_CHANGED);
  constexpr auto kLate = static_cast<std::uint32_t>(heave::trial_t::POLICY_LATE);
  for (int i = 0; i < kFlaps; ++i) {
    const bool change = i > 0 ? is_tri(i) != is_tri(i - 1) : is_tri(0);
    EXPECT_EQ((records[i].flags & kChanged) != 0, change) << "flap index " << i << " flags " << records[i].flags;
    EXPECT_EQ(records[i].flags & kLate, 0u) << "flap index " << i;
  }
  const auto tri_alone = run_closed_loop(rigid(0.0), simulated_rig_config(), tri, 1, kWarmup + kHold, kKick_radps);
  const auto sine_alone = run_closed_loop(rigid(0.0), simulated_rig_config(), s, 1, kWarmup + kHold, kKick_radps);
  const double alone = tri_alone[0].reward - sine_alone[0].reward;
  ASSERT_GT(std::abs(alone), 0.1 * sine_alone[0].reward) << "the two waveforms must earn clearly different rewards";
  for (int hold = 1; hold < kFlaps / kHold; hold += 2) {
    const int last_tri = hold * kHold + kHold - 1, last_sine = hold * kHold - 1;
    EXPECT_GT((records[last_tri].reward - records[last_sine].reward) * alone, 0.0) << "hold " << hold;
  }
}

TEST(ClosedLoop, AScheduleMixingPeriodsIsRefusedNamingThem) {
  const Waveform s = sine();
  const auto slow = Waveform::from_preset(Preset::Sine, 2.0 * spec::kNominalPeriod_s, spec::kNominalAmplitude_m);
  const PolicySchedule schedule = [&](int period) -> const Waveform& { return period < 1 ? s : slow; };
  try {
    (void)run_closed_loop(rigid(0.0), simulated_rig_config(), schedule, 2, 0, kKick_radps);
    FAIL() << "a schedule of 1 s and 2 s periods was run";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("share one period"), std::string::npos) << what;
    EXPECT_NE(what.find("period 1 lasts 2.0"), std::string::npos) << "names the odd one: " << what;
  }
}

TEST(ClosedLoop, AWaveformTheRigRejectsThrowsNamingTheRejection) {
  const double too_far = simulated_rig_config().limits.max_amplitude_m + 0.02;
  try {
    (void)run_closed_loop(rigid(0.0), simulated_rig_config(), sine(too_far), 3, 2, kKick_radps);
    FAIL() << "an amplitude of " << too_far << " m was run";
  } catch (const PolicyRejected& e) {  // heave simulate exits 3 on it
    const std::string what = e.what();
    EXPECT_NE(what.find("rejects"), std::string::npos) << what;
    EXPECT_NE(what.find("amplitude"), std::string::npos) << "names the limit broken: " << what;
  }
}

// Same plant config and seed, same bits (docs/sim.md §2): with the default noise on, so that the
// seeded draws are part of what must repeat.
TEST(ClosedLoop, SameInputsGiveBitIdenticalRecords) {
  const rig::RigConfig cfg = simulated_rig_config();
  ClosedLoopStats s1, s2;
  const auto a = run_closed_loop(rigid(1.0), cfg, sine(), 2, 1, kKick_radps, &s1);
  const auto b = run_closed_loop(rigid(1.0), cfg, sine(), 2, 1, kKick_radps, &s2);
  ASSERT_EQ(a.size(), 2u);
  ASSERT_EQ(b.size(), a.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].flap, b[i].flap);
    EXPECT_TRUE(same_bits(a[i].reward, b[i].reward)) << i;
    EXPECT_TRUE(same_bits(a[i].distance_m, b[i].distance_m)) << i;
    EXPECT_TRUE(same_bits(a[i].work_J, b[i].work_J)) << i;
    EXPECT_TRUE(same_bits(a[i].mean_speed_mps, b[i].mean_speed_mps)) << i;
    EXPECT_TRUE(same_bits(a[i].reynolds, b[i].reynolds)) << i;
    EXPECT_EQ(a[i].flags, b[i].flags) << i;
  }
  EXPECT_EQ(s1.ticks, s2.ticks);
  EXPECT_TRUE(same_bits(s1.centering_s, s2.centering_s));
  // The seed does reach the run, so the equality above is not that of a noise-free run.
  sim::PlantConfig other = rigid(1.0);
  other.seed = 2;
  const auto c = run_closed_loop(other, cfg, sine(), 2, 1, kKick_radps);
  ASSERT_EQ(c.size(), a.size());
  EXPECT_FALSE(same_bits(c[0].reward, a[0].reward));
}

}  // namespace
}  // namespace heave::simrig
