// Unit checks of the plant: configuration, sensor models, the drive train, bad input.
#include "heave/sim/plant.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "heave/test/allocation_counter.hpp"

using namespace heave::sim;
namespace rig_spec = heave::rig_spec;
using heave::Waveform;

namespace {
PlantConfig quiet(Wing wing = Wing::Rigid) {
  PlantConfig c = PlantConfig::for_wing(wing);
  c.noise_level = 0.0;
  return c;
}
}  // namespace

TEST(Wing, NamesRoundTrip) {
  for (Wing w : {Wing::Rigid, Wing::Rubber, Wing::Pitching}) EXPECT_EQ(parse_wing(wing_name(w)), w);
  EXPECT_FALSE(parse_wing("flat").has_value());
}

TEST(WingParams, RigidWingIsTheThesisTitaniumPlate) {
  const WingParams p = WingParams::defaults(Wing::Rigid);
  EXPECT_DOUBLE_EQ(p.span_m, 0.72);
  EXPECT_DOUBLE_EQ(p.chord_m, 0.05);
  EXPECT_NEAR(p.mass_kg, 0.514, 0.001);  // 4500 kg/m^3 x 72 x 5 x 0.3175 cm
  // Thesis §3.3: submerged weight 1.96 N per half-wing.
  EXPECT_NEAR((4500.0 - 1000.0) / 4500.0 * p.mass_kg * 9.81 / 2.0, 1.96, 0.02);
  EXPECT_GT(WingParams::defaults(Wing::Rubber).flap_chord_m, 0.0);
  EXPECT_TRUE(WingParams::defaults(Wing::Pitching).pitching);
}

TEST(Sensors, LinearEncoderIsQuantisedWithAnArbitraryZero) {
  Plant plant(quiet());
  EXPECT_EQ(plant.sense().linear_counts, rig_spec::kLinearEncoderZeroCounts);
  EXPECT_NE(rig_spec::kLinearEncoderZeroCounts, 0);
  plant.step_prescribed({0.0123456, 0.0, 0.0}, 1e-3);
  EXPECT_EQ(plant.sense().linear_counts, rig_spec::kLinearEncoderZeroCounts + 12346);
  plant.step_prescribed({-0.02, 0.0, 0.0}, 1e-3);
  EXPECT_EQ(plant.sense().linear_counts, rig_spec::kLinearEncoderZeroCounts - 20000);
}

TEST(Sensors, RotaryEncoderCounts5000PerRevAndSeesTheIndex) {
  PlantConfig c = quiet();
  c.initial_wing_rate_radps = 6.0;
  Plant plant(c);
  int index_pulses = 0;
  for (int k = 0; k < 8000; ++k) {
    plant.step_prescribed({0.0, 0.0, 0.0}, 1e-3);
    const Sensors s = plant.sense();
    index_pulses += s.rotary_index_seen ? 1 : 0;
    const double expected = plant.truth().wing_angle_rad / (2.0 * M_PI) * 5000.0;
    ASSERT_NEAR(s.rotary_counts, expected, 0.51);
  }
  const double revs = plant.truth().wing_angle_rad / (2.0 * M_PI);
  ASSERT_GT(revs, 1.0);  // it coasted at least one turn
  EXPECT_EQ(index_pulses,
            int(std::floor((plant.truth().wing_angle_rad - c.rotary_index_angle_rad) / (2.0 * M_PI))) + 1);
}

TEST(Sensors, LoadCellReadsOffsetPlusGainTimesForceAndFlagsOverRange) {
  Plant plant(quiet());
  const Sensors rest = plant.sense();
  EXPECT_EQ(rest.load_cell_raw, rig_spec::kLoadCellOffsetCounts);
  plant.step_prescribed({0.0, 0.0, 20.0}, 1e-3);
  const double f = plant.truth().load_cell_force_N;
  EXPECT_GT(f, 20.0);  // wing + added mass accelerate at 20 m/s^2
  const Sensors s = plant.sense();
  EXPECT_EQ(s.load_cell_raw, rig_spec::kLoadCellOffsetCounts + std::lround(f * rig_spec::kLoadCellCountsPerN));
  EXPECT_FALSE(s.load_cell_over_range);
  plant.step_prescribed({0.0, 0.0, 400.0}, 1e-3);
  EXPECT_TRUE(plant.sense().load_cell_over_range);
}

TEST(Sensors, LoadCellNoiseIsSeeded) {
  PlantConfig c = PlantConfig::for_wing(Wing::Rigid);
  Plant a(c), b(c);
  c.seed = 2;
  Plant other(c);
  int differ = 0;
  for (int k = 0; k < 50; ++k) {
    const auto sa = a.sense(), sb = b.sense(), so = other.sense();
    ASSERT_EQ(sa.load_cell_raw, sb.load_cell_raw);
    differ += sa.load_cell_raw != so.load_cell_raw;
  }
  EXPECT_GT(differ, 25);
}

