// SimRig, the one-process rig (docs/design.md §2.3): its configuration, clock, message numbering,
// admission, lost devices and raw-sample recording. The long runs (tracking, rewards, injected
// faults mid-run) are in test/integration/rig_plant_test.cpp.
#include "heave/simrig/sim_rig.hpp"

#include <cstdint>
#include <string>

#include <gtest/gtest.h>

#include "heave/common/messages.hpp"
#include "heave/common/rig_spec.hpp"
#include "heave/rig/faults.hpp"

namespace heave::simrig {
namespace {

using S = heave::status_t;
using C = heave::command_t;
namespace spec = heave::rig_spec;

SimRigOptions quiet_options() {
  SimRigOptions o;
  o.rig = simulated_rig_config();
  o.plant.noise_level = 0.0;
  return o;
}

Waveform sine(double amplitude_m = spec::kNominalAmplitude_m) {
  return Waveform::from_preset(Preset::Sine, spec::kNominalPeriod_s, amplitude_m);
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

TEST(SimRig, SimulatedConfigCarriesTheRigSpecCalibration) {
  const rig::RigConfig cfg = simulated_rig_config();
  EXPECT_EQ(cfg.calibration.linear_m_per_count, spec::kLinearEncoderCountM);
  EXPECT_EQ(cfg.calibration.rotary_counts_per_rev, spec::kRotaryCountsPerRev);
  EXPECT_DOUBLE_EQ(cfg.calibration.loadcell_N_per_count * spec::kLoadCellCountsPerN, 1.0);
  EXPECT_EQ(cfg.calibration.loadcell_tare_counts, double(spec::kLoadCellOffsetCounts));
  EXPECT_EQ(cfg.calibration.effective_radius_m, spec::kReferenceRadius_m);
  EXPECT_EQ(cfg.reward.mass_kg, spec::kRewardMass_kg);
  EXPECT_EQ(cfg.centering.stroke_m, spec::kStroke_m);
  EXPECT_FALSE(cfg.link.raw_samples) << "nobody logs HEAVE_RAW in one process";
  EXPECT_NO_THROW(rig::validate_config(cfg));
  // The plant SimRig builds by default reads out with the same calibration.
  const sim::PlantConfig plant = SimRigOptions{}.plant;
  EXPECT_EQ(plant.load_cell_counts_per_N, spec::kLoadCellCountsPerN);
  EXPECT_EQ(plant.load_cell_offset_counts, spec::kLoadCellOffsetCounts);
  EXPECT_EQ(plant.yoke_radius_m * 2.0, cfg.centering.stroke_m);
}

TEST(SimRig, AFreshRigIsIdleAtTimeZeroOnItsOwnBus) {
  SimRig a(quiet_options()), b(quiet_options());
  EXPECT_EQ(a.state(), std::int8_t{S::IDLE});
  EXPECT_EQ(a.sim_time_s(), 0.0);
  EXPECT_EQ(a.core().ticks(), 0);
  EXPECT_TRUE(a.trials().empty());
  EXPECT_TRUE(a.raw().empty());
  EXPECT_EQ(a.bus_uri().rfind("inproc:simrig-", 0), 0u) << a.bus_uri();
  EXPECT_NE(a.bus_uri(), b.bus_uri()) << "two rigs in one process must not hear each other";
}

TEST(SimRig, EachStepIsOneTickOfSimulatedTime) {
  SimRig rig(quiet_options());
  int boot_cycles = 0;
  for (int k = 1; k <= 200; ++k) {
    rig.step();
    ASSERT_EQ(rig.loop().sim_time_us(), std::int64_t{k} * 1000) << k;
    ASSERT_DOUBLE_EQ(rig.sim_time_s(), k * spec::kTick_s) << k;
    ASSERT_EQ(rig.core().ticks(), k);
    // The devices stepped the plant once per SYNC; the boot's cycles send none (docs/can.md).
    if (rig.devices().stats().syncs == 0) boot_cycles = k;
    ASSERT_NEAR(rig.plant().truth().t_s, (k - boot_cycles) * spec::kTick_s, 1e-9) << k;
  }
  EXPECT_GT(boot_cycles, 10) << "NMT reset, the SDO configuration of four nodes, NMT start";
  EXPECT_LT(boot_cycles, 100);
  EXPECT_EQ(rig.state(), std::int8_t{S::IDLE}) << "ticking alone moves nothing";
}

TEST(SimRig, CommandsAreNumberedOneTwoThree) {
  SimRig rig(quiet_options());
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(rig.command(C::HEARTBEAT).accepted) << i;
  // The core's replay check reveals the last seq used: 3 is taken, 4 is free.
  const rig::CommandDecision dup = rig.core().submit_command(make_command(1, 3, C::HEARTBEAT));
  EXPECT_FALSE(dup.accepted);
  EXPECT_TRUE(contains(dup.reason, "last 3")) << dup.reason;
  EXPECT_TRUE(rig.core().submit_command(make_command(1, 4, C::HEARTBEAT)).accepted);
  // SimRig's own counter does not know about that one: its next command is seq 4, now stale.
  const rig::CommandDecision next = rig.command(C::HEARTBEAT);
  EXPECT_FALSE(next.accepted);
  EXPECT_TRUE(contains(next.reason, "command seq 4")) << next.reason;
}

TEST(SimRig, CenterReachesReadyWithinTheCenteringTimeout) {
  const SimRigOptions o = quiet_options();
  SimRig rig(o);
  ASSERT_TRUE(rig.center()) << rig.core().status_snapshot().fault_message;
  EXPECT_EQ(rig.state(), std::int8_t{S::READY});
  EXPECT_GT(rig.sim_time_s(), 0.0);
  EXPECT_LT(rig.sim_time_s(), o.rig.centering.timeout_s);
  EXPECT_TRUE(rig.devices().drive_enabled()) << "READY holds the centre under power";
  EXPECT_EQ(rig.core().status_snapshot().fault_code, 0);
}

TEST(SimRig, ValidSineIsAcceptedAndOneBeyondTheRigsLimitsIsRejectedWithReasons) {
  SimRig rig(quiet_options());
  const rig::PolicyDecision ok = rig.policy(1, sine());
  EXPECT_TRUE(ok.accepted) << ok.summary();
  EXPECT_EQ(ok.seq, 1);
  EXPECT_TRUE(ok.reasons.empty()) << ok.summary();

  const double too_far = rig.core().config().limits.max_amplitude_m + 0.02;
  const rig::PolicyDecision bad = rig.policy(2, sine(too_far));
  EXPECT_FALSE(bad.accepted);
  EXPECT_EQ(bad.seq, 2);
  ASSERT_FALSE(bad.reasons.empty());
  bool names_amplitude = false;
  for (const std::string& r : bad.reasons) names_amplitude |= contains(r, "amplitude");
  EXPECT_TRUE(names_amplitude) << bad.summary();
  const S st = rig.core().status_snapshot();
  EXPECT_EQ(st.rejected_seq, 2);
  EXPECT_TRUE(contains(st.rejection, "policy seq 2")) << st.rejection;

  // A period that is not a whole number of ticks cannot be phased by the 1 kHz loop.
  const rig::PolicyDecision odd = rig.policy(3, Waveform::from_preset(Preset::Sine, 1.0005, 0.03));
  EXPECT_FALSE(odd.accepted);
  EXPECT_TRUE(contains(odd.summary(), "whole number of control ticks")) << odd.summary();
}

TEST(SimRig, KilledDevicesAreASensorTimeoutWithinTheLostSamplesLimit) {
  const SimRigOptions o = quiet_options();
  SimRig rig(o);
  ASSERT_TRUE(rig.run_until([&] { return rig.core().booted(); }, 1000));
  rig.run_ticks(20);  // first contact: from now on silence counts (rig_core.hpp)
  ASSERT_EQ(rig.state(), std::int8_t{S::IDLE});
  ASSERT_EQ(rig.core().status_snapshot().lost_samples, 0);
  rig.kill_devices();
  const std::int64_t limit = o.rig.safety.lost_samples_limit;
  const bool faulted = rig.run_until([&] { return rig.state() == std::int8_t{S::FAULT}; }, limit + 1);
  ASSERT_TRUE(faulted) << "state " << int(rig.state());
  EXPECT_TRUE(rig.core().drive_disabled());
  rig.run_ticks(60);  // past the next status publication
  const S st = rig.core().status_snapshot();
  EXPECT_EQ(st.fault_code, static_cast<std::int32_t>(rig::FaultCode::SensorTimeout)) << st.fault_message;
  EXPECT_GE(st.lost_samples, limit);
}

TEST(SimRig, RawSamplesAreKeptOnlyWhenAsked) {
  SimRigOptions o = quiet_options();
  o.rig.link.raw_samples = true;
  o.record_raw = true;
  SimRig keep(o);
  // step_rt() leaves the samples in the core's queue; drain() moves them.
  for (int k = 0; k < 5; ++k) keep.step_rt();
  EXPECT_EQ(keep.core().raw_waiting(), 5u);
  EXPECT_TRUE(keep.raw().empty());
  keep.drain();
  EXPECT_EQ(keep.core().raw_waiting(), 0u);
  keep.run_ticks(25);
  ASSERT_EQ(keep.raw().size(), 30u);
  for (std::size_t i = 1; i < keep.raw().size(); ++i) EXPECT_EQ(keep.raw()[i].tick, keep.raw()[i - 1].tick + 1) << i;
  EXPECT_EQ(keep.raw().back().phase_s, -1.0) << "no period runs in IDLE";

  // Produced but not recorded: the queue is still drained, so it cannot fill.
  o.record_raw = false;
  SimRig drop(o);
  drop.run_ticks(30);
  EXPECT_TRUE(drop.raw().empty());
  EXPECT_EQ(drop.core().raw_waiting(), 0u);

  // Recording asked for, but the rig produces none.
  o.record_raw = true;
  o.rig.link.raw_samples = false;
  SimRig none(o);
  none.run_ticks(30);
  EXPECT_TRUE(none.raw().empty());
}

}  // namespace
}  // namespace heave::simrig
