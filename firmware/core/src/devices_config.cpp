// rig.toml's [devices.*] tables (docs/can.md, "Configuration").
#include "heave/rig/devices_config.hpp"

#include <charconv>
#include <set>
#include <string>

#include "heave/canopen/cia402.hpp"
#include "heave/canopen/cia404_406.hpp"
#include "heave/common/error.hpp"
#include "heave/config/toml_section.hpp"

namespace heave::rig {

namespace co = heave::canopen;
using heave::config::TomlSection;

namespace {

// The SocketCAN receive filters pass node ids 0..7 only (common/src/can_bus_socketcan.cpp).
constexpr std::int64_t kMaxNodeId = 7;

co::PdoMap map_of(std::initializer_list<co::PdoEntry> entries) {
  co::PdoMap m;
  for (const co::PdoEntry& e : entries) m.push(e);
  return m;
}

constexpr co::PdoEntry kPosition{0x6004, 0, 32}, kAlarms{0x6503, 0, 16};
constexpr co::PdoEntry kProcessValue{0x9130, 1, 32}, kAiStatus{0x6150, 1, 8};
constexpr co::PdoEntry kStatusword{co::cia402::kStatusword, 0, 16},
    kTorqueActual{co::cia402::kTorqueActualValue, 0, 16}, kCurrentActual{co::cia402::kCurrentActualValue, 0, 16},
    kErrorCode{co::cia402::kErrorCode, 0, 16}, kPositionActual{co::cia402::kPositionActualValue, 0, 32},
    kVelocityActual{co::cia402::kVelocityActualValue, 0, 32}, kControlword{co::cia402::kControlword, 0, 16},
    kTargetTorque{co::cia402::kTargetTorque, 0, 16};

std::uint32_t parse_u32(std::string_view t, std::string_view where, int base) {
  std::uint32_t v = 0;
  const auto [p, ec] = std::from_chars(t.data(), t.data() + t.size(), v, base);
  if (ec != std::errc{} || p != t.data() + t.size())
    throw ConfigError(std::string(where) + ": '" + std::string(t) + "' is not a hexadecimal number");
  return v;
}

void read_u32(TomlSection& s, std::string_view key, std::uint32_t& dst) {
  std::int64_t v = dst;
  s.integer(key, v);
  if (v < 0 || v > 0xFFFFFFFFll) s.fail(key, "must be 0 .. 0xFFFFFFFF (got " + std::to_string(v) + ")");
  dst = static_cast<std::uint32_t>(v);
}

co::PdoMap read_map(TomlSection& s, std::string_view key, const co::PdoMap& fallback) {
  s.also(key);
  const toml::table* t = s.table();
  const toml::node* n = t != nullptr ? t->get(key) : nullptr;
  if (n == nullptr) return fallback;
  const toml::array* a = n->as_array();
  if (a == nullptr || a->size() > co::kMaxPdoEntries)
    s.fail(key, "must be an array of at most 8 \"INDEX:SUB:BITS\" strings, e.g. [\"6004:00:32\"]");
  co::PdoMap m;
  for (const toml::node& e : *a) {
    const auto* str = e.as_string();
    if (str == nullptr) s.fail(key, "must hold strings \"INDEX:SUB:BITS\" (hexadecimal index and subindex)");
    m.push(parse_pdo_entry(str->get(), s.where(key)));
  }
  if (m.dlc() < 0) s.fail(key, "must map 8-, 16- or 32-bit objects of at most 64 bits in all");
  return m;
}

void read_device(const toml::table& devices, std::string_view name, std::string_view src, DeviceConfig& d) {
  TomlSection s(devices, std::string(name), src);
  s.integer("node_id", d.node_id, 1, kMaxNodeId);
  read_u32(s, "device_type", d.device_type);
  read_u32(s, "vendor_id", d.vendor_id);
  read_u32(s, "product_code", d.product_code);
  s.integer("heartbeat_ms", d.heartbeat_ms, 1, 65535);
  read_u32(s, "resolution", d.resolution);
  d.tpdo[0] = read_map(s, "tpdo1", d.tpdo[0]);
  d.tpdo[1] = read_map(s, "tpdo2", d.tpdo[1]);
  d.rpdo = read_map(s, "rpdo1", d.rpdo);
  s.reject_unknown();
}

bool maps(const DeviceConfig& d, co::PdoEntry e) {
  for (const co::PdoMap& m : d.tpdo)
    for (std::uint8_t i = 0; i < m.count; ++i)
      if (m.entries[i] == e) return true;
  return false;
}

}  // namespace

DevicesConfig::DevicesConfig() {
  linear = {1, 0x00030196, kEmulatedVendorId, 1, 100, 1000, {map_of({kPosition, kAlarms}), {}}, {}};
  rotary = {2, 0x00020196, kEmulatedVendorId, 2, 100, 5000, {map_of({kPosition, kAlarms}), {}}, {}};
  loadcell = {3, 0x00000194, kEmulatedVendorId, 3, 100, 0, {map_of({kProcessValue, kAiStatus}), {}}, {}};
  drive = {
      4,
      0x00020192,
      kEmulatedVendorId,
      4,
      100,
      0,
      {map_of({kStatusword, kTorqueActual, kCurrentActual, kErrorCode}), map_of({kPositionActual, kVelocityActual})},
      map_of({kControlword, kTargetTorque})};
}

co::PdoEntry parse_pdo_entry(std::string_view text, std::string_view where) {
  const auto c1 = text.find(':'), c2 = text.rfind(':');
  if (c1 == std::string_view::npos || c1 == c2)
    throw ConfigError(
        std::string(where) + ": '" + std::string(text) +
        "' is not \"INDEX:SUB:BITS\" (hexadecimal index and subindex, bits 8/16/32), e.g. \"6004:00:32\"");
  const std::uint32_t index = parse_u32(text.substr(0, c1), where, 16);
  const std::uint32_t sub = parse_u32(text.substr(c1 + 1, c2 - c1 - 1), where, 16);
  const std::uint32_t bits = parse_u32(text.substr(c2 + 1), where, 10);
  if (index > 0xFFFF || sub > 0xFF || (bits != 8 && bits != 16 && bits != 32))
    throw ConfigError(std::string(where) + ": '" + std::string(text) +
                      "' is out of range (index <= FFFF, subindex <= FF, bits 8, 16 or 32)");
  return co::PdoEntry{static_cast<std::uint16_t>(index), static_cast<std::uint8_t>(sub),
                      static_cast<std::uint8_t>(bits)};
}

void read_devices(const toml::table& root, std::string_view src, DevicesConfig& out) {
  TomlSection top(root, "devices", src);
  top.integer("rated_torque_mNm", out.rated_torque_mNm, 1, 1000000);
  top.integer("rated_current_mA", out.rated_current_mA, 1, 1000000);
  top.real("sdo_timeout_s", out.sdo_timeout_s, 0.001, 10.0);
  top.real("boot_retry_s", out.boot_retry_s, 0.01, 60.0);
  top.also("linear").also("rotary").also("loadcell").also("drive");
  top.reject_unknown();
  if (!top.present()) return;
  read_device(*top.table(), "linear", src, out.linear);
  read_device(*top.table(), "rotary", src, out.rotary);
  read_device(*top.table(), "loadcell", src, out.loadcell);
  read_device(*top.table(), "drive", src, out.drive);
}

void validate_devices(const DevicesConfig& d, double torque_limit_Nm) {
  std::set<std::int32_t> ids{d.linear.node_id, d.rotary.node_id, d.loadcell.node_id, d.drive.node_id};
  if (ids.size() != 4) throw ConfigError("devices: the four node_id values must differ");
  const auto need = [](const DeviceConfig& dev, co::PdoEntry e, std::string_view name, std::string_view what) {
    if (!maps(dev, e))
      throw ConfigError("devices." + std::string(name) + ": a TPDO must map " + std::string(what) +
                        " (the rig reads it every tick)");
  };
  need(d.linear, kPosition, "linear", "\"6004:00:32\" (position value)");
  need(d.rotary, kPosition, "rotary", "\"6004:00:32\" (position value)");
  need(d.loadcell, kProcessValue, "loadcell", "\"9130:01:32\" (AI process value)");
  need(d.drive, kStatusword, "drive", "\"6041:00:16\" (statusword)");
  if (!d.drive.rpdo.locate(kControlword.index, 0) || !d.drive.rpdo.locate(kTargetTorque.index, 0) ||
      d.drive.rpdo.locate(kControlword.index, 0)->bytes != 2 || d.drive.rpdo.locate(kTargetTorque.index, 0)->bytes != 2)
    throw ConfigError("devices.drive.rpdo1 must map \"6040:00:16\" (controlword) and \"6071:00:16\" (target torque)");
  const double max_Nm = 32.767 * d.rated_torque_mNm;  // int16 per mille of 6076h [mN m] -> N m
  if (torque_limit_Nm > max_Nm * 1e-3 + 1e-12)
    throw ConfigError(
        "control.torque_limit_Nm = " + heave::config::format_number(torque_limit_Nm) +
        " exceeds what the drive's target torque can carry (32767 per mille of devices.rated_torque_mNm = " +
        heave::config::format_number(max_Nm * 1e-3) + " N m)");
}

}  // namespace heave::rig
