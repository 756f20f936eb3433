// PDO mapping arithmetic (docs/can.md, "Process data").
#include "heave/canopen/pdo.hpp"

namespace heave::canopen {

int PdoMap::dlc() const noexcept {
  int n = 0;
  for (std::uint8_t i = 0; i < count; ++i) {
    const std::uint8_t b = entries[i].bits;
    if (b != 8 && b != 16 && b != 32) return -1;
    n += b;
  }
  return n <= kMaxPdoBits ? n / 8 : -1;
}

std::optional<PdoField> PdoMap::locate(std::uint16_t index, std::uint8_t subindex) const noexcept {
  int offset = 0;
  for (std::uint8_t i = 0; i < count; ++i) {
    const PdoEntry& e = entries[i];
    if (e.index == index && e.subindex == subindex)
      return PdoField{static_cast<std::uint8_t>(offset / 8), static_cast<std::uint8_t>(e.bits / 8)};
    offset += e.bits;
  }
  return std::nullopt;
}

bool operator==(const PdoMap& a, const PdoMap& b) noexcept {
  if (a.count != b.count) return false;
  for (std::uint8_t i = 0; i < a.count; ++i)
    if (!(a.entries[i] == b.entries[i])) return false;
  return true;
}

std::uint32_t field_u32(const can_frame& f, PdoField field) noexcept {
  std::uint32_t v = 0;
  for (std::uint8_t i = 0; i < field.bytes && field.byte_offset + i < CAN_MAX_DLEN; ++i)
    v |= std::uint32_t{f.data[field.byte_offset + i]} << (8 * i);
  return v;
}

std::int32_t field_i32(const can_frame& f, PdoField field) noexcept {
  const std::uint32_t v = field_u32(f, field);
  if (field.bytes == 0 || field.bytes >= 4) return static_cast<std::int32_t>(v);
  const unsigned shift = 32u - 8u * field.bytes;
  return static_cast<std::int32_t>(v << shift) >> shift;
}

void put_field(can_frame& f, PdoField field, std::uint32_t v) noexcept {
  for (std::uint8_t i = 0; i < field.bytes && field.byte_offset + i < CAN_MAX_DLEN; ++i)
    f.data[field.byte_offset + i] = static_cast<std::uint8_t>(v >> (8 * i));
}

}  // namespace heave::canopen
