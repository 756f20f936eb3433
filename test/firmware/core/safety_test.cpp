// Every Safety check on its own: detection, and no false alarm just inside the limit.
#include "heave/rig/safety.hpp"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

namespace heave::rig {
namespace {

struct Fixture {
  RigConfig cfg;
  Drivers drv{cfg};
  Safety safety{cfg};
  BusEvents ev;
  Sample s = fresh();
  SafetyContext ctx;
  Fixture() {
    safety.arm(0);
    ctx.now_us = 1000;
    ctx.centred = true;
    ctx.drive_active = true;
  }
  static Sample fresh() {
    Sample s;
    s.fresh = {true, true, true, true};
    s.all_fresh = true;
    s.answer_expected = true;
    return s;
  }
  FaultCode check() { return safety.check(s, ev, drv, ctx).code; }
};

TEST(Safety, AllWellIsNone) {
  Fixture f;
  EXPECT_EQ(f.check(), FaultCode::None);
}

TEST(Safety, LostSamplesInARowTimeOut) {
  Fixture f;
  f.s.all_fresh = false;
  f.s.fresh[2] = false;
  for (int i = 1; i < f.cfg.safety.lost_samples_limit; ++i) ASSERT_EQ(f.check(), FaultCode::None) << i;
  EXPECT_EQ(f.check(), FaultCode::SensorTimeout);
  EXPECT_EQ(f.safety.lost_total(), f.cfg.safety.lost_samples_limit);
}

TEST(Safety, AFreshSampleResetsTheLostCount) {
  Fixture f;
  Sample lost = f.s;
  lost.all_fresh = false;
  for (int round = 0; round < 3; ++round) {
    f.s = lost;
    for (int i = 1; i < f.cfg.safety.lost_samples_limit; ++i) ASSERT_EQ(f.check(), FaultCode::None);
    f.s = Fixture::fresh();
    ASSERT_EQ(f.check(), FaultCode::None);
  }
}

TEST(Safety, TravelAndSpeedLimits) {
  Fixture f;
  f.s.z_m = f.cfg.safety.travel_limit_m * 0.99;
  EXPECT_EQ(f.check(), FaultCode::None);
  f.s.z_m = -f.cfg.safety.travel_limit_m * 1.01;
  EXPECT_EQ(f.check(), FaultCode::TravelLimit);
  f.ctx.centred = false;
  EXPECT_EQ(f.check(), FaultCode::None) << "no travel limit before the centre is known";
  f.s.z_m = 0;
  f.s.zdot_mps = f.cfg.safety.speed_limit_mps * 1.01;
  EXPECT_EQ(f.check(), FaultCode::SpeedLimit);
}

TEST(Safety, SaturationHeldTooLong) {
  Fixture f;
  f.ctx.saturated = true;
  const int n = int(std::lround(f.cfg.safety.saturation_max_s / f.cfg.control.tick_period_s));
  for (int i = 0; i < n; ++i) ASSERT_EQ(f.check(), FaultCode::None) << i;
  EXPECT_EQ(f.check(), FaultCode::SaturationTooLong);
}

TEST(Safety, EncoderJumpsOnlyBetweenConsecutiveFreshSamples) {
  Fixture f;
  EXPECT_EQ(f.check(), FaultCode::None);
  f.s.dz_m = f.cfg.safety.linear_jump_m * 1.5;
  EXPECT_EQ(f.check(), FaultCode::LinearEncoderJump);
  Fixture g;
  g.check();
  g.s.dangle_rad = -g.cfg.safety.rotary_jump_rad * 1.5;
  EXPECT_EQ(g.check(), FaultCode::RotaryEncoderJump);
  Fixture h;
  h.s.dz_m = h.cfg.safety.linear_jump_m * 1.5;
  EXPECT_EQ(h.check(), FaultCode::None) << "no previous fresh sample: a gap may move more";
}

TEST(Safety, SensorFlagsAndValues) {
  Fixture a;
  a.s.linear_signal_error = true;
  EXPECT_EQ(a.check(), FaultCode::EncoderSignal);
  Fixture b;
  b.s.loadcell_over_range = true;
  EXPECT_EQ(b.check(), FaultCode::LoadCellOverRange);
  Fixture c;
  c.s.force_N = -c.cfg.safety.loadcell_limit_N * 1.1;
  EXPECT_EQ(c.check(), FaultCode::LoadCellOverRange);
  Fixture d;
  d.s.drive_fault = true;
  EXPECT_EQ(d.check(), FaultCode::DriveFault);
  Fixture e;
  e.s.force_N = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(e.check(), FaultCode::NonFinite);
}

TEST(Safety, BusEventsAreConsumed) {
  Fixture f;
  f.ev.bus_off = true;
  EXPECT_EQ(f.check(), FaultCode::CanBusOff);
  EXPECT_EQ(f.check(), FaultCode::None) << "latched event read once";
  f.ev.emergency = true;
  f.ev.emergency_code = 0x4210;
  EXPECT_EQ(f.safety.check(f.s, f.ev, f.drv, f.ctx).detail, 0) << "node 0 in this synthetic event";
  f.ev.error_passive = true;
  EXPECT_EQ(f.check(), FaultCode::CanErrorPassive);
  f.ev.rx_overflow = true;
  EXPECT_EQ(f.check(), FaultCode::CanRxOverflow);
  f.ev.not_operational = true;
  EXPECT_EQ(f.check(), FaultCode::DeviceNotOperational);
}

TEST(Safety, HeartbeatTimeoutCountsFromArming) {
  Fixture f;
  f.ctx.now_us = std::int64_t(f.cfg.safety.heartbeat_timeout_s * 1e6) - 1;
  EXPECT_EQ(f.check(), FaultCode::None);
  f.ctx.now_us += 2;
  EXPECT_EQ(f.check(), FaultCode::HeartbeatLost) << "devices never heard since arming";
}

TEST(Safety, HostWatchdogOnlyWhileRunning) {
  Fixture f;
  f.cfg.safety.heartbeat_timeout_s = 1e3;
  Safety s(f.cfg);
  s.arm(0);
  f.ctx.now_us = std::int64_t(f.cfg.safety.host_watchdog_s * 1e6) + 10;
  f.ctx.last_host_us = 0;
  EXPECT_EQ(s.check(f.s, f.ev, f.drv, f.ctx).code, FaultCode::None);
  f.ctx.running = true;
  EXPECT_EQ(s.check(f.s, f.ev, f.drv, f.ctx).code, FaultCode::HostWatchdog);
  EXPECT_EQ(fault_info(FaultCode::HostWatchdog).action, FaultAction::ControlledStop);
}

TEST(Faults, EveryCodeHasANameSummaryAndAction) {
  for (int i = 1; i < kNumFaultCodes; ++i) {
    const FaultInfo& fi = fault_info(static_cast<FaultCode>(i));
    EXPECT_EQ(int(fi.code), i);
    EXPECT_FALSE(fi.name.empty());
    EXPECT_FALSE(fi.summary.empty());
    const std::string msg = format_fault(FaultRecord{fi.code, 1.5, 1.0, 42, 0});
    EXPECT_NE(msg.find(fi.name), std::string::npos);
    EXPECT_NE(msg.find("action"), std::string::npos);
  }
  EXPECT_EQ(format_fault(FaultRecord{}), "");
}

}  // namespace
}  // namespace heave::rig
