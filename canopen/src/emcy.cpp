#include "heave/canopen/emcy.hpp"

#include <cstring>

#include "heave/canopen/cob_id.hpp"

namespace heave::canopen {

can_frame make_emcy(const Emcy& e) noexcept {
  can_frame f{};
  f.can_id = emcy_id(e.node);
  f.can_dlc = 8;
  f.data[0] = static_cast<std::uint8_t>(e.error_code & 0xFF);
  f.data[1] = static_cast<std::uint8_t>(e.error_code >> 8);
  f.data[2] = e.error_register;
  std::memcpy(f.data + 3, e.manufacturer.data(), e.manufacturer.size());
  return f;
}

std::optional<Emcy> parse_emcy(const can_frame& f) noexcept {
  const CobId c = classify(f.can_id);
  if (c.function != Function::Emcy || f.can_dlc != 8) return std::nullopt;
  Emcy e;
  e.node = c.node;
  e.error_code = static_cast<std::uint16_t>(f.data[0] | (static_cast<unsigned>(f.data[1]) << 8));
  e.error_register = f.data[2];
  std::memcpy(e.manufacturer.data(), f.data + 3, e.manufacturer.size());
  return e;
}

namespace {

// The communication errors CiA 301 names code by code (81xxh, 82xxh).
std::string_view communication_name(std::uint16_t code) noexcept {
  switch (code) {
    case 0x8110:
      return "CAN overrun (objects lost)";
    case 0x8120:
      return "CAN in error passive mode";
    case 0x8130:
      return "life guard error or heartbeat error";
    case 0x8140:
      return "recovered from bus off";
    case 0x8150:
      return "CAN-ID collision";
    case 0x8210:
      return "PDO not processed due to length error";
    case 0x8220:
      return "PDO length exceeded";
    case 0x8230:
      return "DAM MPDO not processed, destination object not available";
    case 0x8240:
      return "unexpected SYNC data length";
    case 0x8250:
      return "RPDO timeout";
    default:
      return (code >> 8) == 0x82 ? "protocol error" : "communication";
  }
}

}  // namespace

std::string_view emcy_class_name(std::uint16_t code) noexcept {
  const unsigned hi = code >> 8;
  switch (hi) {
    case 0x00:
      return "error reset or no error";
    case 0x10:
      return "generic error";
    case 0x20:
      return "current";
    case 0x21:
      return "current, device input side";
    case 0x22:
      return "current inside the device";
    case 0x23:
      return "current, device output side";
    case 0x30:
      return "voltage";
    case 0x31:
      return "mains voltage";
    case 0x32:
      return "voltage inside the device";
    case 0x33:
      return "output voltage";
    case 0x40:
      return "temperature";
    case 0x41:
      return "ambient temperature";
    case 0x42:
      return "device temperature";
    case 0x50:
      return "device hardware";
    case 0x60:
      return "device software";
    case 0x61:
      return "internal software";
    case 0x62:
      return "user software";
    case 0x63:
      return "data set";
    case 0x70:
      return "additional modules";
    case 0x80:
      return "monitoring";
    case 0x81:
    case 0x82:
      return communication_name(code);
    case 0x90:
      return "external error";
    case 0xF0:
      return "additional functions";
    case 0xFF:
      return "device specific";
    default:
      break;
  }
  switch (hi >> 4) {  // a subclass CiA 301 leaves open: name the class
    case 0x2:
      return "current";
    case 0x3:
      return "voltage";
    case 0x4:
      return "temperature";
    case 0x6:
      return "device software";
    case 0x8:
      return "monitoring";
    default:
      return "reserved error code";
  }
}

std::string_view error_register_bit_name(int bit) noexcept {
  constexpr std::string_view kNames[8] = {"generic error",
                                          "current",
                                          "voltage",
                                          "temperature",
                                          "communication error",
                                          "device profile specific",
                                          "reserved",
                                          "manufacturer specific"};
  return bit >= 0 && bit < 8 ? kNames[bit] : "no such bit";
}

std::string_view error_register_names(std::uint8_t reg, char* buf, std::size_t cap) noexcept {
  if (cap == 0) return {};
  std::size_t n = 0;
  auto put = [&](std::string_view s) {
    const std::size_t k = s.size() < cap - n ? s.size() : cap - n;
    std::memcpy(buf + n, s.data(), k);
    n += k;
  };
  if (reg == 0) put("none");
  for (int bit = 0; bit < 8; ++bit) {
    if ((reg & (1u << bit)) == 0) continue;
    if (n > 0) put(", ");
    put(error_register_bit_name(bit));
  }
  return {buf, n};
}

}  // namespace heave::canopen
