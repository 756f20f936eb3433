// CiA 301's predefined connection set: the COB-IDs of NMT, SYNC, EMCY, the four TPDOs and RPDOs,
// the SDO channels and the heartbeat, from the function code and the node id (docs/can.md,
// "CANopen library"). Everything is constexpr: the 1 kHz tick may use it freely.
#pragma once

#include <linux/can.h>

#include <cstdint>

namespace heave::canopen {

constexpr std::uint8_t kMinNodeId = 1;
constexpr std::uint8_t kMaxNodeId = 127;
constexpr bool valid_node_id(unsigned node) { return node >= kMinNodeId && node <= kMaxNodeId; }

constexpr canid_t kNmtId = 0x000;
constexpr canid_t kSyncId = 0x080;
constexpr canid_t kTimeId = 0x100;
constexpr canid_t kEmcyBase = 0x080;
constexpr canid_t kTpdoBase[4] = {0x180, 0x280, 0x380, 0x480};
constexpr canid_t kRpdoBase[4] = {0x200, 0x300, 0x400, 0x500};
constexpr canid_t kSdoTxBase = 0x580;  // server -> client (the device answers)
constexpr canid_t kSdoRxBase = 0x600;  // client -> server (the master asks)
constexpr canid_t kHeartbeatBase = 0x700;

constexpr canid_t emcy_id(std::uint8_t node) { return kEmcyBase + node; }
// n = 1..4 (CiA 301 numbers the PDOs from one).
constexpr canid_t tpdo_id(int n, std::uint8_t node) { return kTpdoBase[n - 1] + node; }
constexpr canid_t rpdo_id(int n, std::uint8_t node) { return kRpdoBase[n - 1] + node; }
constexpr canid_t sdo_tx_id(std::uint8_t node) { return kSdoTxBase + node; }
constexpr canid_t sdo_rx_id(std::uint8_t node) { return kSdoRxBase + node; }
constexpr canid_t heartbeat_id(std::uint8_t node) { return kHeartbeatBase + node; }

// What a received standard id is in the predefined connection set.
enum class Function : std::uint8_t { Nmt, Sync, Emcy, Time, Tpdo, Rpdo, SdoTx, SdoRx, Heartbeat, Unknown };

struct CobId {
  Function function = Function::Unknown;
  std::uint8_t node = 0;  // 0 for NMT, SYNC and TIME
  int pdo = 0;            // 1..4 for Tpdo/Rpdo
};

// Classifies an 11-bit id; an extended, RTR or error frame id is Unknown (CANopen's predefined set
// is 11-bit data frames only).
constexpr CobId classify(canid_t id) {
  if ((id & (CAN_EFF_FLAG | CAN_RTR_FLAG | CAN_ERR_FLAG)) != 0 || id > CAN_SFF_MASK) return {};
  const auto node = static_cast<std::uint8_t>(id & 0x7F);
  const canid_t base = id & 0x780;
  if (id == kNmtId) return {Function::Nmt, 0, 0};
  if (id == kSyncId) return {Function::Sync, 0, 0};
  if (id == kTimeId) return {Function::Time, 0, 0};
  if (!valid_node_id(node)) return {};
  if (base == kEmcyBase) return {Function::Emcy, node, 0};
  for (int n = 1; n <= 4; ++n) {
    if (base == kTpdoBase[n - 1]) return {Function::Tpdo, node, n};
    if (base == kRpdoBase[n - 1]) return {Function::Rpdo, node, n};
  }
  if (base == kSdoTxBase) return {Function::SdoTx, node, 0};
  if (base == kSdoRxBase) return {Function::SdoRx, node, 0};
  if (base == kHeartbeatBase) return {Function::Heartbeat, node, 0};
  return {};
}

}  // namespace heave::canopen
