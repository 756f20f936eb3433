#include "heave/common/can_frames.hpp"

#include <linux/can/error.h>

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

namespace heave::can {
namespace {

TEST(CanFrames, PdosRoundTripWithExactIdsAndDlc) {
  LinearEncoderPdo le{-123456, 17, LinearEncoderPdo::kSignalError};
  auto f = encode(le);
  EXPECT_EQ(f.can_id, 0x181u);
  EXPECT_EQ(f.can_dlc, 6);
  LinearEncoderPdo le2;
  ASSERT_TRUE(decode(f, le2));
  EXPECT_EQ(le2.counts, -123456);
  EXPECT_EQ(le2.counter, 17);
  EXPECT_EQ(le2.status, LinearEncoderPdo::kSignalError);

  RotaryEncoderPdo re{5000 * 3 + 7, 255, RotaryEncoderPdo::kIndexSeen}, re2;
  ASSERT_TRUE(decode(encode(re), re2));
  EXPECT_EQ(re2.counts, re.counts);
  LoadCellPdo lc{-(1 << 23) + 1, 3, LoadCellPdo::kOverRange}, lc2;
  ASSERT_TRUE(decode(encode(lc), lc2));
  EXPECT_EQ(lc2.raw, lc.raw);
  EXPECT_EQ(lc2.flags, LoadCellPdo::kOverRange);
  DrivePdo dp{-19000, 9, DrivePdo::kEnabled | DrivePdo::kFault, 0x2310}, dp2;
  ASSERT_TRUE(decode(encode(dp), dp2));
  EXPECT_EQ(dp2.current_mA, -19000);
  EXPECT_EQ(dp2.fault_code, 0x2310);
  DriveCommand dc{-14120, 1, 200}, dc2;
  auto fc = encode(dc);
  EXPECT_EQ(fc.can_id, 0x204u);
  ASSERT_TRUE(decode(fc, dc2));
  EXPECT_EQ(dc2.torque_lsb, -14120);
  EXPECT_EQ(dc2.counter, 200);
}

TEST(CanFrames, DecodersRejectWrongIdDlcAndFlags) {
  auto f = encode(LinearEncoderPdo{1, 2, 0});
  RotaryEncoderPdo re;
  EXPECT_FALSE(decode(f, re));  // wrong id
  LinearEncoderPdo le;
  f.can_dlc = 5;
  EXPECT_FALSE(decode(f, le));
  f.can_dlc = 6;
  f.can_id |= CAN_RTR_FLAG;
  EXPECT_FALSE(decode(f, le));
  f.can_id = 0x181 | CAN_EFF_FLAG;
  EXPECT_FALSE(decode(f, le));
  auto c = encode(DriveCommand{10, 1, 0});
  c.data[2] = 7;  // enable must be 0 or 1
  DriveCommand dc;
  EXPECT_FALSE(decode(c, dc));
}

TEST(CanFrames, HeartbeatEmergencyAndSync) {
  Heartbeat hb{Node::LoadCell, Heartbeat::kOperational}, hb2;
  auto f = encode(hb);
  EXPECT_EQ(f.can_id, 0x703u);
  ASSERT_TRUE(decode(f, hb2));
  EXPECT_EQ(hb2.node, Node::LoadCell);
  f.can_id = 0x709;  // unknown node
  EXPECT_FALSE(decode(f, hb2));
  Emergency e{Node::Drive, Emergency::kOverCurrent, 0x01, {1, 2, 3, 4, 5}}, e2;
  auto fe = encode(e);
  EXPECT_EQ(fe.can_id, 0x084u);
  ASSERT_TRUE(decode(fe, e2));
  EXPECT_EQ(e2.error_code, Emergency::kOverCurrent);
  EXPECT_EQ(e2.detail[4], 5);
  Sync s{42}, s2;
  Emergency not_emcy;
  EXPECT_FALSE(decode(encode(s), not_emcy));  // 0x080 is SYNC, not an EMCY
  ASSERT_TRUE(decode(encode(s), s2));
  EXPECT_EQ(s2.counter, 42);
}

TEST(CanFrames, ErrorFramesAreClassified) {
  can_frame f{};
  f.can_id = CAN_ERR_FLAG | CAN_ERR_BUSOFF;
  f.can_dlc = CAN_ERR_DLC;
  ErrorFrame e;
  ASSERT_TRUE(decode(f, e));
  EXPECT_TRUE(e.bus_off);
  f.can_id = CAN_ERR_FLAG | CAN_ERR_CRTL;
  f.data[1] = CAN_ERR_CRTL_RX_OVERFLOW | CAN_ERR_CRTL_RX_PASSIVE;
  ASSERT_TRUE(decode(f, e));
  EXPECT_TRUE(e.rx_overflow);
  EXPECT_TRUE(e.error_passive);
  EXPECT_FALSE(e.bus_off);
  EXPECT_FALSE(decode(encode(Sync{1}), e));
}

TEST(CanFrames, TorqueEncodingSaturatesAndNeverPassesNaN) {
  EXPECT_EQ(torque_to_lsb(std::numeric_limits<double>::quiet_NaN()), 0);
  EXPECT_EQ(torque_to_lsb(std::numeric_limits<double>::infinity()), 0);
  EXPECT_EQ(torque_to_lsb(100.0), 32767);
  EXPECT_EQ(torque_to_lsb(-100.0), -32767);
  EXPECT_NEAR(lsb_to_torque(torque_to_lsb(1.234)), 1.234, 1e-4);
}

}  // namespace
}  // namespace heave::can
