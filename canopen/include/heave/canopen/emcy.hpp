// CiA 301 emergency objects (EMCY, 0x080 + node, DLC 8): the error code (16 bit), the error
// register (object 1001h) and five manufacturer-specific bytes, decoded to names: the code's class
// from CiA 301's table of error code ranges (and the communication codes 81xxh/82xxh it names one
// by one), the register's bits (docs/can.md, "CANopen library").
#pragma once

#include <linux/can.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string_view>

namespace heave::canopen {

namespace error_register {  // object 1001h's bits
constexpr std::uint8_t kGeneric = 0x01, kCurrent = 0x02, kVoltage = 0x04, kTemperature = 0x08, kCommunication = 0x10,
                       kDeviceProfile = 0x20, kReserved = 0x40, kManufacturer = 0x80;
}

struct Emcy {
  std::uint8_t node = 0;
  std::uint16_t error_code = 0;  // 0000h: error reset (or no error)
  std::uint8_t error_register = 0;
  std::array<std::uint8_t, 5> manufacturer{};
};

can_frame make_emcy(const Emcy& e) noexcept;
std::optional<Emcy> parse_emcy(const can_frame& f) noexcept;

// The class of an error code ("current, device output side"); the most specific CiA 301 names.
std::string_view emcy_class_name(std::uint16_t error_code) noexcept;
// The name of one register bit (bit 0..7).
std::string_view error_register_bit_name(int bit) noexcept;
// The names of the register's set bits joined by ", " into buf (no allocation); "none" for 0.
// Returns the text, truncated to the buffer.
std::string_view error_register_names(std::uint8_t reg, char* buf, std::size_t cap) noexcept;

}  // namespace heave::canopen
