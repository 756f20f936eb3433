// The rig <-> device CAN protocol of docs/design.md §3.4: classic CAN 2.0A, 1 Mbit/s, little-endian
// payloads, CANopen-style ids (SYNC 0x080, EMCY 0x080+node, TPDO1 0x180+node, RPDO1 0x200+node,
// heartbeat 0x700+node). docs/can.md and common/heave.dbc document the same layout for
// candump/cantools. Every decoder checks id and DLC exactly and returns false on any mismatch.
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
constexpr canid_t kDriveCommandId = rpdo_id(Node::Drive);  // 0x204

// Scalings fixed by the protocol (the devices' own units; the encoders' resolutions are in
// heave/common/rig_spec.hpp).
constexpr double kTorqueLsbNm = 1.0e-4;                        // drive torque setpoint [N m/LSB], motor side
constexpr double kCurrentLsbA = 1.0e-3;                        // drive current [A/LSB]
constexpr std::int32_t kLoadCellAdcFullScale = (1 << 23) - 1;  // 24-bit signed ADC [counts]

// SYNC, DLC 1: the rig's tick counter (wraps at 256). Devices sample on SYNC and answer once.
struct Sync {
  std::uint8_t counter = 0;
};

// 0x181, DLC 6: linear encoder position.
struct LinearEncoderPdo {
  static constexpr std::uint8_t kSignalError = 0x01;  // read head lost the scale
  std::int32_t counts = 0;
  std::uint8_t counter = 0;  // SYNC counter echoed
  std::uint8_t status = 0;
};

// 0x182, DLC 6: rotary encoder accumulated counts (x4 quadrature).
struct RotaryEncoderPdo {
  static constexpr std::uint8_t kIndexSeen = 0x01;  // index pulse passed since the last SYNC
  static constexpr std::uint8_t kSignalError = 0x02;
  std::int32_t counts = 0;
  std::uint8_t counter = 0;
  std::uint8_t flags = 0;
};

// 0x183, DLC 6: load-cell ADC, raw signed counts (the rig tares and scales).
struct LoadCellPdo {
  static constexpr std::uint8_t kOverRange = 0x01;
  std::int32_t raw = 0;
  std::uint8_t counter = 0;
  std::uint8_t flags = 0;
};

// 0x184, DLC 6: drive status.
struct DrivePdo {
  static constexpr std::uint8_t kEnabled = 0x01;
  static constexpr std::uint8_t kFault = 0x02;
  static constexpr std::uint8_t kCurrentLimit = 0x04;
  std::int16_t current_mA = 0;
  std::uint8_t counter = 0;
  std::uint8_t status = 0;
  std::uint16_t fault_code = 0;  // drive's own code, 0 when none
};

// 0x204, DLC 4: torque setpoint from the rig.
struct DriveCommand {
  std::int16_t torque_lsb = 0;  // motor-shaft torque in kTorqueLsbNm units
  std::uint8_t enable = 0;      // 1 = power stage on
  std::uint8_t counter = 0;     // SYNC counter of the tick that computed it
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
can_frame encode(const LinearEncoderPdo& m) noexcept;
can_frame encode(const RotaryEncoderPdo& m) noexcept;
can_frame encode(const LoadCellPdo& m) noexcept;
can_frame encode(const DrivePdo& m) noexcept;
can_frame encode(const DriveCommand& m) noexcept;
can_frame encode(const Heartbeat& m) noexcept;
can_frame encode(const Emergency& m) noexcept;

bool decode(const can_frame& f, Sync& out) noexcept;
bool decode(const can_frame& f, LinearEncoderPdo& out) noexcept;
bool decode(const can_frame& f, RotaryEncoderPdo& out) noexcept;
bool decode(const can_frame& f, LoadCellPdo& out) noexcept;
bool decode(const can_frame& f, DrivePdo& out) noexcept;
bool decode(const can_frame& f, DriveCommand& out) noexcept;
bool decode(const can_frame& f, Heartbeat& out) noexcept;   // any node's heartbeat
bool decode(const can_frame& f, Emergency& out) noexcept;   // any node's EMCY
bool decode(const can_frame& f, ErrorFrame& out) noexcept;  // only frames with CAN_ERR_FLAG

// Torque [N m] <-> setpoint LSBs, saturating at the int16 range; non-finite maps to 0.
std::int16_t torque_to_lsb(double torque_Nm) noexcept;
double lsb_to_torque(std::int16_t lsb) noexcept;

}  // namespace heave::can
