// An emulated CANopen device (docs/can.md, "Process data"; the rules in the header).
#include "heave/canopen/slave.hpp"

#include <cstring>

#include "heave/canopen/cia404_406.hpp"
#include "heave/canopen/cob_id.hpp"

namespace heave::canopen {

namespace {
constexpr std::uint32_t kPdoInvalid = 0x80000000u;
}

Slave::Slave(std::uint8_t node, const Identity& identity) noexcept
    : node_(node), identity_(identity), od_(entries_), server_(node, od_) {
  server_.on_download(&Slave::on_download, this);
  add(od_entry(0x1000, 0, Access::ReadOnly, identity_.device_type));
  add(od_entry(0x1001, 0, Access::ReadOnly, error_register_));
  add(od_entry(0x1017, 0, Access::ReadWrite, heartbeat_ms_));
  add(od_entry(0x1018, 0, Access::ReadOnly, identity_count_));
  add(od_entry(0x1018, 1, Access::ReadOnly, identity_.vendor_id));
  add(od_entry(0x1018, 2, Access::ReadOnly, identity_.product_code));
  add(od_entry(0x1018, 3, Access::ReadOnly, identity_.revision));
  add(od_entry(0x1018, 4, Access::ReadOnly, identity_.serial));
  for (int n = 0; n < kTpdos; ++n) {
    Pdo& p = tpdo_[static_cast<std::size_t>(n)];
    p.comm_index = static_cast<std::uint16_t>(cia301::kTpdoCommunicationBase + n);
    p.map_index = static_cast<std::uint16_t>(cia301::kTpdoMappingBase + n);
    p.cob_id = kPdoInvalid | tpdo_id(n + 1, node);
    add_pdo_objects(p);
  }
  rpdo_.comm_index = cia301::kRpdoCommunicationBase;
  rpdo_.map_index = cia301::kRpdoMappingBase;
  rpdo_.cob_id = kPdoInvalid | rpdo_id(1, node);
  add_pdo_objects(rpdo_);
}

void Slave::add_pdo_objects(Pdo& p) noexcept {
  add(od_entry(p.comm_index, 0, Access::ReadOnly, p.highest_sub));
  add(od_entry(p.comm_index, cia301::kPdoCobIdSub, Access::ReadWrite, p.cob_id));
  add(od_entry(p.comm_index, cia301::kPdoTransmissionTypeSub, Access::ReadWrite, p.transmission));
  add(od_entry(p.map_index, 0, Access::ReadWrite, p.count));
  for (std::size_t i = 0; i < kMaxPdoEntries; ++i)
    add(od_entry(p.map_index, static_cast<std::uint8_t>(i + 1), Access::ReadWrite, p.raw[i]));
}

bool Slave::add(const OdEntry& entry) noexcept {
  if (n_entries_ == entries_.size()) return false;
  entries_[n_entries_++] = entry;
  return true;
}

void Slave::set_default_tpdo(int n, const PdoMap& map, bool valid) noexcept {
  if (n < 1 || n > kTpdos) return;
  tpdo_[static_cast<std::size_t>(n - 1)].default_map = map;
  tpdo_[static_cast<std::size_t>(n - 1)].default_valid = valid;
}

void Slave::set_default_rpdo(const PdoMap& map, bool valid) noexcept {
  rpdo_.default_map = map;
  rpdo_.default_valid = valid;
}

void Slave::restore(Pdo& p) noexcept {
  p.map = p.default_map;
  p.count = p.default_map.count;
  for (std::size_t i = 0; i < kMaxPdoEntries; ++i) p.raw[i] = mapping_value(p.default_map.entries[i]);
  p.cob_id = (p.cob_id & 0x7FFu) | (p.default_valid ? 0u : kPdoInvalid);
  p.transmission = 1;
}

void Slave::reset_communication(std::int64_t now_us, SlaveOutbox& out) noexcept {
  for (Pdo& p : tpdo_) restore(p);
  restore(rpdo_);
  heartbeat_ms_ = default_heartbeat_ms_;
  state_ = NmtState::PreOperational;
  ++resets_;
  next_heartbeat_us_ = now_us + std::int64_t{heartbeat_ms_} * 1000;
  out.push(make_heartbeat(node_, NmtState::BootUp));
}

void Slave::power_on(std::int64_t now_us, SlaveOutbox& out) noexcept {
  powered_ = true;
  reset_communication(now_us, out);
}

void Slave::refuse_sdo(std::uint16_t index, std::uint8_t subindex, std::uint32_t code) noexcept {
  refuse_index_ = index;
  refuse_sub_ = subindex;
  refuse_code_ = code;
}

bool Slave::refused(const can_frame& f, SlaveOutbox& out) noexcept {
  if (refuse_code_ == 0 || f.len != sdo_frame::kDlc) return false;
  const std::uint8_t cs = sdo_frame::specifier(f.data[0]);
  if (cs != sdo_frame::kCcsInitDownload && cs != sdo_frame::kCcsInitUpload) return false;
  const std::uint16_t index = sdo_frame::index_of(f.data);
  if (index != refuse_index_ || (refuse_sub_ != 0xFF && f.data[3] != refuse_sub_)) return false;
  out.push(sdo_frame::make_abort(sdo_tx_id(node_), index, f.data[3], refuse_code_));
  return true;
}

Slave::Pdo* Slave::pdo_of(std::uint16_t index) noexcept {
  for (Pdo& p : tpdo_)
    if (index == p.comm_index || index == p.map_index) return &p;
  if (index == rpdo_.comm_index || index == rpdo_.map_index) return &rpdo_;
  return nullptr;
}

std::uint32_t Slave::check_mapping(const Pdo& p, bool transmit) noexcept {
  if (p.count > kMaxPdoEntries) return sdo_abort::kPdoLengthExceeded;
  int bits = 0;
  for (std::uint8_t i = 0; i < p.count; ++i) {
    const PdoEntry e = mapping_entry(p.raw[i]);
    const OdEntry* o = od_.find(e.index, e.subindex);
    if (o == nullptr || (e.bits != 8 && e.bits != 16 && e.bits != 32) || e.bits / 8 > o->size ||
        (transmit ? !o->readable() : !o->writable()))
      return sdo_abort::kNotMappable;
    bits += e.bits;
  }
  return bits > kMaxPdoBits ? sdo_abort::kPdoLengthExceeded : 0;
}

std::uint32_t Slave::on_download(void* self, const OdEntry& e) noexcept {
  return static_cast<Slave*>(self)->check_download(e);
}

// The SDO server has written the value already; a refusal makes it put the old bytes back.
std::uint32_t Slave::check_download(const OdEntry& e) noexcept {
  Pdo* p = pdo_of(e.index);
  if (p == nullptr) return app_hook_ != nullptr && e.index >= 0x2000 ? app_hook_(app_context_, e) : 0;
  if (state_ != NmtState::PreOperational) return sdo_abort::kDeviceState;
  const bool transmit = p != &rpdo_;
  if (e.index == p->comm_index && e.subindex == cia301::kPdoCobIdSub) {
    if (!p->valid()) return 0;  // made invalid: always allowed
    if (const std::uint32_t code = check_mapping(*p, transmit); code != 0) return code;
    p->map = PdoMap{};
    for (std::uint8_t i = 0; i < p->count; ++i) p->map.push(mapping_entry(p->raw[i]));
    return 0;
  }
  if (e.index == p->map_index) {
    // CiA 301: the mapping is written with the PDO invalid, and the entries with subindex 0 = 0.
    const bool entry_write = e.subindex != 0;
    if (p->valid() || (entry_write && p->count != 0)) return sdo_abort::kParameterIncompatible;
    if (!entry_write) return check_mapping(*p, transmit);
  }
  return 0;
}

void Slave::unpack_rpdo(const can_frame& f) noexcept {
  if (static_cast<int>(f.len) != rpdo_.map.dlc()) return;  // CiA 301: a short RPDO is not processed
  std::size_t offset = 0;
  for (std::uint8_t i = 0; i < rpdo_.map.count; ++i) {
    const PdoEntry& e = rpdo_.map.entries[i];
    if (OdEntry* o = od_.find(e.index, e.subindex); o != nullptr)
      std::memcpy(o->storage.data(), f.data + offset, e.bits / 8);
    offset += e.bits / 8;
  }
  ++rpdos_received_;
}

void Slave::on_frame(const can_frame& f, std::int64_t now_us, SlaveOutbox& out) noexcept {
  if (!powered_ || (f.can_id & (CAN_EFF_FLAG | CAN_RTR_FLAG | CAN_ERR_FLAG)) != 0) return;
  const canid_t id = f.can_id & CAN_SFF_MASK;
  if (id == kNmtId) {
    const auto req = parse_nmt(f);
    if (!req || (req->node != 0 && req->node != node_)) return;
    switch (req->command) {
      case NmtCommand::Start:
        state_ = NmtState::Operational;
        break;
      case NmtCommand::Stop:
        state_ = NmtState::Stopped;
        break;
      case NmtCommand::EnterPreOperational:
        state_ = NmtState::PreOperational;
        break;
      case NmtCommand::ResetNode:
      case NmtCommand::ResetCommunication:
        reset_communication(now_us, out);
        break;
    }
    return;
  }
  if (id == sdo_rx_id(node_) && state_ != NmtState::Stopped) {
    if (refused(f, out)) return;
    can_frame answer{};
    if (server_.on_frame(f, now_us, answer)) out.push(answer);
    return;
  }
  if (state_ == NmtState::Operational && rpdo_.valid() && id == (rpdo_.cob_id & 0x7FFu)) unpack_rpdo(f);
}

void Slave::on_sync(SlaveOutbox& out) noexcept {
  if (state_ != NmtState::Operational) return;
  for (const Pdo& p : tpdo_) {
    if (!p.valid() || p.transmission == 0 || p.transmission > 240) continue;
    can_frame f{};
    f.can_id = p.cob_id & 0x7FFu;
    std::size_t offset = 0;
    for (std::uint8_t i = 0; i < p.map.count; ++i) {
      const PdoEntry& e = p.map.entries[i];
      if (const OdEntry* o = od_.find(e.index, e.subindex); o != nullptr)
        std::memcpy(f.data + offset, o->storage.data(), e.bits / 8);
      offset += e.bits / 8;
    }
    f.len = static_cast<std::uint8_t>(offset);
    out.push(f);
  }
}

void Slave::poll(std::int64_t now_us, SlaveOutbox& out) noexcept {
  if (!powered_ || heartbeat_stopped_ || heartbeat_ms_ == 0 || now_us < next_heartbeat_us_) return;
  out.push(make_heartbeat(node_, state_));
  next_heartbeat_us_ = now_us + std::int64_t{heartbeat_ms_} * 1000;
}

}  // namespace heave::canopen