TEST(Drive, TorqueFollowsTheMotorLineAndTheCurrentLimit) {
  Plant plant(quiet());
  plant.step_torque(100.0, 1e-3);
  const double stall = rig::kMotorStallTorque_Nm;
  EXPECT_LE(plant.truth().motor_torque_Nm, stall + 1e-12);
  EXPECT_GT(plant.truth().motor_torque_Nm, 0.9 * stall);  // nearly at rest: nearly stall torque
  for (int k = 0; k < 200; ++k) plant.step_torque(100.0, 1e-3);
  // Spinning up the motor eats into the available torque (linear torque-speed line).
  const double omega_m = plant.truth().crank_rate_radps * rig::kGearRatio;
  EXPECT_LT(omega_m, rig::kMotorNoLoadSpeed_radps);
  EXPECT_GT(omega_m, 0.1 * rig::kMotorNoLoadSpeed_radps);
  EXPECT_NEAR(plant.truth().motor_torque_Nm, stall * (1.0 - omega_m / rig::kMotorNoLoadSpeed_radps), 0.02 * stall);
  EXPECT_NEAR(plant.sense().drive_current_A, plant.truth().motor_torque_Nm / rig::kMotorTorqueConstant_NmpA, 1e-9);
}

TEST(Drive, PdControlTracksASineThroughTheYoke) {
  Plant plant(quiet());
  const Waveform w = Waveform::from_preset(heave::Preset::Sine, 1.0, rig_spec::kNominalAmplitude_m);
  double sq = 0.0;
  int n = 0;
  for (int k = 1; k <= 3000; ++k) {
    const auto ref = w.at(k * 1e-3);
    const auto t = plant.truth();
    plant.step_torque(180.0 * (ref.z_m - t.z_m) + 5.0 * (ref.zdot_mps - t.zdot_mps), 1e-3);
    if (k > 1000) {
      sq += std::pow(plant.truth().z_m - w.at(k * 1e-3).z_m, 2);
      ++n;
    }
  }
  EXPECT_LT(std::sqrt(sq / n), 3e-3);  // P/PD tracking of thesis §3.4: a few mm at most
}

TEST(Plant, NonFiniteInputNeverReachesTheState) {
  Plant plant(quiet());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  plant.step_prescribed({nan, 0.0, 0.0}, 1e-3);
  plant.step_torque(nan, 1e-3);
  plant.step_torque(std::numeric_limits<double>::infinity(), nan);
  plant.kick(nan);
  const Truth t = plant.truth();
  for (double v : {t.z_m, t.zdot_mps, t.zddot_mps2, t.wing_rate_radps, t.load_cell_force_N, t.motor_torque_Nm})
    EXPECT_TRUE(std::isfinite(v));
  EXPECT_EQ(t.motor_torque_Nm, 0.0);
}

TEST(Plant, PrescribedZIsClippedToTheYoke) {
  Plant plant(quiet());
  plant.step_prescribed({1.0, 0.0, 0.0}, 1e-3);
  EXPECT_DOUBLE_EQ(plant.truth().z_m, rig_spec::kYokeRadius_m);
}

// Prescribed steps leave the crank to be derived from z (truth() and the next torque step do it):
// both must see phi = asin(z / R) and phi-dot = z-dot / (R cos phi), so a switch to torque control
// continues from where z was, with no jump.
TEST(Plant, PrescribedStepsHandTheCrankToTheDriveTrain) {
  Plant plant(quiet());
  const Waveform w = Waveform::from_preset(heave::Preset::Sine, 1.0, rig_spec::kNominalAmplitude_m);
  for (int k = 1; k <= 130; ++k) plant.step_prescribed(w.at(k * 1e-3), 1e-3);
  const Truth before = plant.truth();
  const double R = rig_spec::kYokeRadius_m;
  EXPECT_DOUBLE_EQ(before.crank_angle_rad, std::asin(before.z_m / R));
  EXPECT_NEAR(before.crank_rate_radps, before.zdot_mps / (R * std::cos(before.crank_angle_rad)), 1e-12);
  const Plant::RewardSignals r = plant.reward_signals();
  EXPECT_EQ(r.forward_speed_mps, before.forward_speed_mps);
  EXPECT_EQ(r.load_cell_force_N, before.load_cell_force_N);
  EXPECT_EQ(r.zdot_mps, before.zdot_mps);
  // One unpowered 1 ms drive step: z moves by about z-dot dt (the crank kept its speed), not back to
  // the crank's initial angle.
  plant.step_torque(0.0, 1e-3);
  const Truth after = plant.truth();
  EXPECT_NEAR(after.z_m, before.z_m + before.zdot_mps * 1e-3, 2e-5);
  EXPECT_NEAR(after.crank_rate_radps, before.crank_rate_radps, 0.05 * std::abs(before.crank_rate_radps));
}

TEST(Plant, KickAddsSpin) {
  Plant plant(quiet());
  plant.kick(0.7);
  plant.step_prescribed({0.0, 0.0, 0.0}, 1e-3);
  EXPECT_GT(plant.truth().wing_rate_radps, 0.6);
  EXPECT_LT(plant.truth().wing_rate_radps, 0.7);
}

