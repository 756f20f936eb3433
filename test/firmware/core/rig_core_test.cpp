// RigCore end to end against the scripted MockRig: centering, policy execution and swaps, reward
// bookkeeping, stop, e-stop, and every fault's detection and documented action.
#include <linux/can/error.h>

#include <limits>

#include <gtest/gtest.h>

#include "heave/canopen/emcy.hpp"
#include "heave/canopen/nmt.hpp"
#include "heave/common/reward_integrator.hpp"

#include "rig_harness.hpp"

namespace heave::rig::test {
namespace {

using S = heave::status_t;
using C = heave::command_t;
using T = heave::trial_t;
constexpr std::int32_t kChangedTransient = std::int32_t{T::POLICY_CHANGED} | std::int32_t{T::TRANSIENT};

TEST(RigCore, CenteringFindsTheTrueCentreOnTheStableBranch) {
  Harness h;
  h.rig.phi = 2.5;  // start on the far side of the crank
  h.centre();
  const heave::status_t st = h.status();
  EXPECT_NEAR(st.z_m, h.rig.z(), 3e-6) << "centred z must equal the plant's true z";
  EXPECT_NEAR(h.rig.z(), 0.0, h.cfg.centering.settle_tolerance_m);
  EXPECT_GT(std::cos(h.rig.phi), 0.0) << "the crank must end where positive torque raises z";
  // Tared: holding still, the mean force is the mock's zero (its servo dither averages out).
  h.raws.clear();
  h.ticks(500);
  double mean_N = 0.0;
  for (const auto& r : h.raws) mean_N += r.force_N / double(h.raws.size());
  EXPECT_NEAR(mean_N, 0.0, 2e-3) << "force tared at rest";
  EXPECT_EQ(h.bad_commands, 0);
}

TEST(RigCore, StrokeMismatchFaultsAndDisables) {
  RigConfig cfg = test_config();
  cfg.centering.stroke_m = 0.10;
  Harness h(cfg);
  h.ticks(2);
  ASSERT_TRUE(h.command(C::CENTER).accepted);
  ASSERT_TRUE(h.run_until([&] { return h.state() == S::FAULT; }, 40000));
  EXPECT_EQ(h.status().fault_code, int(FaultCode::StrokeMismatch));
  EXPECT_TRUE(h.core.drive_disabled());
  EXPECT_EQ(h.bad_commands, 0);
}

TEST(RigCore, RunsPoliciesSwappingOnlyAtBoundaries) {
  Harness h;
  h.start_sine(1.0, 0.04);
  h.raws.clear();
  h.ticks(2800);  // two full periods and 80 % of a third
  ASSERT_EQ(h.trials.size(), 2u);
  EXPECT_EQ(h.trials[0].policy_seq, 1);
  EXPECT_EQ(h.trials[0].flags & kChangedTransient, kChangedTransient);
  EXPECT_EQ(h.trials[1].flags & T::POLICY_LATE, std::int32_t{T::POLICY_LATE}) << "no new policy: the old one repeated";
  EXPECT_EQ(h.trials[1].flags & T::POLICY_CHANGED, 0);
  EXPECT_EQ(h.trials[1].num_samples, 1001);
  EXPECT_NEAR(h.trials[1].period_s, 1.0, 1e-12);
  EXPECT_LT(h.trials[1].tracking_rms_m, 0.02 * 0.04) << "steady tracking within 2 % of the amplitude";
  EXPECT_TRUE(h.core.wants_next_policy()) << "near the boundary with nothing pending";
  ASSERT_TRUE(h.policy(heave::Preset::Triangle, 1.0, 0.04).accepted);
  EXPECT_FALSE([&] {
    h.tick();
    return h.core.wants_next_policy();
  }());
  h.ticks(1000);
  ASSERT_EQ(h.trials.size(), 3u);
  EXPECT_EQ(h.trials[2].policy_seq, 1) << "the period under way finished with the old policy";
  h.ticks(1000);
  ASSERT_EQ(h.trials.size(), 4u);
  EXPECT_EQ(h.trials[3].policy_seq, 2);
  EXPECT_EQ(h.trials[3].flags & kChangedTransient, kChangedTransient);
  // The raw log changes policy only on a sample that opens a period.
  for (std::size_t i = 1; i < h.raws.size(); ++i) {
    if (h.raws[i].policy_seq != h.raws[i - 1].policy_seq) {
      EXPECT_EQ(h.raws[i].phase_s, 0.0) << "tick " << h.raws[i].tick;
    }
  }
  for (const auto& t : h.trials) EXPECT_GT(t.reward, 0.0);
  EXPECT_EQ(h.bad_commands, 0);
}

TEST(RigCore, SamePolicyAgainIsChangedButNotTransient) {
  Harness h;
  h.start_sine(1.0, 0.04);
  h.ticks(500);
  ASSERT_TRUE(h.policy(heave::Preset::Sine, 1.0, 0.04).accepted);
  h.ticks(1000);
  ASSERT_EQ(h.trials.size(), 1u);
  h.ticks(1000);
  ASSERT_EQ(h.trials.size(), 2u);
  EXPECT_EQ(h.trials[1].policy_seq, 2);
  EXPECT_EQ(h.trials[1].flags & T::POLICY_CHANGED, std::int32_t{T::POLICY_CHANGED});
  EXPECT_EQ(h.trials[1].flags & T::TRANSIENT, 0) << "identical motion: the wake has nothing to settle";
}

TEST(RigCore, RewardEqualsARecomputationFromTheRawSamples) {
  Harness h;
  h.start_sine(1.0, 0.04);
  h.ticks(3100);
  ASSERT_GE(h.trials.size(), 3u);
  // Each trial integrates from its opening sample (phase 0) through the next opening sample.
  std::size_t checked = 0;
  for (const auto& t : h.trials) {
    std::size_t i = 0;
    int opens = 0;
    for (; i < h.raws.size(); ++i) {
      if (h.raws[i].phase_s == 0.0 && opens++ == t.trial_index) break;
    }
    ASSERT_LT(i, h.raws.size());
    heave::RewardIntegrator ri(h.cfg.reward.mass_kg, h.cfg.reward.min_work_J);
    std::size_t j = i;
    for (; j < h.raws.size(); ++j) {
      ri.add(h.cfg.control.tick_period_s, h.raws[j].xdot_mps, h.raws[j].force_N, h.raws[j].zdot_mps);
      if (j > i && h.raws[j].phase_s <= 0.0) break;
    }
    const heave::RewardResult r = ri.result();
    EXPECT_EQ(r.num_samples, t.num_samples);
    EXPECT_NEAR(r.reward, t.reward, 1e-9 * std::abs(t.reward));
    EXPECT_NEAR(r.work_J, t.work_J, 1e-9 * std::abs(t.work_J));
    EXPECT_NEAR(r.distance_m, t.distance_m, 1e-9 * std::abs(t.distance_m) + 1e-15);
    ++checked;
  }
  EXPECT_EQ(checked, h.trials.size());
}

TEST(RigCore, StopFinishesThePeriodRampsToCentreAndHolds) {
  Harness h;
  h.start_sine(1.0, 0.04);
  h.ticks(1300);
  ASSERT_TRUE(h.command(C::STOP).accepted);
  h.ticks(100);
  EXPECT_EQ(h.state(), std::int8_t{S::RUNNING}) << "the period under way finishes first";
  h.ticks(500);
  EXPECT_FALSE(h.core.wants_next_policy()) << "a pending stop asks for no policy (--wait-policy must not stall)";
  ASSERT_TRUE(h.run_until([&] { return h.state() == S::STOPPING; }, 1000));
  EXPECT_EQ(h.trials.size(), 2u);
  ASSERT_TRUE(h.run_until([&] { return h.state() == S::READY; }, 5000));
  EXPECT_FALSE(h.core.drive_disabled()) << "READY holds the centre";
  h.ticks(200);
  EXPECT_NEAR(h.rig.z(), 0.0, h.cfg.centering.settle_tolerance_m);
  EXPECT_EQ(h.trials.size(), 2u);
  EXPECT_EQ(h.bad_commands, 0);
}

TEST(RigCore, EstopDisablesTheDriveAtOnce) {
  Harness h;
  h.start_sine();
  h.ticks(300);
  ASSERT_TRUE(h.command(C::ESTOP).accepted);
  h.tick();
  EXPECT_EQ(h.state(), std::int8_t{S::ESTOP});
  EXPECT_FALSE(h.rig.enabled) << "the very next DRIVE_COMMAND has enable = 0";
  EXPECT_EQ(h.rig.torque_Nm, 0.0);
  EXPECT_FALSE(h.command(C::START).accepted && h.state() == S::RUNNING);
  ASSERT_TRUE(h.command(C::CLEAR_FAULT).accepted);
  h.tick();
  EXPECT_EQ(h.state(), std::int8_t{S::IDLE});
}

TEST(RigCore, HostWatchdogStopsAtTheBoundaryAndReports) {
  RigConfig cfg = test_config();
  cfg.safety.host_watchdog_s = 1.5;
  Harness h(cfg);
  h.start_sine(1.0, 0.04);
  h.ticks(1400);
  EXPECT_EQ(h.state(), std::int8_t{S::RUNNING});
  ASSERT_TRUE(h.run_until([&] { return h.core.status_snapshot().fault_code == int(FaultCode::HostWatchdog); }, 400));
  EXPECT_EQ(h.state(), std::int8_t{S::RUNNING}) << "controlled stop: the period finishes";
  ASSERT_TRUE(h.run_until([&] { return h.state() == S::STOPPING; }, 1000));
  ASSERT_TRUE(h.run_until([&] { return h.state() == S::READY; }, 5000));
  EXPECT_EQ(h.status().fault_code, int(FaultCode::HostWatchdog)) << "reported until START or CLEAR_FAULT";
  EXPECT_FALSE(h.core.drive_disabled());
}

TEST(RigCore, HeartbeatCommandsFeedTheWatchdog) {
  RigConfig cfg = test_config();
  cfg.safety.host_watchdog_s = 0.5;
  Harness h(cfg);
  h.start_sine(1.0, 0.04);
  for (int i = 0; i < 30; ++i) {
    h.ticks(200);
    h.command(C::HEARTBEAT);
  }
  EXPECT_EQ(h.state(), std::int8_t{S::RUNNING});
  EXPECT_EQ(h.status().fault_code, 0);
}

// One test per fault injected through the mock: detection and the documented action.
struct FaultCase {
  const char* name;
  FaultCode code;
  std::function<void(Harness&)> inject;
  std::function<void(RigConfig&)> configure = [](RigConfig&) {};
  double period_s = 1.0;
  double amplitude_m = 0.03;
};

class RigCoreFault : public ::testing::TestWithParam<FaultCase> {};

TEST_P(RigCoreFault, IsDetectedAndDisablesTheDrive) {
  const FaultCase& fc = GetParam();
  RigConfig cfg = test_config();
  fc.configure(cfg);
  Harness h(cfg);
  h.start_sine(fc.period_s, fc.amplitude_m);
  h.ticks(100);  // the limit cases (travel, speed, saturation) trip on their own soon after
  fc.inject(h);
  ASSERT_TRUE(h.run_until([&] { return h.state() == S::FAULT; }, 2000)) << fc.name;
  h.tick();
  EXPECT_FALSE(h.rig.enabled);
  EXPECT_TRUE(h.core.drive_disabled());
  const heave::status_t st = h.status();
  EXPECT_EQ(st.fault_code, int(fc.code)) << st.fault_message;
  EXPECT_NE(st.fault_message.find(std::string(fault_info(fc.code).name)), std::string::npos);
  EXPECT_EQ(h.bad_commands, 0);
}

can_frame error_frame(canid_t cls, std::uint8_t ctrl = 0) {
  can_frame f{};
  f.can_id = CAN_ERR_FLAG | cls;
  f.can_dlc = CAN_ERR_DLC;
  f.data[1] = ctrl;
  return f;
}

INSTANTIATE_TEST_SUITE_P(
    Faults, RigCoreFault,
    ::testing::Values(
        FaultCase{"SensorTimeout", FaultCode::SensorTimeout, [](Harness& h) { h.rig.silent[2] = 25; }},
        FaultCase{"LinearJump", FaultCode::LinearEncoderJump, [](Harness& h) { h.rig.linear_jump_counts = 20000; }},
        FaultCase{"Signal", FaultCode::EncoderSignal, [](Harness& h) { h.rig.linear_signal_error = true; }},
        FaultCase{"OverRange", FaultCode::LoadCellOverRange, [](Harness& h) { h.rig.loadcell_over_range = true; }},
        FaultCase{"DriveFault", FaultCode::DriveFault, [](Harness& h) { h.rig.drive_fault = true; }},
        FaultCase{"Emcy", FaultCode::DriveEmergency,
                  [](Harness& h) {
                    heave::canopen::Emcy e;
                    e.node = 4;
                    e.error_code = 0x4210;  // temperature, device
                    h.core.on_frame(heave::canopen::make_emcy(e), h.t_us);
                  }},
        FaultCase{"BusOff", FaultCode::CanBusOff,
                  [](Harness& h) { h.core.on_frame(error_frame(CAN_ERR_BUSOFF), h.t_us); }},
        FaultCase{"DeviceStopped", FaultCode::DeviceNotOperational,
                  [](Harness& h) {
                    h.core.on_frame(heave::canopen::make_heartbeat(3, heave::canopen::NmtState::Stopped), h.t_us);
                  }},
        FaultCase{"HeartbeatLost", FaultCode::HeartbeatLost,
                  [](Harness& h) {
                    h.rig.silent[1] = 100000;
                    h.rig.heartbeats = false;
                  },
                  [](RigConfig& c) { c.safety.lost_samples_limit = 1000; }},
        FaultCase{"Travel", FaultCode::TravelLimit, [](Harness&) {},
                  [](RigConfig& c) { c.safety.travel_limit_m = 0.025; }},
        FaultCase{"Speed", FaultCode::SpeedLimit, [](Harness&) {}, [](RigConfig& c) { c.safety.speed_limit_mps = 0.2; },
                  1.0, 0.045},
        FaultCase{"Saturation", FaultCode::SaturationTooLong, [](Harness&) {},
                  [](RigConfig& c) {
                    c.control.torque_limit_Nm = 0.1;
                    c.centering.torque_Nm = 0.05;
                    c.safety.saturation_max_s = 0.1;
                  },
                  0.5, 0.045}),
    [](const ::testing::TestParamInfo<FaultCase>& i) { return std::string(i.param.name); });

TEST(RigCore, NonFiniteControlNeverReachesTheDrive) {
  RigConfig cfg = test_config();
  cfg.control.kp_Nm_per_m = std::numeric_limits<double>::infinity();  // the servo's first tick yields inf/NaN
  Harness h(cfg);
  h.ticks(2);
  h.command(C::CENTER);
  ASSERT_TRUE(h.run_until([&] { return h.state() == S::FAULT; }, 40000));
  h.tick();
  EXPECT_EQ(h.status().fault_code, int(FaultCode::NonFinite));
  EXPECT_FALSE(h.rig.enabled);
  EXPECT_EQ(h.rig.torque_Nm, 0.0);
  EXPECT_EQ(h.bad_commands, 0) << "every command on the way was finite and within the limit";
}

TEST(RigCore, ErrorPassiveIsAControlledStop) {
  Harness h;
  h.start_sine(1.0, 0.03);
  h.ticks(300);
  h.core.on_frame(error_frame(CAN_ERR_CRTL, CAN_ERR_CRTL_RX_PASSIVE), h.t_us);
  h.ticks(100);
  EXPECT_EQ(h.state(), std::int8_t{S::RUNNING});
  EXPECT_EQ(h.status().fault_code, int(FaultCode::CanErrorPassive));
  ASSERT_TRUE(h.run_until([&] { return h.state() == S::READY; }, 6000));
  EXPECT_EQ(h.trials.size(), 1u);
}

TEST(RigCore, ShortSampleLossIsFlaggedNotFaulted) {
  Harness h;
  h.start_sine(1.0, 0.03);
  h.ticks(300);
  h.rig.silent[2] = 5;
  h.ticks(900);
  EXPECT_EQ(h.state(), std::int8_t{S::RUNNING});
  ASSERT_EQ(h.trials.size(), 1u);
  EXPECT_EQ(h.trials[0].flags & T::LOST_SAMPLES, std::int32_t{T::LOST_SAMPLES});
  EXPECT_EQ(h.status().lost_samples, 5);
}

TEST(RigCore, ClearFaultNeedsTheCauseGone) {
  Harness h;
  h.start_sine(1.0, 0.03);
  h.ticks(100);
  h.rig.loadcell_over_range = true;
  ASSERT_TRUE(h.run_until([&] { return h.state() == S::FAULT; }, 10));
  h.command(C::CLEAR_FAULT);
  h.ticks(2);
  EXPECT_EQ(h.state(), std::int8_t{S::FAULT});
  EXPECT_NE(h.status().rejection.find("still present"), std::string::npos);
  h.rig.loadcell_over_range = false;
  h.ticks(2);  // the PDO answering the SYNC already sent still carried the flag
  h.command(C::CLEAR_FAULT);
  h.ticks(2);
  EXPECT_EQ(h.state(), std::int8_t{S::IDLE});
  EXPECT_EQ(h.status().fault_code, 0);
  h.centre();  // and the rig can run again
}

TEST(RigCore, RejectedPoliciesAreReportedAndTheCurrentOneKeepsRunning) {
  Harness h;
  h.start_sine(1.0, 0.03);
  h.ticks(200);
  const PolicyDecision big = h.policy(heave::Preset::Sine, 1.0, 0.5);
  EXPECT_FALSE(big.accepted);
  ASSERT_FALSE(big.reasons.empty());
  EXPECT_NE(big.summary().find("amplitude"), std::string::npos) << big.summary();
  const PolicyDecision zero = h.policy(heave::Waveform::Params{0, 0, 0, 0, 0}, 1.0, 0.03);
  EXPECT_FALSE(zero.accepted);
  const PolicyDecision odd = h.policy(heave::Preset::Sine, 1.0005, 0.03);
  EXPECT_FALSE(odd.accepted) << "period not a whole number of ticks";
  const PolicyDecision stale = h.policy(heave::Preset::Sine, 1.0, 0.03, 1);
  EXPECT_FALSE(stale.accepted);
  EXPECT_NE(stale.summary().find("stale"), std::string::npos);
  const heave::status_t st = h.status();
  EXPECT_EQ(st.rejected_seq, 1);
  EXPECT_NE(st.rejection.find("stale"), std::string::npos);
  const PolicyDecision gap = h.policy(heave::Preset::Sine, 1.0, 0.03, 9);
  EXPECT_TRUE(gap.accepted);
  EXPECT_EQ(gap.missing, 7) << "seq 2..8 never arrived accepted (2, 3, 4 were rejected)";
  h.ticks(2000);
  EXPECT_EQ(h.state(), std::int8_t{S::RUNNING});
  ASSERT_GE(h.trials.size(), 2u);
  EXPECT_EQ(h.trials[0].policy_seq, 1);
  EXPECT_EQ(h.trials[1].policy_seq, 9);
  heave::policy_t other{};
  other.run_id = 99;
  other.seq = 10;
  other.period_s = 1.0;
  other.amplitude_m = 0.03;
  other.num_params = 5;
  other.params = {1, 1, 1, 1, 1};
  EXPECT_FALSE(h.core.submit_policy(other).accepted) << "wrong run";
}

TEST(RigCore, CommandsOutOfStateAreRefusedAndReported) {
  Harness h;
  EXPECT_TRUE(h.command(C::START).accepted);  // queued
  h.ticks(2);
  EXPECT_EQ(h.state(), std::int8_t{S::IDLE});
  EXPECT_NE(h.status().rejection.find("START needs READY"), std::string::npos);
  heave::command_t dup{};
  dup.run_id = h.run_id;
  dup.seq = 1;
  dup.command = C::CENTER;
  EXPECT_FALSE(h.core.submit_command(dup).accepted) << "duplicate seq";
  dup.seq = 100;
  dup.command = 42;
  EXPECT_FALSE(h.core.submit_command(dup).accepted);
  EXPECT_NE(h.core.submit_command(dup).reason.find("unknown command"), std::string::npos);
}

TEST(RigCore, ShutdownStopsSafelyThenDisables) {
  Harness h;
  h.start_sine(1.0, 0.03);
  h.ticks(500);
  h.core.request_shutdown();
  EXPECT_FALSE(h.core.safe_to_exit());
  ASSERT_TRUE(h.run_until([&] { return h.core.safe_to_exit(); }, 8000));
  EXPECT_EQ(h.state(), std::int8_t{S::IDLE});
  EXPECT_EQ(h.trials.size(), 1u) << "the period under way was finished";
  h.tick();
  EXPECT_FALSE(h.rig.enabled);
}

TEST(RigCore, SilenceBeforeFirstContactIsNotAFaultButBlocksCentering) {
  Harness h;
  for (int& n : h.rig.silent) n = 100000;
  h.rig.heartbeats = false;
  h.ticks(1500);
  EXPECT_EQ(h.state(), std::int8_t{S::IDLE});
  h.command(C::CENTER);
  h.ticks(int(h.cfg.safety.heartbeat_timeout_s * 1000) + 2);
  EXPECT_EQ(h.state(), std::int8_t{S::IDLE}) << "refused after waiting heartbeat_timeout_s for the devices";
  const heave::status_t st = h.status();
  EXPECT_EQ(st.fault_code, 0);
  EXPECT_NE(st.rejection.find("not every device has answered"), std::string::npos) << st.rejection;
  h.rig.heartbeats = true;
  for (int& n : h.rig.silent) n = 0;
  h.centre();
}

TEST(RigCore, CenterSentBeforeFirstContactWaitsForIt) {
  Harness h;
  ASSERT_TRUE(h.command(C::CENTER).accepted);  // before any tick: no device has answered yet
  ASSERT_TRUE(h.run_until([&] { return h.state() == S::CENTERING; }, 500)) << "the boot, then centering";
  ASSERT_TRUE(h.run_until([&] { return h.state() == S::READY; }, 40000));
}

TEST(RigCore, BootsFirstThenAnswersLockstep) {
  Harness h;
  h.core.tick(h.t_us, h.out);
  ASSERT_EQ(h.out.count, 1u);
  EXPECT_EQ(h.out.frames[0].can_id, 0x000u) << "the first frame is NMT";
  EXPECT_EQ(h.out.frames[0].data[0], 0x82) << "reset communication";
  EXPECT_EQ(h.out.frames[0].data[1], 0) << "to all nodes";
  EXPECT_FALSE(h.core.all_answered()) << "the boot-ups answer the reset";
  h.rig.handle(h.core, h.out, h.t_us);
  EXPECT_TRUE(h.core.all_answered());
  h.boot();
  EXPECT_EQ(h.rig.linear.state(), heave::canopen::NmtState::Operational);
  EXPECT_EQ(h.rig.drive.state(), heave::canopen::NmtState::Operational);
  EXPECT_EQ(h.rig.mode, 10) << "cyclic synchronous torque";
  EXPECT_EQ(h.rig.drive.heartbeat_ms(), 100);
  h.core.tick(h.t_us, h.out);
  EXPECT_FALSE(h.core.all_answered());
  h.rig.handle(h.core, h.out, h.t_us);
  EXPECT_TRUE(h.core.all_answered());
  EXPECT_FALSE(h.rig.enabled) << "no power before CENTER";
}

}  // namespace
}  // namespace heave::rig::test
