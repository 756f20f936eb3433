#include "heave/rig/director.hpp"

#include <gtest/gtest.h>

#include "heave/command_t.hpp"

namespace heave::rig {
namespace {

using C = heave::command_t;

Director ready() {
  Director d;
  EXPECT_TRUE(d.command(C::CENTER).accepted);
  d.centering_done();
  EXPECT_EQ(d.state(), RigState::Ready);
  return d;
}

TEST(Director, NormalRun) {
  Director d;
  EXPECT_EQ(d.state(), RigState::Idle);
  EXPECT_FALSE(d.drive_enabled());
  d.command(C::CENTER);
  EXPECT_EQ(d.state(), RigState::Centering);
  EXPECT_TRUE(d.drive_enabled());
  d.centering_done();
  EXPECT_TRUE(d.command(C::START).accepted);
  EXPECT_EQ(d.state(), RigState::Running);
  EXPECT_TRUE(d.command(C::STOP).accepted);
  EXPECT_EQ(d.state(), RigState::Running) << "the period finishes first";
  EXPECT_TRUE(d.stop_pending());
  d.period_boundary();
  EXPECT_EQ(d.state(), RigState::Stopping);
  d.stop_settled();
  EXPECT_EQ(d.state(), RigState::Ready);
}

TEST(Director, RefusesOutOfStateCommandsWithAReason) {
  Director d;
  CommandResult r = d.command(C::START);
  EXPECT_FALSE(r.accepted);
  EXPECT_NE(std::string(r.refusal).find("READY"), std::string::npos);
  r = d.command(42);
  EXPECT_FALSE(r.accepted);
  d = ready();
  d.command(C::START);
  EXPECT_FALSE(d.command(C::CENTER).accepted) << "no re-centering while running";
  EXPECT_TRUE(d.command(C::HEARTBEAT).accepted);
  EXPECT_EQ(d.state(), RigState::Running);
}

TEST(Director, EstopFromAnyStateAndClear) {
  for (int s = 0; s < 4; ++s) {
    Director d = ready();
    if (s >= 1) d.command(C::START);
    if (s >= 2) {
      d.command(C::STOP);
      d.period_boundary();
    }
    d.command(C::ESTOP);
    EXPECT_EQ(d.state(), RigState::Estop);
    EXPECT_FALSE(d.drive_enabled());
    EXPECT_FALSE(d.command(C::CENTER).accepted);
    EXPECT_FALSE(d.command(C::CLEAR_FAULT, false).accepted) << "cause still present";
    EXPECT_TRUE(d.command(C::CLEAR_FAULT, true).accepted);
    EXPECT_EQ(d.state(), RigState::Idle);
  }
}

TEST(Director, DisableNowFaultsKeepTheFirstCause) {
  Director d = ready();
  d.command(C::START);
  EXPECT_TRUE(d.on_fault(FaultRecord{FaultCode::TravelLimit, 0.06, 0.05, 10, 0}));
  EXPECT_EQ(d.state(), RigState::Fault);
  EXPECT_FALSE(d.drive_enabled());
  EXPECT_TRUE(d.on_fault(FaultRecord{FaultCode::SensorTimeout, 20, 20, 11, 0}));
  EXPECT_EQ(d.fault().code, FaultCode::TravelLimit);
  EXPECT_TRUE(d.command(C::CLEAR_FAULT).accepted);
  EXPECT_EQ(d.fault().code, FaultCode::None);
}

TEST(Director, ControlledStopFaultsStopAtTheBoundaryAndStayReported) {
  Director d = ready();
  d.command(C::START);
  EXPECT_FALSE(d.on_fault(FaultRecord{FaultCode::HostWatchdog, 5.1, 5.0, 100, 0}));
  EXPECT_EQ(d.state(), RigState::Running);
  d.period_boundary();
  EXPECT_EQ(d.state(), RigState::Stopping);
  d.stop_settled();
  EXPECT_EQ(d.state(), RigState::Ready);
  EXPECT_EQ(d.fault().code, FaultCode::HostWatchdog);
  d.command(C::START);
  EXPECT_EQ(d.fault().code, FaultCode::None) << "START acknowledges it";
}

TEST(Director, AnyFaultDuringCenteringDisables) {
  Director d;
  d.command(C::CENTER);
  EXPECT_TRUE(d.on_fault(FaultRecord{FaultCode::CanErrorPassive, 1, 0, 1, 0}));
  EXPECT_EQ(d.state(), RigState::Fault);
}

TEST(Director, ShutdownStopsThenDisables) {
  Director d = ready();
  d.command(C::START);
  d.shutdown();
  EXPECT_TRUE(d.stop_pending());
  d.period_boundary();
  d.stop_settled();
  d.shutdown();
  EXPECT_EQ(d.state(), RigState::Idle);
  EXPECT_FALSE(d.drive_enabled());
}

TEST(Director, StateNames) {
  EXPECT_STREQ(state_name(RigState::Stopping), "STOPPING");
  EXPECT_EQ(int(RigState::Estop), int(heave::command_t::ESTOP) + 2) << "status_t::ESTOP is 6";
}

}  // namespace
}  // namespace heave::rig
