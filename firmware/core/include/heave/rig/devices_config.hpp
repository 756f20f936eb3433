// The CANopen devices heave-rig drives, as rig.toml's [devices.*] tables name them (docs/can.md):
// node id, the identity the boot sequence checks (1000h device type, 1018h vendor and product),
// the heartbeat producer time it writes, the PDO mappings it writes and decodes by, and the
// resolutions and rated values it checks or writes. The defaults are the devices heave-sim emulates
// (sim/eds/).
#pragma once

#include <array>
#include <cstdint>
#include <string_view>

#include <toml++/toml.h>

#include "heave/canopen/pdo.hpp"

namespace heave::rig {

inline constexpr std::uint32_t kEmulatedVendorId = 0x48454156;  // "HEAV": heave-sim's devices

struct DeviceConfig {
  std::int32_t node_id = 0;
  std::uint32_t device_type = 0;  // 1000h as read must equal this (low 16 bits: the profile)
  std::uint32_t vendor_id = kEmulatedVendorId;
  std::uint32_t product_code = 0;
  std::int32_t heartbeat_ms = 100;               // 1017h written at boot [ms]
  std::uint32_t resolution = 0;                  // 6501h as read must equal this; 0 = not read (no such object)
  std::array<heave::canopen::PdoMap, 2> tpdo{};  // TPDO1, TPDO2 (count 0: not used, left invalid)
  heave::canopen::PdoMap rpdo{};                 // RPDO1 (count 0: not used)
  bool operator==(const DeviceConfig&) const = default;
};

struct DevicesConfig {
  DeviceConfig linear, rotary, loadcell, drive;
  std::int32_t rated_torque_mNm = 100;   // 6076h written at boot: 1 per mille of it = 0.1 mN m [mN m]
  std::int32_t rated_current_mA = 1000;  // 6075h written at boot: 1 per mille of it = 1 mA [mA]
  double sdo_timeout_s = 0.1;            // per SDO request/response [s]
  double boot_retry_s = 1.0;             // NMT reset communication again while a node is silent [s]
  DevicesConfig();
  bool operator==(const DevicesConfig&) const = default;
};

// Reads [devices] and [devices.linear|rotary|loadcell|drive]; throws ConfigError naming the key.
void read_devices(const toml::table& root, std::string_view source, DevicesConfig& out);
// Cross-checks (unique node ids, the objects the rig needs are mapped); throws ConfigError.
void validate_devices(const DevicesConfig& d, double torque_limit_Nm);

// "6004:00:32" -> {0x6004, 0, 32}; throws ConfigError with `where` on a bad text.
heave::canopen::PdoEntry parse_pdo_entry(std::string_view text, std::string_view where);

}  // namespace heave::rig
