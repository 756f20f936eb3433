// The rig's CAN nodes and the frames they all share: SYNC, heartbeat, EMCY (classic CAN 2.0A,
// 1 Mbit/s, little-endian, CiA 301 ids), and SocketCAN's error frames. The devices' PDOs and SDOs
// are CANopen's, mapped from rig.toml (heave/canopen/, docs/can.md; common/heave.dbc for
// candump/cantools). Every decoder checks id and DLC exactly and returns false on any mismatch.
#pragma once

#include <linux/can.h>

#include <cstdint>

namespace heave::can {

enum class Node : std::uint8_t {
  LinearEncoder = 0x01,  // Renishaw RGH41T read head on the carriage
  RotaryEncoder = 0x02,  // US Digital EM-1-1250 on the wing shaft
  LoadCell = 0x03,       // 24-bit ADC behind the load cell's inline amplifier
  Drive = 0x04,          // servo amplifier in torque mode
  Rig = 0x10,            // heave-rig itself (SYNC producer, drive commander)
};

constexpr canid_t kSyncId = 0x080;
constexpr canid_t emcy_id(Node n) { return 0x080u + static_cast<canid_t>(n); }
constexpr canid_t pdo_id(Node n) { return 0x180u + static_cast<canid_t>(n); }
constexpr canid_t rpdo_id(Node n) { return 0x200u + static_cast<canid_t>(n); }
constexpr canid_t heartbeat_id(Node n) { return 0x700u + static_cast<canid_t>(n); }

// The load cell's ADC range (its 7130h value; the encoders' resolutions are in rig_spec.hpp).
constexpr std::int32_t kLoadCellAdcFullScale = (1 << 23) - 1;  // 24-bit signed ADC [counts]

// SYNC, DLC 1: the rig's tick counter (wraps at 256). Devices sample on SYNC and answer once.
struct Sync {
  std::uint8_t counter = 0;
};

// 0x700+node, DLC 1: NMT state.
struct Heartbeat {
  static constexpr std::uint8_t kBootUp = 0x00;
  static constexpr std::uint8_t kStopped = 0x04;
  static constexpr std::uint8_t kOperational = 0x05;
  static constexpr std::uint8_t kPreOperational = 0x7F;
  Node node = Node::Rig;
  std::uint8_t state = kOperational;
};

// 0x080+node, DLC 8: CANopen emergency.
struct Emergency {
  static constexpr std::uint16_t kNoError = 0x0000;  // error reset
  static constexpr std::uint16_t kOverCurrent = 0x2310;
  static constexpr std::uint16_t kOverVoltage = 0x3210;
  static constexpr std::uint16_t kOverTemperature = 0x4210;
  static constexpr std::uint16_t kSensorFault = 0x5030;
  static constexpr std::uint16_t kOverRange = 0x8110;  // used by the load cell
  Node node = Node::Drive;
  std::uint16_t error_code = 0;
  std::uint8_t error_register = 0;
  std::uint8_t detail[5] = {0, 0, 0, 0, 0};
};

// Decoded SocketCAN error frame (CAN_ERR_FLAG set, linux/can/error.h).
struct ErrorFrame {
  bool bus_off = false;
  bool error_passive = false;
  bool rx_overflow = false;
  bool tx_timeout = false;
  bool other = false;  // any other error class
};

can_frame encode(const Sync& m) noexcept;
can_frame encode(const Heartbeat& m) noexcept;
can_frame encode(const Emergency& m) noexcept;

bool decode(const can_frame& f, Sync& out) noexcept;
bool decode(const can_frame& f, Heartbeat& out) noexcept;   // any node's heartbeat
bool decode(const can_frame& f, Emergency& out) noexcept;   // any node's EMCY
bool decode(const can_frame& f, ErrorFrame& out) noexcept;  // only frames with CAN_ERR_FLAG

}  // namespace heave::can
