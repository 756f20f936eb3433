#include "heave/common/can_frames.hpp"

#include <linux/can/error.h>

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

namespace heave::can {
namespace {

TEST(CanFrames, DecodersRejectWrongIdDlcAndFlags) {
  can_frame f = encode(Sync{7});
  Sync s;
  ASSERT_TRUE(decode(f, s));
  Heartbeat h;
  EXPECT_FALSE(decode(f, h));  // another frame's id
  f.can_dlc = 2;
  EXPECT_FALSE(decode(f, s));
  f.can_dlc = 1;
  f.can_id |= CAN_RTR_FLAG;
  EXPECT_FALSE(decode(f, s));
  f.can_id = kSyncId | CAN_EFF_FLAG;
  EXPECT_FALSE(decode(f, s));
  f.can_id = kSyncId | 0x660000;  // stray bits above the 11-bit id
  EXPECT_FALSE(decode(f, s));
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

}  // namespace
}  // namespace heave::can
