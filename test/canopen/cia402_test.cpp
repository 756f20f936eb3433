#include "heave/canopen/cia402.hpp"

#include <gtest/gtest.h>

namespace heave::canopen::cia402 {
namespace {

TEST(Cia402, StatuswordPatternsOfTheProfile) {
  EXPECT_EQ(decode(0x0000), State::NotReadyToSwitchOn);
  EXPECT_EQ(decode(0x0040), State::SwitchOnDisabled);
  EXPECT_EQ(decode(0x0250), State::SwitchOnDisabled);  // voltage, remote bits do not matter
  EXPECT_EQ(decode(0x0021), State::ReadyToSwitchOn);
  EXPECT_EQ(decode(0x0231), State::ReadyToSwitchOn);
  EXPECT_EQ(decode(0x0023), State::SwitchedOn);
  EXPECT_EQ(decode(0x0637), State::OperationEnabled);
  EXPECT_EQ(decode(0x0007), State::QuickStopActive);  // bit 5 low: quick stop
  EXPECT_EQ(decode(0x000F), State::FaultReactionActive);
  EXPECT_EQ(decode(0x0008), State::Fault);
  EXPECT_EQ(decode(0x0218), State::Fault);
  EXPECT_EQ(decode(0x0001), State::Unknown);  // ready without the quick stop bit: no state
  for (State s : {State::NotReadyToSwitchOn, State::SwitchOnDisabled, State::ReadyToSwitchOn, State::SwitchedOn,
                  State::OperationEnabled, State::QuickStopActive, State::FaultReactionActive, State::Fault})
    EXPECT_EQ(decode(encode(s)), s) << name(s);
  EXPECT_EQ(name(State::QuickStopActive), "Quick stop active");
  EXPECT_EQ(static_cast<int>(Mode::CyclicSynchronousTorque), 10);
}

TEST(Cia402, ControlwordCommands) {
  EXPECT_EQ(command_of(controlword::kShutdown), Command::Shutdown);
  EXPECT_EQ(command_of(controlword::kSwitchOn), Command::SwitchOn);
  EXPECT_EQ(command_of(controlword::kEnableOperation), Command::EnableOperation);
  EXPECT_EQ(command_of(controlword::kDisableVoltage), Command::DisableVoltage);
  EXPECT_EQ(command_of(0x0005), Command::DisableVoltage);  // bit 1 low wins
  EXPECT_EQ(command_of(controlword::kQuickStop), Command::QuickStop);
  EXPECT_EQ(command_of(0x000B), Command::QuickStop);
  EXPECT_EQ(command_of(controlword::kFaultReset), Command::FaultReset);
  EXPECT_EQ(name(Command::EnableOperation), "enable operation");
}

// The enabler against the device-side machine, one cycle per step: the drive answers each
// controlword with its new statusword, as over an RPDO/TPDO pair.
struct Loop {
  DriveEnabler enabler;
  DeviceStateMachine drive;
  std::uint16_t cw = 0;
  int cycles = 0;
  explicit Loop(int retries) : enabler(retries) { drive.boot(); }
  void cycle() {
    cw = enabler.step(drive.statusword());
    drive.apply(cw);
    ++cycles;
  }
  bool run_until(DriveEnabler::Outcome o, int max_cycles) {
    for (int i = 0; i < max_cycles; ++i) {
      if (enabler.outcome() == o) return true;
      cycle();
    }
    return enabler.outcome() == o;
  }
};

TEST(Cia402, WalksFromSwitchOnDisabledToOperationEnabled) {
  Loop l(3);
  EXPECT_EQ(l.drive.state(), State::SwitchOnDisabled);
  l.cycle();
  EXPECT_EQ(l.cw, controlword::kShutdown);
  EXPECT_EQ(l.drive.state(), State::ReadyToSwitchOn);
  l.cycle();
  EXPECT_EQ(l.cw, controlword::kSwitchOn);
  EXPECT_EQ(l.drive.state(), State::SwitchedOn);
  l.cycle();
  EXPECT_EQ(l.cw, controlword::kEnableOperation);
  EXPECT_EQ(l.drive.state(), State::OperationEnabled);
  EXPECT_TRUE(l.drive.power_stage_on());
  l.cycle();
  EXPECT_EQ(l.enabler.outcome(), DriveEnabler::Outcome::Enabled);
  EXPECT_EQ(l.enabler.fault_resets(), 0);
}

TEST(Cia402, FaultIsResetThenTheWalkResumes) {
  Loop l(3);
  ASSERT_TRUE(l.run_until(DriveEnabler::Outcome::Enabled, 10));
  l.drive.fault(0x2310);  // over-current on the output side
  EXPECT_EQ(l.drive.state(), State::FaultReactionActive);
  l.cycle();  // the enabler waits while the drive reacts
  EXPECT_EQ(l.enabler.outcome(), DriveEnabler::Outcome::Enabling);
  l.drive.fault_reaction_done();
  EXPECT_EQ(l.drive.state(), State::Fault);
  l.drive.clear_fault_cause();
  l.cycle();
  EXPECT_EQ(l.cw, controlword::kFaultReset);
  EXPECT_EQ(l.drive.state(), State::SwitchOnDisabled);  // 15 on the rising edge
  EXPECT_EQ(l.drive.error_code(), 0);
  ASSERT_TRUE(l.run_until(DriveEnabler::Outcome::Enabled, 10));
  EXPECT_EQ(l.enabler.fault_resets(), 1);
}

TEST(Cia402, APersistentFaultGivesUpAfterTheRetriesWithVoltageOff) {
  Loop l(3);
  l.drive.fault(0x5000);
  l.drive.fault_reaction_done();  // the cause stays: every reset is refused
  int rising_edges = 0;
  std::uint16_t last = 0;
  for (int i = 0; i < 40; ++i) {
    l.cycle();
    if ((l.cw & controlword::kFaultResetBit) != 0 && (last & controlword::kFaultResetBit) == 0) ++rising_edges;
    last = l.cw;
  }
  EXPECT_EQ(l.enabler.outcome(), DriveEnabler::Outcome::GaveUp);
  EXPECT_EQ(l.enabler.fault_resets(), 3);
  EXPECT_EQ(rising_edges, 3);  // each retry is a fresh edge on bit 7
  EXPECT_EQ(l.cw, controlword::kDisableVoltage);
  EXPECT_EQ(l.drive.state(), State::Fault);
  // Once the cause is gone, enable() starts again with a fresh count.
  l.drive.clear_fault_cause();
  l.enabler.enable();
  ASSERT_TRUE(l.run_until(DriveEnabler::Outcome::Enabled, 20));
  EXPECT_EQ(l.enabler.fault_resets(), 1);
}

TEST(Cia402, QuickStopThenDisableVoltage) {
  Loop l(3);
  ASSERT_TRUE(l.run_until(DriveEnabler::Outcome::Enabled, 10));
  l.enabler.quick_stop();
  l.cycle();
  EXPECT_EQ(l.cw, controlword::kQuickStop);
  EXPECT_EQ(l.drive.state(), State::QuickStopActive);  // 11
  EXPECT_TRUE(l.drive.power_stage_on());               // braking on the quick stop ramp
  l.cycle();
  EXPECT_EQ(l.drive.state(), State::QuickStopActive);  // holds while asked to
  l.drive.quick_stop_done();
  EXPECT_EQ(l.drive.state(), State::SwitchOnDisabled);  // 12
  l.cycle();
  EXPECT_EQ(l.cw, controlword::kDisableVoltage);
  EXPECT_FALSE(l.drive.power_stage_on());
}

TEST(Cia402, DeviceTransitionsOfTheProfile) {
  DeviceStateMachine d;
  EXPECT_EQ(d.state(), State::NotReadyToSwitchOn);
  EXPECT_EQ(d.apply(controlword::kShutdown), State::NotReadyToSwitchOn);  // not before boot
  d.boot();
  EXPECT_EQ(d.apply(controlword::kSwitchOn), State::SwitchOnDisabled);         // 3 needs Ready first
  EXPECT_EQ(d.apply(controlword::kShutdown), State::ReadyToSwitchOn);          // 2
  EXPECT_EQ(d.apply(controlword::kEnableOperation), State::OperationEnabled);  // 3 + 4
  EXPECT_EQ(d.apply(controlword::kDisableOperation), State::SwitchedOn);       // 5
  EXPECT_EQ(d.apply(controlword::kShutdown), State::ReadyToSwitchOn);          // 6
  EXPECT_EQ(d.apply(controlword::kDisableVoltage), State::SwitchOnDisabled);   // 7
  d.apply(controlword::kShutdown);
  d.apply(controlword::kEnableOperation);
  EXPECT_EQ(d.apply(controlword::kShutdown), State::ReadyToSwitchOn);  // 8
  d.apply(controlword::kEnableOperation);
  EXPECT_EQ(d.apply(controlword::kDisableVoltage), State::SwitchOnDisabled);  // 9
  d.apply(controlword::kShutdown);
  d.apply(controlword::kSwitchOn);
  EXPECT_EQ(d.apply(controlword::kQuickStop), State::SwitchOnDisabled);  // 10
  d.apply(controlword::kShutdown);
  d.apply(controlword::kEnableOperation);
  EXPECT_EQ(d.apply(controlword::kQuickStop), State::QuickStopActive);         // 11
  EXPECT_EQ(d.apply(controlword::kEnableOperation), State::OperationEnabled);  // 16
  d.fault(0x3210);
  d.fault_reaction_done();
  d.clear_fault_cause();
  EXPECT_EQ(d.apply(controlword::kFaultReset), State::SwitchOnDisabled);  // 15
  d.fault(0x3210);
  d.fault_reaction_done();
  d.clear_fault_cause();
  EXPECT_EQ(d.apply(controlword::kFaultReset), State::Fault);  // bit 7 still high: no new edge
  EXPECT_EQ(d.apply(controlword::kDisableVoltage), State::Fault);
  EXPECT_EQ(d.apply(controlword::kFaultReset), State::SwitchOnDisabled);
}

}  // namespace
}  // namespace heave::canopen::cia402
