#include "heave/common/can_frames.hpp"

#include <linux/can/error.h>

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
std::uint16_t get_u16(const std::uint8_t* p) noexcept { return std::uint16_t(p[0] | (p[1] << 8)); }
// A data frame with exactly this standard id and DLC (no RTR, no error, no extended id, and no
// stray bits above the 11-bit id: fuzz_can_frames found 0x660184 passing as 0x184).
bool is(const can_frame& f, canid_t id, std::uint8_t dlc) noexcept { return f.can_id == id && f.can_dlc == dlc; }

bool known_node(std::uint32_t n) noexcept {
  return n == std::uint32_t(Node::LinearEncoder) || n == std::uint32_t(Node::RotaryEncoder) ||
         n == std::uint32_t(Node::LoadCell) || n == std::uint32_t(Node::Drive) || n == std::uint32_t(Node::Rig);
}

}  // namespace

can_frame encode(const Sync& m) noexcept {
  can_frame f = make(kSyncId, 1);
  f.data[0] = m.counter;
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

}  // namespace heave::can
