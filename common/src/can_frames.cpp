#include "heave/common/can_frames.hpp"

#include <linux/can/error.h>

#include <cmath>
#include <cstring>

namespace heave::can {
namespace {

can_frame make(canid_t id, std::uint8_t dlc) noexcept {
  can_frame f;
  std::memset(&f, 0, sizeof f);
  f.can_id = id;
  f.can_dlc = dlc;
  return f;
}

void put_u16(std::uint8_t* p, std::uint16_t v) noexcept {
  p[0] = std::uint8_t(v);
  p[1] = std::uint8_t(v >> 8);
}
void put_i32(std::uint8_t* p, std::int32_t s) noexcept {
  const auto v = static_cast<std::uint32_t>(s);
  p[0] = std::uint8_t(v);
  p[1] = std::uint8_t(v >> 8);
  p[2] = std::uint8_t(v >> 16);
  p[3] = std::uint8_t(v >> 24);
}
std::uint16_t get_u16(const std::uint8_t* p) noexcept { return std::uint16_t(p[0] | (p[1] << 8)); }
std::int32_t get_i32(const std::uint8_t* p) noexcept {
  return static_cast<std::int32_t>(std::uint32_t(p[0]) | (std::uint32_t(p[1]) << 8) | (std::uint32_t(p[2]) << 16) |
                                   (std::uint32_t(p[3]) << 24));
}

// A data frame with exactly this standard id and DLC (no RTR, no error, no extended id, and no
// stray bits above the 11-bit id: fuzz_can_frames found 0x660184 passing as 0x184).
bool is(const can_frame& f, canid_t id, std::uint8_t dlc) noexcept { return f.can_id == id && f.can_dlc == dlc; }

bool known_node(std::uint32_t n) noexcept {
  return n == std::uint32_t(Node::LinearEncoder) || n == std::uint32_t(Node::RotaryEncoder) ||
         n == std::uint32_t(Node::LoadCell) || n == std::uint32_t(Node::Drive) || n == std::uint32_t(Node::Rig);
}

can_frame pdo6(Node node, std::int32_t value, std::uint8_t counter, std::uint8_t bits) noexcept {
  can_frame f = make(pdo_id(node), 6);
  put_i32(f.data, value);
  f.data[4] = counter;
  f.data[5] = bits;
  return f;
}

template <class Pdo>
bool unpdo6(const can_frame& f, Node node, Pdo& out, std::int32_t& value, std::uint8_t& bits) noexcept {
  if (!is(f, pdo_id(node), 6)) return false;
  value = get_i32(f.data);
  out.counter = f.data[4];
  bits = f.data[5];
  return true;
}

}  // namespace

can_frame encode(const Sync& m) noexcept {
  can_frame f = make(kSyncId, 1);
  f.data[0] = m.counter;
  return f;
}
can_frame encode(const LinearEncoderPdo& m) noexcept {
  return pdo6(Node::LinearEncoder, m.counts, m.counter, m.status);
}
can_frame encode(const RotaryEncoderPdo& m) noexcept { return pdo6(Node::RotaryEncoder, m.counts, m.counter, m.flags); }
can_frame encode(const LoadCellPdo& m) noexcept { return pdo6(Node::LoadCell, m.raw, m.counter, m.flags); }

can_frame encode(const DrivePdo& m) noexcept {
  can_frame f = make(pdo_id(Node::Drive), 6);
  put_u16(f.data, static_cast<std::uint16_t>(m.current_mA));
  f.data[2] = m.counter;
  f.data[3] = m.status;
  put_u16(f.data + 4, m.fault_code);
  return f;
}

can_frame encode(const DriveCommand& m) noexcept {
  can_frame f = make(kDriveCommandId, 4);
  put_u16(f.data, static_cast<std::uint16_t>(m.torque_lsb));
  f.data[2] = m.enable;
  f.data[3] = m.counter;
  return f;
}

can_frame encode(const Heartbeat& m) noexcept {
  can_frame f = make(heartbeat_id(m.node), 1);
  f.data[0] = m.state;
  return f;
}

can_frame encode(const Emergency& m) noexcept {
  can_frame f = make(emcy_id(m.node), 8);
  put_u16(f.data, m.error_code);
  f.data[2] = m.error_register;
  std::memcpy(f.data + 3, m.detail, 5);
  return f;
}

bool decode(const can_frame& f, Sync& out) noexcept {
  if (!is(f, kSyncId, 1)) return false;
  out.counter = f.data[0];
  return true;
}
bool decode(const can_frame& f, LinearEncoderPdo& out) noexcept {
  return unpdo6(f, Node::LinearEncoder, out, out.counts, out.status);
}
bool decode(const can_frame& f, RotaryEncoderPdo& out) noexcept {
  return unpdo6(f, Node::RotaryEncoder, out, out.counts, out.flags);
}
bool decode(const can_frame& f, LoadCellPdo& out) noexcept {
  return unpdo6(f, Node::LoadCell, out, out.raw, out.flags);
}

bool decode(const can_frame& f, DrivePdo& out) noexcept {
  if (!is(f, pdo_id(Node::Drive), 6)) return false;
  out.current_mA = static_cast<std::int16_t>(get_u16(f.data));
  out.counter = f.data[2];
  out.status = f.data[3];
  out.fault_code = get_u16(f.data + 4);
  return true;
}

bool decode(const can_frame& f, DriveCommand& out) noexcept {
  if (!is(f, kDriveCommandId, 4)) return false;
  out.torque_lsb = static_cast<std::int16_t>(get_u16(f.data));
  out.enable = f.data[2];
  out.counter = f.data[3];
  return out.enable <= 1;
}

bool decode(const can_frame& f, Heartbeat& out) noexcept {
  const canid_t id = f.can_id & CAN_SFF_MASK;
  if (id < 0x700 || !known_node(id - 0x700) || !is(f, id, 1)) return false;
  out.node = static_cast<Node>(id - 0x700);
  out.state = f.data[0];
  return true;
}

bool decode(const can_frame& f, Emergency& out) noexcept {
  const canid_t id = f.can_id & CAN_SFF_MASK;
  if (id <= kSyncId || id > 0x0FF || !known_node(id - 0x080) || !is(f, id, 8)) return false;
  out.node = static_cast<Node>(id - 0x080);
  out.error_code = get_u16(f.data);
  out.error_register = f.data[2];
  std::memcpy(out.detail, f.data + 3, 5);
  return true;
}

bool decode(const can_frame& f, ErrorFrame& out) noexcept {
  if ((f.can_id & CAN_ERR_FLAG) == 0 || f.can_dlc != CAN_ERR_DLC) return false;
  out = ErrorFrame{};
  const canid_t cls = f.can_id & CAN_ERR_MASK;
  out.bus_off = (cls & CAN_ERR_BUSOFF) != 0;
  out.tx_timeout = (cls & CAN_ERR_TX_TIMEOUT) != 0;
  if (cls & CAN_ERR_CRTL) {
    const std::uint8_t c = f.data[1];
    out.rx_overflow = (c & (CAN_ERR_CRTL_RX_OVERFLOW | CAN_ERR_CRTL_TX_OVERFLOW)) != 0;
    out.error_passive = (c & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)) != 0;
  }
  out.other = (cls & ~canid_t(CAN_ERR_BUSOFF | CAN_ERR_TX_TIMEOUT | CAN_ERR_CRTL)) != 0;
  return true;
}

std::int16_t torque_to_lsb(double torque_Nm) noexcept {
  if (!std::isfinite(torque_Nm)) return 0;
  const double lsb = std::round(torque_Nm / kTorqueLsbNm);
  if (lsb > 32767.0) return 32767;
  if (lsb < -32767.0) return -32767;
  return static_cast<std::int16_t>(lsb);
}

double lsb_to_torque(std::int16_t lsb) noexcept { return double(lsb) * kTorqueLsbNm; }

}  // namespace heave::can