TEST(Plant, StepsNeverAllocate) {
  {  // the hook itself works (so a zero below means something)
    heave::test::CountingAllocations counting;
    std::vector<int> probe(3);
    probe[0] = 1;
  }
  ASSERT_EQ(heave::test::allocations(), 1);
  for (Wing wing : {Wing::Rigid, Wing::Rubber, Wing::Pitching}) {
    Plant plant(PlantConfig::for_wing(wing));
    const Waveform w = Waveform::from_preset(heave::Preset::Triangle, 1.0, rig_spec::kNominalAmplitude_m);
    {
      heave::test::CountingAllocations counting;
      for (int k = 1; k <= 2000; ++k) {
        plant.step_prescribed(w.at(k * 1e-3), 1e-3);
        plant.step_torque(0.1, 1e-3);
        (void)plant.sense();
      }
    }
    EXPECT_EQ(heave::test::allocations(), 0) << wing_name(wing);
  }
}

TEST(Drive, TenClosedLoopMinutesStayFinite) {
  for (Wing wing : {Wing::Rigid, Wing::Pitching}) {
    Plant plant(PlantConfig::for_wing(wing));
    plant.kick(0.5);
    const Waveform w = Waveform::from_preset(heave::Preset::Square, 1.0, rig_spec::kNominalAmplitude_m);
    for (int k = 1; k <= 600000; ++k) {
      const auto ref = w.at(k * 1e-3);
      const auto t = plant.truth();
      plant.step_torque(180.0 * (ref.z_m - t.z_m) + 5.0 * (ref.zdot_mps - t.zdot_mps), 1e-3);
      if (k % 1000 == 0) {
        const Truth s = plant.truth();
        ASSERT_TRUE(std::isfinite(s.z_m) && std::isfinite(s.wing_rate_radps) && std::isfinite(s.load_cell_force_N) &&
                    std::isfinite(s.pitch_angle_rad))
            << wing_name(wing) << " at " << k;
        ASSERT_LE(std::abs(s.z_m), rig_spec::kYokeRadius_m);
      }
    }
  }
}

// impose_gust scales the pressure loads from the next step on, and gust_force_z_N is the vertical
// force's slope in it within a step: exact for the rigid plate (its pressure loads are linear in
// the factor), an overestimate for the rubber flap (it feathers under more load) and the pitching
// wing (its pitch gives way within the step's substeps). No gust imposed: the same plant.
TEST(Plant, AnImposedGustMovesTheForceByItsSlope) {
  constexpr double kGust = 0.01;
  for (Wing wing : {Wing::Rigid, Wing::Rubber, Wing::Pitching}) {
    PlantConfig c = quiet(wing);
    c.initial_wing_rate_radps = 2.0;
    Plant a(c);
    for (int i = 0; i < 1500; ++i) {  // 1.5 s of a 40 mm, 1 Hz sine: a loaded wing
      const double w = 2.0 * M_PI, t = (i + 1) * rig_spec::kTick_s;
      a.step_prescribed({0.04 * std::sin(w * t), 0.04 * w * std::cos(w * t), -0.04 * w * w * std::sin(w * t)},
                        rig_spec::kTick_s);
    }
    Plant b = a, same = a;
    b.impose_gust(kGust);
    same.impose_gust(0.0);
    const double t = 1501 * rig_spec::kTick_s, w = 2.0 * M_PI;
    const Waveform::State z{0.04 * std::sin(w * t), 0.04 * w * std::cos(w * t), -0.04 * w * w * std::sin(w * t)};
    a.step_prescribed(z, rig_spec::kTick_s);
    b.step_prescribed(z, rig_spec::kTick_s);
    same.step_prescribed(z, rig_spec::kTick_s);
    const double slope = a.gust_force_z_N();
    ASSERT_GT(std::abs(slope), 0.01) << wing_name(wing) << ": the wing is loaded";
    const double moved = b.truth().fluid_force_z_N - a.truth().fluid_force_z_N;
    const double ratio = moved / (kGust * slope);
    std::printf("%s: force moved %.4g N by a %.0f %% gust, slope x gust %.4g N (ratio %.3f)\n", wing_name(wing).data(),
                moved, 100.0 * kGust, kGust * slope, ratio);
    if (wing == Wing::Rigid) {
      EXPECT_NEAR(ratio, 1.0, 1e-9);
    } else {  // the flap feathers under more load, the pitch gives way: a smaller slope, of the same sign
      EXPECT_GT(ratio, 0.0) << wing_name(wing);
      EXPECT_LT(ratio, 1.0) << wing_name(wing);
    }
    EXPECT_EQ(same.truth().fluid_force_z_N, a.truth().fluid_force_z_N) << wing_name(wing);
    EXPECT_EQ(same.truth().wing_rate_radps, a.truth().wing_rate_radps) << wing_name(wing);
  }
}
