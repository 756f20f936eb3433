#include "heave/rig/drivers.hpp"

#include <linux/can/error.h>

#include <cmath>
#include <limits>
#include <numbers>

#include <gtest/gtest.h>

#include "heave/common/can_frames.hpp"

namespace heave::rig {
namespace {

namespace can = heave::can;

void answer(Drivers& d, std::uint8_t k, std::int32_t lin, std::int32_t rot, std::int32_t load, std::int64_t t = 0) {
  d.on_frame(can::encode(can::LinearEncoderPdo{lin, k, 0}), t);
  d.on_frame(can::encode(can::RotaryEncoderPdo{rot, k, 0}), t);
  d.on_frame(can::encode(can::LoadCellPdo{load, k, 0}), t);
  d.on_frame(can::encode(can::DrivePdo{1500, k, can::DrivePdo::kEnabled, 0}), t);
}

TEST(Drivers, CalibratedValuesAndDerivatives) {
  RigConfig cfg;
  Drivers d(cfg);
  d.set_tare_counts(1000.0);
  d.sync_sent(1);
  answer(d, 1, 50000, 0, 1000);
  ASSERT_TRUE(d.all_answered());
  Sample s = d.take();
  EXPECT_TRUE(s.all_fresh);
  EXPECT_NEAR(s.z_raw_m, 0.05, 1e-12);
  EXPECT_EQ(s.zdot_mps, 0.0) << "no velocity from a single sample";
  EXPECT_NEAR(s.force_N, 0.0, 1e-12);
  EXPECT_NEAR(s.drive_current_A, 1.5, 1e-12);
  d.set_centre_counts(40000.0);
  d.sync_sent(2);
  answer(d, 2, 50100, 50, 3000);
  s = d.take();
  EXPECT_NEAR(s.z_m, 0.0101, 1e-12) << "centred";
  EXPECT_NEAR(s.zdot_mps, 100e-6 / 1e-3, 1e-9);
  EXPECT_NEAR(s.angle_rad, 50 * 2 * std::numbers::pi / 5000, 1e-12);
  EXPECT_NEAR(s.rate_radps, s.angle_rad / 1e-3, 1e-9);
  EXPECT_NEAR(s.xdot_mps, s.rate_radps * cfg.calibration.effective_radius_m, 1e-12);
  EXPECT_NEAR(s.force_N, 2000 * cfg.calibration.loadcell_N_per_count, 1e-12);
}

TEST(Drivers, StaleCountersAreNotFreshAndHeldValuesStay) {
  RigConfig cfg;
  Drivers d(cfg);
  d.sync_sent(5);
  answer(d, 5, 1000, 0, 0);
  d.take();
  d.sync_sent(6);
  answer(d, 5, 9999, 0, 0);  // late answers to SYNC 5
  EXPECT_FALSE(d.all_answered());
  const Sample s = d.take();
  EXPECT_FALSE(s.all_fresh);
  EXPECT_FALSE(s.fresh[int(Device::Linear)]);
  EXPECT_NEAR(s.z_raw_m, 1000e-6, 1e-12) << "the stale value is not used";
  EXPECT_EQ(d.events().stale_pdos, 4u);
}

TEST(Drivers, VelocityAcrossALostSampleUsesTheElapsedTicks) {
  RigConfig cfg;
  Drivers d(cfg);
  d.sync_sent(1);
  answer(d, 1, 0, 0, 0);
  d.take();
  d.sync_sent(2);  // nobody answers
  EXPECT_FALSE(d.take().fresh[0]);
  d.sync_sent(3);
  answer(d, 3, 200, 0, 0);
  const Sample s = d.take();
  EXPECT_NEAR(s.zdot_mps, 200e-6 / 2e-3, 1e-9);
}

TEST(Drivers, RotaryCountsUnwrapAcrossInt32Overflow) {
  RigConfig cfg;
  Drivers d(cfg);
  const std::int32_t top = std::numeric_limits<std::int32_t>::max() - 10;
  d.sync_sent(1);
  answer(d, 1, 0, top, 0);
  const double a0 = d.take().angle_rad;
  d.sync_sent(2);
  answer(d, 2, 0, std::numeric_limits<std::int32_t>::min() + 9, 0);  // +20 counts through the wrap
  const Sample s = d.take();
  EXPECT_NEAR(s.angle_rad - a0, 20 * 2 * std::numbers::pi / 5000, 1e-6);
  EXPECT_GT(s.rate_radps, 0.0);
}

TEST(Drivers, FlagsEventsAndHeartbeats) {
  RigConfig cfg;
  Drivers d(cfg);
  d.sync_sent(1);
  d.on_frame(can::encode(can::LinearEncoderPdo{0, 1, can::LinearEncoderPdo::kSignalError}), 10);
  d.on_frame(can::encode(can::LoadCellPdo{0, 1, can::LoadCellPdo::kOverRange}), 20);
  d.on_frame(can::encode(can::DrivePdo{0, 1, can::DrivePdo::kFault, 0x2310}), 30);
  d.on_frame(can::encode(can::Heartbeat{can::Node::RotaryEncoder, can::Heartbeat::kOperational}), 40);
  const Sample s = d.take();
  EXPECT_TRUE(s.linear_signal_error);
  EXPECT_TRUE(s.loadcell_over_range);
  EXPECT_TRUE(s.drive_fault);
  EXPECT_EQ(s.drive_fault_code, 0x2310);
  EXPECT_EQ(d.last_heard_us(Device::Linear), 10);
  EXPECT_EQ(d.last_heard_us(Device::Rotary), 40);
  EXPECT_EQ(d.last_heard_us(Device::Drive), 30);

  can::Emergency e;
  e.node = can::Node::Drive;
  e.error_code = can::Emergency::kOverCurrent;
  d.on_frame(can::encode(e), 50);
  EXPECT_TRUE(d.events().emergency);
  EXPECT_EQ(d.events().emergency_code, can::Emergency::kOverCurrent);
  d.on_frame(can::encode(can::Heartbeat{can::Node::LoadCell, can::Heartbeat::kStopped}), 60);
  EXPECT_TRUE(d.events().not_operational);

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
  junk.can_id = 0x555;
  d.on_frame(junk, 90);
  EXPECT_EQ(d.events().unknown_frames, 1u);
}

TEST(Drivers, DriveCommandEncodingNeverCarriesNaN) {
  can::DriveCommand c;
  ASSERT_TRUE(can::decode(encode_drive_command(0.5, true, 7), c));
  EXPECT_EQ(c.torque_lsb, 5000);
  EXPECT_EQ(c.enable, 1);
  EXPECT_EQ(c.counter, 7);
  ASSERT_TRUE(can::decode(encode_drive_command(std::numeric_limits<double>::quiet_NaN(), true, 8), c));
  EXPECT_EQ(c.torque_lsb, 0);
  EXPECT_EQ(c.enable, 0) << "a non-finite torque also disables";
  ASSERT_TRUE(can::decode(encode_drive_command(-1.0, false, 9), c));
  EXPECT_EQ(c.enable, 0);
}

}  // namespace
}  // namespace heave::rig
