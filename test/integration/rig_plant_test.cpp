// Firmware core + plant in one process over inproc:, lockstep (docs/design.md §2.4):
// centering finds the plant's true centre, the sine preset is tracked within 2 % of its amplitude,
// every reward equals a recomputation from the logged 1 kHz samples, and the faults injected
// through heave-sim's FaultSpec lead to their documented action in their documented time.
#include <linux/can/error.h>

#include <cmath>
#include <cstdlib>
#include <map>

#include <gtest/gtest.h>

#include "heave/canopen/nmt.hpp"
#include "heave/rig/faults.hpp"
#include "heave/rig/io/wakeup.hpp"
#include "heave/simrig/sim_rig.hpp"

namespace heave::simrig {
namespace {

using heave::rig::FaultAction;
using heave::rig::FaultCode;
using S = heave::status_t;

heave::rig::RigConfig example_config() { return heave::rig::load_config(HEAVE_RIG_CONFIG_FILE); }

SimRigOptions options(double noise = 1.0) {
  SimRigOptions o;
  o.rig = example_config();
  o.plant.noise_level = noise;
  return o;
}

heave::Waveform sine() {
  return heave::Waveform::from_preset(heave::Preset::Sine, heave::rig_spec::kNominalPeriod_s,
                                      heave::rig_spec::kNominalAmplitude_m);
}

// Centre, load the sine, start, and run `periods` whole periods.
void run_sine(SimRig& rig, int periods) {
  ASSERT_TRUE(rig.center()) << rig.core().status_snapshot().fault_message;
  ASSERT_TRUE(rig.policy(1, sine()).accepted);
  ASSERT_TRUE(rig.command(heave::command_t::START).accepted);
  const std::size_t want = static_cast<std::size_t>(periods);
  ASSERT_TRUE(rig.run_until([&] { return rig.trials().size() >= want; }, (periods + 2) * 1000))
      << "state " << int(rig.state()) << ": " << rig.core().status_snapshot().fault_message;
}

TEST(RigPlant, CenteringSucceedsAndFindsThePlantsTrueCentre) {
  SimRig rig(options());
  ASSERT_TRUE(rig.center()) << rig.core().status_snapshot().fault_message;
  rig.run_ticks(60);  // past the next status publication
  const S st = rig.core().status_snapshot();
  const double truth_z = rig.plant().truth().z_m;
  // The rig's centred z agrees with the plant's true z (whose zero is the yoke's centre) to a few
  // encoder counts: the span's extremes are found where z-dot = 0, so sampling adds ~nothing.
  EXPECT_NEAR(st.z_m, truth_z, 5e-6);
  RecordProperty("centre_error_m", std::to_string(st.z_m - truth_z));
  EXPECT_LT(std::abs(truth_z), example_config().centering.settle_tolerance_m) << "yoke left at its centre";
  EXPECT_EQ(st.fault_code, 0) << st.fault_message;
}

// The loop wakes the LCM thread on exactly the ticks that finish a trial (SimRig drains the raw
// queue every tick, so its quarter mark never signals here): checked on every tick.
TEST(RigPlant, TheLinkIsWokenOnEveryTickThatFinishesATrialAndOnNoOther) {
  SimRig rig(options());
  heave::rig::io::Wakeup wakeup;
  rig.loop().set_link_wakeup(&wakeup);
  ASSERT_TRUE(rig.center()) << rig.core().status_snapshot().fault_message;
  ASSERT_TRUE(rig.policy(1, sine()).accepted);
  ASSERT_TRUE(rig.command(heave::command_t::START).accepted);
  wakeup.drain();
  int woken = 0, mismatches = 0;
  for (int i = 0; i < 4500 && mismatches < 5; ++i) {
    rig.step_rt();
    const bool finished = rig.core().trials_waiting() > 0;
    const bool signalled = wakeup.drain();
    woken += signalled;
    if (finished != signalled) {
      ++mismatches;
      ADD_FAILURE() << "tick " << rig.core().ticks() << ": trial finished " << finished << ", signalled " << signalled;
    }
    rig.drain();
  }
  EXPECT_GE(rig.trials().size(), 3u);
  EXPECT_EQ(static_cast<std::size_t>(woken), rig.trials().size());
}

TEST(RigPlant, SineTrackingErrorIsWithinTwoPercentOfTheAmplitude) {
  SimRig rig(options());
  run_sine(rig, 6);
  const double amplitude = heave::rig_spec::kNominalAmplitude_m;
  // Steady state: skip the first two periods (start transient).
  for (std::size_t i = 2; i < rig.trials().size(); ++i) {
    const auto& t = rig.trials()[i];
    EXPECT_LE(t.tracking_rms_m, 0.02 * amplitude) << "trial " << t.trial_index;
    RecordProperty("tracking_rms_m_trial_" + std::to_string(i), std::to_string(t.tracking_rms_m));
    EXPECT_EQ(t.flags & std::int32_t{heave::trial_t::LOST_SAMPLES}, 0);
  }
}

// Independent recomputation of eq. 3.3 from logged samples: trapezoid for the distance, and for
// the work |P| integrated exactly for a linear P between samples (two triangles at a sign change).
struct Recomputed {
  double distance_m = 0, work_J = 0;
  int n = 0;
};
Recomputed recompute(const std::vector<heave::raw_sample_t>& samples, double dt) {
  Recomputed r;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    ++r.n;
    if (i == 0) continue;
    const auto &a = samples[i - 1], &b = samples[i];
    r.distance_m += 0.5 * (a.xdot_mps + b.xdot_mps) * dt;
    const double p0 = a.force_N * a.zdot_mps, p1 = b.force_N * b.zdot_mps;
    if ((p0 >= 0) == (p1 >= 0))
      r.work_J += 0.5 * std::abs(p0 + p1) * dt;
    else
      r.work_J += 0.5 * (p0 * p0 + p1 * p1) / (std::abs(p0) + std::abs(p1)) * dt;
  }
  return r;
}

TEST(RigPlant, EveryRewardEqualsARecomputationFromTheLoggedSamples) {
  SimRigOptions o = options();
  o.record_raw = true;
  SimRig rig(o);
  run_sine(rig, 5);
  const auto cfg = example_config();
  const double dt = cfg.control.tick_period_s;
  // Periods in the log: a sample with phase 0 opens a period; the boundary sample closes the
  // previous one and opens the next (rig_core.hpp: a trial integrates [start, next start]).
  std::vector<std::size_t> starts;
  for (std::size_t i = 0; i < rig.raw().size(); ++i)
    if (rig.raw()[i].state == std::int8_t{S::RUNNING} && rig.raw()[i].phase_s == 0.0) starts.push_back(i);
  ASSERT_GE(starts.size(), rig.trials().size());
  std::size_t compared = 0;
  for (std::size_t k = 0; k + 1 < starts.size() && k < rig.trials().size(); ++k, ++compared) {
    const auto& t = rig.trials()[k];
    const std::vector<heave::raw_sample_t> period(rig.raw().begin() + static_cast<std::ptrdiff_t>(starts[k]),
                                                  rig.raw().begin() + static_cast<std::ptrdiff_t>(starts[k + 1]) + 1);
    const Recomputed r = recompute(period, dt);
    const double reward = cfg.reward.mass_kg * 9.80665 * r.distance_m / r.work_J;
    EXPECT_EQ(t.num_samples, r.n) << "trial " << k;
    EXPECT_NEAR(t.distance_m, r.distance_m, 1e-9 * std::abs(r.distance_m) + 1e-15) << "trial " << k;
    EXPECT_NEAR(t.work_J, r.work_J, 1e-9 * r.work_J) << "trial " << k;
    EXPECT_NEAR(t.reward, reward, 1e-9 * std::abs(reward) + 1e-15) << "trial " << k;
    EXPECT_EQ(t.policy_seq, rig.raw()[starts[k]].policy_seq);
  }
  EXPECT_GE(compared, 4u);
}

// --- faults injected through heave-sim's FaultSpec ------------------------------------------------

struct FaultCase {
  const char* spec;    // heave-sim --fault text
  FaultCode expected;  // the fault the rig must raise
  FaultCode also_ok;   // an equivalent fault raised by the same event in the same tick
  double inject_at_s;  // simulated time the fault starts, relative to START
  double within_s;     // documented detection time
};

// Runs centre + sine, injects `spec` (times relative to START) and checks code, action and time.
void check_fault(const FaultCase& c) {
  SCOPED_TRACE(c.spec);
  // FaultSpec times are simulated seconds since the first SYNC: centre first on a clean rig to
  // learn when START happens, then replay the same deterministic run with the fault shifted.
  double start_s = 0;
  {
    SimRig probe(options());
    ASSERT_TRUE(probe.center());
    start_s = probe.devices().sim_time_s();
  }
  SimRigOptions o = options();
  std::string spec = c.spec;
  const auto colon = spec.find("@");
  if (colon != std::string::npos) spec.replace(colon, 1, std::to_string(start_s + c.inject_at_s));
  o.faults = heave::sim::FaultSpec::parse(spec);
  SimRig rig(o);
  ASSERT_TRUE(rig.center());
  ASSERT_TRUE(rig.policy(1, sine()).accepted);
  ASSERT_TRUE(rig.command(heave::command_t::START).accepted);
  const double t_fault = start_s + c.inject_at_s;
  const FaultAction action = heave::rig::fault_info(c.expected).action;
  const auto acted = [&] {
    return action == FaultAction::DisableNow ? rig.state() == std::int8_t{S::FAULT} && rig.core().drive_disabled()
                                             : rig.state() == std::int8_t{S::READY};
  };
  ASSERT_TRUE(rig.run_until(acted, 20000)) << "state " << int(rig.state());
  const double acted_at = rig.devices().sim_time_s();
  EXPECT_LE(acted_at - t_fault, c.within_s) << "documented action late";
  EXPECT_GE(acted_at, t_fault - 1e-9) << "acted before the fault existed";
  rig.run_ticks(60);
  const S st = rig.core().status_snapshot();
  EXPECT_TRUE(st.fault_code == static_cast<std::int32_t>(c.expected) ||
              st.fault_code == static_cast<std::int32_t>(c.also_ok))
      << st.fault_code << ": " << st.fault_message;
  if (action == FaultAction::DisableNow) {
    EXPECT_FALSE(rig.devices().drive_enabled()) << "the drive itself saw enable = 0";
  }
}

TEST(RigPlantFaults, ADeviceSilentFromTheStartMeansCenterIsRefusedAndNothingMoves) {
  // rig_core.hpp's first-contact rule: before every device answered once, a CENTER waits up to
  // safety.heartbeat_timeout_s for contact, then is refused with the reason in status.
  SimRigOptions o = options();
  o.faults = heave::sim::FaultSpec::parse("silence=linear");
  SimRig rig(o);
  rig.command(heave::command_t::CENTER);
  const auto waited_ticks = static_cast<std::int64_t>(o.rig.safety.heartbeat_timeout_s / o.rig.control.tick_period_s);
  for (std::int64_t i = 0; i < waited_ticks + 100; ++i) {
    rig.step();
    ASSERT_FALSE(rig.devices().drive_enabled()) << "tick " << i;
  }
  EXPECT_NE(rig.state(), std::int8_t{S::CENTERING});
  const S st = rig.core().status_snapshot();
  EXPECT_FALSE(st.rejection.empty()) << "the refusal says why";
  EXPECT_NEAR(rig.plant().truth().crank_rate_radps, 0.0, 1e-9);
}

TEST(RigPlantFaults, DevicesVanishingMidRunIsASensorTimeoutThatDisablesTheDrive) {
  // lost_samples_limit SYNCs in a row at 1 ms: SENSOR_TIMEOUT within limit + 1 ticks, DisableNow.
  SimRig rig(options());
  ASSERT_TRUE(rig.center());
  ASSERT_TRUE(rig.policy(1, sine()).accepted);
  ASSERT_TRUE(rig.command(heave::command_t::START).accepted);
  rig.run_ticks(1500);
  ASSERT_EQ(rig.state(), std::int8_t{S::RUNNING});
  rig.kill_devices();
  const auto limit = example_config().safety.lost_samples_limit;
  std::int64_t ticks = 0;
  while (rig.state() != std::int8_t{S::FAULT} && ticks < 1000) {
    rig.step();
    ++ticks;
  }
  EXPECT_LE(ticks, limit + 1);
  EXPECT_EQ(heave::rig::fault_info(FaultCode::SensorTimeout).action, FaultAction::DisableNow);
  EXPECT_TRUE(rig.core().drive_disabled());
  rig.run_ticks(60);
  EXPECT_EQ(rig.core().status_snapshot().fault_code, static_cast<std::int32_t>(FaultCode::SensorTimeout));
}

TEST(RigPlantFaults, EncoderJumpDisablesTheDriveAtOnce) {
  check_fault({"encoder-jump=@:20000", FaultCode::LinearEncoderJump, FaultCode::LinearEncoderJump, 1.3, 0.003});
}

TEST(RigPlantFaults, LoadCellOverRangeDisablesTheDriveAtOnce) {
  // The load cell flags over-range in its PDO and sends an EMCY in the same answer: either code is right.
  check_fault({"overrange=@", FaultCode::LoadCellOverRange, FaultCode::DriveEmergency, 1.3, 0.003});
}

TEST(RigPlantFaults, DriveFaultDisablesTheDriveAtOnce) {
  // The drive sends EMCY and sets its status fault bit in the same answer: either code is right.
  check_fault({"drive-fault=@", FaultCode::DriveEmergency, FaultCode::DriveFault, 1.3, 0.003});
}

// The CANopen faults of docs/faults.md, injected by heave-sim's hooks.
TEST(RigPlantFaults, TheDriveLeavingOperationEnabledDisablesAtOnce) {
  check_fault({"drive-disable=@", FaultCode::DriveLeftOperation, FaultCode::DriveLeftOperation, 1.3, 0.003});
}

TEST(RigPlantFaults, ANodeMissingHeartbeatsIsHeartbeatLost) {
  // The rotary encoder's PDOs go on; its heartbeat producer stops: lost after heartbeat_timeout_s.
  check_fault({"heartbeat-stop=rotary:@", FaultCode::HeartbeatLost, FaultCode::HeartbeatLost, 1.3, 0.5 + 0.1 + 0.003});
}

TEST(RigPlantFaults, AnEmcyFromTheDriveDisablesAtOnceAndIsNamed) {
  check_fault({"emcy=drive:@:4210", FaultCode::DriveEmergency, FaultCode::DriveEmergency, 1.3, 0.003});
  SimRigOptions o = options();
  o.faults = heave::sim::FaultSpec::parse("emcy=drive:0.5:4210");
  SimRig rig(o);
  ASSERT_TRUE(rig.run_until([&] { return rig.state() == std::int8_t{S::FAULT}; }, 2000));
  rig.run_ticks(60);
  const std::string msg = rig.core().status_snapshot().fault_message;
  EXPECT_NE(msg.find("error code 4210h"), std::string::npos) << msg;
  EXPECT_NE(msg.find("emperature"), std::string::npos) << "the code's CiA 301 class is named: " << msg;
}

// An SDO abort at configuration stops the boot: DEVICE_CONFIG naming node, object and abort text;
// no node is started and the drive is never enabled, CENTER included.
TEST(RigPlantFaults, AnSdoAbortAtConfigurationStopsTheBootAndNeverEnablesTheDrive) {
  SimRigOptions o = options();
  o.faults = heave::sim::FaultSpec::parse("sdo-abort=drive:1A00");
  SimRig rig(o);
  ASSERT_TRUE(rig.run_until([&] { return rig.state() == std::int8_t{S::FAULT}; }, 2000));
  rig.command(heave::command_t::CENTER);
  for (int i = 0; i < 1500; ++i) {
    rig.step();
    ASSERT_FALSE(rig.devices().drive_enabled()) << "tick " << i;
  }
  EXPECT_FALSE(rig.core().booted());
  EXPECT_EQ(rig.devices().nmt_state(heave::can::Node::Drive), heave::canopen::NmtState::PreOperational);
  EXPECT_EQ(rig.devices().nmt_state(heave::can::Node::LinearEncoder), heave::canopen::NmtState::PreOperational)
      << "no node is started";
  const S st = rig.core().status_snapshot();
  EXPECT_EQ(st.fault_code, static_cast<std::int32_t>(FaultCode::DeviceConfig)) << st.fault_message;
  EXPECT_NE(st.fault_message.find("node 4, object 1A00h:00: SDO abort 08000020h"), std::string::npos)
      << st.fault_message;
  EXPECT_NE(st.fault_message.find("cannot be transferred"), std::string::npos) << st.fault_message;
}

// A node that reboots mid-run (boot-up heartbeat while Operational) is DEVICE_NOT_OPERATIONAL;
// CLEAR_FAULT boots every node again and CENTER then works.
TEST(RigPlantFaults, ANodeThatRebootsIsNotOperationalAndClearFaultBootsAgain) {
  SimRig rig(options());
  ASSERT_TRUE(rig.center());
  rig.devices().handle(heave::canopen::make_nmt(heave::canopen::NmtCommand::ResetNode, 3));  // as a power glitch would
  ASSERT_TRUE(rig.run_until([&] { return rig.state() == std::int8_t{S::FAULT}; }, 2000));
  rig.run_ticks(60);
  EXPECT_EQ(rig.core().status_snapshot().fault_code, static_cast<std::int32_t>(FaultCode::DeviceNotOperational));
  EXPECT_FALSE(rig.devices().drive_enabled());
  rig.run_ticks(300);  // a pre-operational heartbeat of node 3 is heard
  ASSERT_TRUE(rig.command(heave::command_t::CLEAR_FAULT).accepted);
  ASSERT_TRUE(rig.run_until([&] { return rig.state() == std::int8_t{S::IDLE}; }, 100));
  ASSERT_TRUE(rig.center()) << rig.core().status_snapshot().fault_message;
}

TEST(RigPlantFaults, CanBusOffErrorFrameDisablesTheDriveAtOnce) {
  // What the socketcan: backend delivers when the controller goes bus-off (CAN_ERR_FLAG frame).
  SimRig rig(options());
  ASSERT_TRUE(rig.center());
  ASSERT_TRUE(rig.policy(1, sine()).accepted);
  ASSERT_TRUE(rig.command(heave::command_t::START).accepted);
  rig.run_ticks(1200);
  ASSERT_EQ(rig.state(), std::int8_t{S::RUNNING});
  auto controller = heave::can::open_bus(rig.bus_uri());
  can_frame err{};
  err.can_id = CAN_ERR_FLAG | CAN_ERR_BUSOFF;
  err.can_dlc = CAN_ERR_DLC;
  ASSERT_TRUE(controller->send(err));
  rig.run_ticks(2);
  EXPECT_EQ(rig.state(), std::int8_t{S::FAULT});
  EXPECT_TRUE(rig.core().drive_disabled());
  EXPECT_EQ(heave::rig::fault_info(FaultCode::CanBusOff).action, FaultAction::DisableNow);
  rig.run_ticks(60);
  EXPECT_EQ(rig.core().status_snapshot().fault_code, static_cast<std::int32_t>(FaultCode::CanBusOff));
}

TEST(RigPlantFaults, DroppedFramesAreCountedButTolerated) {
  SimRigOptions o = options();
  o.faults = heave::sim::FaultSpec::parse("drop=0.01");
  SimRig rig(o);
  run_sine(rig, 3);
  rig.run_ticks(60);
  const S st = rig.core().status_snapshot();
  EXPECT_GT(st.lost_samples, 0);
  EXPECT_EQ(st.fault_code, 0) << st.fault_message;
  bool flagged = false;
  for (const auto& t : rig.trials()) flagged |= (t.flags & std::int32_t{heave::trial_t::LOST_SAMPLES}) != 0;
  EXPECT_TRUE(flagged) << "a period with lost samples carries LOST_SAMPLES";
}

}  // namespace
}  // namespace heave::simrig
