#include "heave/rig/drivers.hpp"

#include <linux/can/error.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>

#include <gtest/gtest.h>

#include "heave/canopen/nmt.hpp"

namespace heave::rig {
namespace {

// TPDOs laid out by hand from docs/can.md's default mapping table (not by the code under test).
can_frame pdo(canid_t id, std::initializer_list<std::pair<std::uint32_t, int>> fields) {
  can_frame f{};
  f.can_id = id;
  int at = 0;
  for (auto [v, bytes] : fields) {
    for (int i = 0; i < bytes; ++i) f.data[at + i] = static_cast<std::uint8_t>(v >> (8 * i));
    at += bytes;
  }
  f.can_dlc = static_cast<std::uint8_t>(at);
  return f;
}

constexpr std::uint16_t kOperationEnabled = 0x0237;  // statusword: ready, switched on, enabled, quick stop off, remote

void answer(Drivers& d, std::int32_t lin, std::int32_t rot, std::int32_t load, std::int64_t t = 0,
            std::uint16_t sw = kOperationEnabled, std::uint16_t err = 0) {
  d.on_frame(pdo(0x181, {{std::uint32_t(lin), 4}, {0, 2}}), t);
  d.on_frame(pdo(0x182, {{std::uint32_t(rot), 4}, {0, 2}}), t);
  d.on_frame(pdo(0x183, {{std::uint32_t(load), 4}, {0, 1}}), t);
  d.on_frame(pdo(0x184, {{sw, 2}, {0, 2}, {1500, 2}, {err, 2}}), t);  // current: 1500 per mille of 1000 mA
  d.on_frame(pdo(0x284, {{0, 4}, {0, 4}}), t);
}

TEST(Drivers, CalibratedValuesAndDerivatives) {
  RigConfig cfg;
  Drivers d(cfg);
  d.set_tare_counts(1000.0);
  d.sync_sent();
  answer(d, 50000, 0, 1000);
  ASSERT_TRUE(d.all_answered());
  Sample s = d.take();
  EXPECT_TRUE(s.all_fresh);
  EXPECT_NEAR(s.z_raw_m, 0.05, 1e-12);
  EXPECT_EQ(s.zdot_mps, 0.0) << "no velocity from a single sample";
  EXPECT_NEAR(s.force_N, 0.0, 1e-12);
  EXPECT_NEAR(s.drive_current_A, 1.5, 1e-12);
  EXPECT_TRUE(s.drive_enabled);
  d.set_centre_counts(40000.0);
  d.sync_sent();
  answer(d, 50100, 50, 3000);
  s = d.take();
  EXPECT_NEAR(s.z_m, 0.0101, 1e-12) << "centred";
  EXPECT_NEAR(s.zdot_mps, 100e-6 / 1e-3, 1e-9);
  EXPECT_NEAR(s.angle_rad, 50 * 2 * std::numbers::pi / 5000, 1e-12);
  EXPECT_NEAR(s.rate_radps, s.angle_rad / 1e-3, 1e-9);
  EXPECT_NEAR(s.xdot_mps, s.rate_radps * cfg.calibration.effective_radius_m, 1e-12);
  EXPECT_NEAR(s.force_N, 2000 * cfg.calibration.loadcell_N_per_count, 1e-12);
}

TEST(Drivers, PdosWithoutASyncOutstandingAreStaleAndHeldValuesStay) {
  RigConfig cfg;
  Drivers d(cfg);
  d.sync_sent();
  answer(d, 1000, 0, 0);
  d.take();
  answer(d, 9999, 0, 0);  // no SYNC outstanding: late answers
  d.sync_sent();
  EXPECT_FALSE(d.all_answered());
  const Sample s = d.take();
  EXPECT_FALSE(s.all_fresh);
  EXPECT_FALSE(s.fresh[int(Device::Linear)]);
  EXPECT_NEAR(s.z_raw_m, 1000e-6, 1e-12) << "the stale value is not used";
  EXPECT_EQ(d.events().stale_pdos, 5u);
}

TEST(Drivers, ADeviceIsFreshOnlyWithAllItsTpdosAndTheirExactLength) {
  RigConfig cfg;
  Drivers d(cfg);
  d.sync_sent();
  d.on_frame(pdo(0x184, {{kOperationEnabled, 2}, {0, 2}, {0, 2}, {0, 2}}), 0);
  d.on_frame(pdo(0x181, {{5, 4}}), 0);  // 4 bytes where the mapping has 6: not processed
  Sample s = d.take();
  EXPECT_FALSE(s.fresh[int(Device::Drive)]) << "TPDO2 is missing";
  EXPECT_FALSE(s.fresh[int(Device::Linear)]);
  EXPECT_EQ(d.events().unknown_frames, 1u);
}

TEST(Drivers, TheMappingInTheConfigIsWhereValuesAreRead) {
  RigConfig cfg;
  cfg.devices.linear.tpdo[0] = {};
  cfg.devices.linear.tpdo[0].push({0x6503, 0, 16});  // alarms first, then the position
  cfg.devices.linear.tpdo[0].push({0x6004, 0, 32});
  Drivers d(cfg);
  d.sync_sent();
  answer(d, 0, 0, 0);
  d.on_frame(pdo(0x181, {{0x0001, 2}, {12345, 4}}), 0);  // replaces the default-layout one
  const Sample s = d.take();
  EXPECT_NEAR(s.z_raw_m, 12345e-6, 1e-12);
  EXPECT_TRUE(s.linear_signal_error);
}

TEST(Drivers, VelocityAcrossALostSampleUsesTheElapsedTicks) {
  RigConfig cfg;
  Drivers d(cfg);
  d.sync_sent();
  answer(d, 0, 0, 0);
  d.take();
  d.sync_sent();  // nobody answers
  EXPECT_FALSE(d.take().fresh[0]);
  d.sync_sent();
  answer(d, 200, 0, 0);
  const Sample s = d.take();
  EXPECT_NEAR(s.zdot_mps, 200e-6 / 2e-3, 1e-9);
}

TEST(Drivers, RotaryCountsUnwrapAcrossInt32Overflow) {
  RigConfig cfg;
  Drivers d(cfg);
  const std::int32_t top = std::numeric_limits<std::int32_t>::max() - 10;
  d.sync_sent();
  answer(d, 0, top, 0);
  const double a0 = d.take().angle_rad;
  d.sync_sent();
  answer(d, 0, std::numeric_limits<std::int32_t>::min() + 9, 0);  // +20 counts through the wrap
  const Sample s = d.take();
  EXPECT_NEAR(s.angle_rad - a0, 20 * 2 * std::numbers::pi / 5000, 1e-6);
  EXPECT_GT(s.rate_radps, 0.0);
}

TEST(Drivers, FlagsEventsAndHeartbeats) {
  RigConfig cfg;
  Drivers d(cfg);
  d.sync_sent();
  answer(d, 0, 0, 0, 0, 0x0218 /* fault */, 0x2310);
  d.on_frame(pdo(0x181, {{0, 4}, {0x0001, 2}}), 10);  // alarm bit 0: position error
  d.on_frame(pdo(0x183, {{0, 4}, {0x02, 1}}), 20);    // positive overload
  d.on_frame(heave::canopen::make_heartbeat(2, heave::canopen::NmtState::Operational), 40);
  const Sample s = d.take();
  EXPECT_TRUE(s.linear_signal_error);
  EXPECT_TRUE(s.loadcell_over_range);
  EXPECT_TRUE(s.drive_fault);
  EXPECT_FALSE(s.drive_enabled);
  EXPECT_EQ(s.drive_fault_code, 0x2310);
  EXPECT_EQ(d.last_heard_us(Device::Linear), -1) << "PDOs are not heartbeats";
  EXPECT_EQ(d.last_heard_us(Device::Rotary), 40);
  EXPECT_FALSE(d.events().not_operational);

  d.on_frame(pdo(0x084, {{0x2310, 2}, {0x01, 1}, {0, 4}, {0, 1}}), 50);  // EMCY from the drive
  EXPECT_TRUE(d.events().emergency);
  EXPECT_EQ(d.events().emergency_node, 4);
  EXPECT_EQ(d.events().emergency_code, 0x2310);
  d.on_frame(heave::canopen::make_heartbeat(3, heave::canopen::NmtState::BootUp), 60);
  EXPECT_TRUE(d.events().not_operational) << "a node that rebooted is not operational";
  EXPECT_EQ(d.events().not_operational_node, 3);

  can_frame err{};
  err.can_id = CAN_ERR_FLAG | CAN_ERR_CRTL;
  err.can_dlc = CAN_ERR_DLC;
  err.data[1] = CAN_ERR_CRTL_RX_OVERFLOW;
  d.on_frame(err, 70);
  EXPECT_TRUE(d.events().rx_overflow);
  err.can_id = CAN_ERR_FLAG | CAN_ERR_BUSOFF;
  d.on_frame(err, 80);
  EXPECT_TRUE(d.events().bus_off);
  can_frame junk{};
  junk.can_id = 0x100;  // TIME: not for the rig
  d.on_frame(junk, 90);
  EXPECT_EQ(d.events().unknown_frames, 1u);
}

TEST(Drivers, DriveRpdoCarriesControlwordAndPerMilleTorqueNeverNaN) {
  RigConfig cfg;  // rated torque 100 mN m: 1 per mille = 0.1 mN m
  can_frame f = encode_drive_rpdo(cfg, 0x000F, 0.5);
  EXPECT_EQ(f.can_id, 0x204u);
  EXPECT_EQ(f.can_dlc, 4);
  EXPECT_EQ(f.data[0] | (f.data[1] << 8), 0x000F);
  EXPECT_EQ(static_cast<std::int16_t>(f.data[2] | (f.data[3] << 8)), 5000);
  f = encode_drive_rpdo(cfg, 0x000F, std::numeric_limits<double>::quiet_NaN());
  EXPECT_EQ(f.data[2] | (f.data[3] << 8), 0) << "a non-finite torque is 0";
  f = encode_drive_rpdo(cfg, 0x000F, 1e9);
  EXPECT_EQ(static_cast<std::int16_t>(f.data[2] | (f.data[3] << 8)), 32767) << "saturates";
  EXPECT_EQ(torque_to_permille(-0.00005, 100), -1) << "rounds to the nearest per mille";
}

}  // namespace
}  // namespace heave::rig
