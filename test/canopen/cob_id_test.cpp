#include "heave/canopen/cob_id.hpp"

#include <gtest/gtest.h>

namespace heave::canopen {
namespace {

TEST(CobId, PredefinedConnectionSetOfCia301) {
  EXPECT_EQ(kNmtId, 0x000u);
  EXPECT_EQ(kSyncId, 0x080u);
  EXPECT_EQ(emcy_id(4), 0x084u);
  EXPECT_EQ(tpdo_id(1, 1), 0x181u);
  EXPECT_EQ(tpdo_id(2, 1), 0x281u);
  EXPECT_EQ(tpdo_id(3, 1), 0x381u);
  EXPECT_EQ(tpdo_id(4, 127), 0x4FFu);
  EXPECT_EQ(rpdo_id(1, 4), 0x204u);
  EXPECT_EQ(rpdo_id(4, 4), 0x504u);
  EXPECT_EQ(sdo_tx_id(3), 0x583u);
  EXPECT_EQ(sdo_rx_id(3), 0x603u);
  EXPECT_EQ(heartbeat_id(2), 0x702u);
}

TEST(CobId, ClassifiesEveryFunctionAndItsNode) {
  for (std::uint8_t node = 1; node <= kMaxNodeId; ++node) {
    EXPECT_EQ(classify(emcy_id(node)).function, Function::Emcy);
    EXPECT_EQ(classify(sdo_tx_id(node)).function, Function::SdoTx);
    EXPECT_EQ(classify(sdo_rx_id(node)).function, Function::SdoRx);
    EXPECT_EQ(classify(heartbeat_id(node)).node, node);
    for (int n = 1; n <= 4; ++n) {
      const CobId t = classify(tpdo_id(n, node)), r = classify(rpdo_id(n, node));
      EXPECT_EQ(t.function, Function::Tpdo);
      EXPECT_EQ(t.pdo, n);
      EXPECT_EQ(t.node, node);
      EXPECT_EQ(r.function, Function::Rpdo);
      EXPECT_EQ(r.pdo, n);
    }
  }
  EXPECT_EQ(classify(0x000).function, Function::Nmt);
  EXPECT_EQ(classify(0x080).function, Function::Sync);
  EXPECT_EQ(classify(0x100).function, Function::Time);
}

TEST(CobId, RefusesNodeZeroExtendedRemoteAndErrorFrames) {
  EXPECT_EQ(classify(0x700).function, Function::Unknown);  // node 0 has no heartbeat
  EXPECT_EQ(classify(0x181 | CAN_EFF_FLAG).function, Function::Unknown);
  EXPECT_EQ(classify(0x181 | CAN_RTR_FLAG).function, Function::Unknown);
  EXPECT_EQ(classify(0x080 | CAN_ERR_FLAG).function, Function::Unknown);
  EXPECT_EQ(classify(0x7E5).function, Function::Unknown);  // LSS, not in the predefined set
  EXPECT_FALSE(valid_node_id(0));
  EXPECT_FALSE(valid_node_id(128));
}

}  // namespace
}  // namespace heave::canopen
