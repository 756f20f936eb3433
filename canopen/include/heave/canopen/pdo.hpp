// CiA 301 PDO mapping (objects 1600h..1603h, 1A00h..1A03h): a PDO is the concatenation of up to
// eight mapped objects, each named by index, subindex and length in bits, packed little-endian from
// bit 0 (docs/can.md, "Process data"). The master reads a mapped object's bits out of a received
// frame (`PdoField`); a device packs its objects into a frame (heave/canopen/slave.hpp). Whole
// bytes only: every object the rig maps is 8, 16 or 32 bits long. constexpr and allocation-free.
#pragma once

#include <linux/can.h>

#include <array>
#include <cstdint>
#include <optional>

namespace heave::canopen {

constexpr std::size_t kMaxPdoEntries = 8;
constexpr int kMaxPdoBits = 64;

struct PdoEntry {
  std::uint16_t index = 0;
  std::uint8_t subindex = 0;
  std::uint8_t bits = 0;
  friend constexpr bool operator==(const PdoEntry&, const PdoEntry&) = default;
};

// The value a mapping object's subindex 1..8 holds: index << 16 | subindex << 8 | length.
constexpr std::uint32_t mapping_value(PdoEntry e) {
  return (std::uint32_t{e.index} << 16) | (std::uint32_t{e.subindex} << 8) | e.bits;
}
constexpr PdoEntry mapping_entry(std::uint32_t v) {
  return PdoEntry{static_cast<std::uint16_t>(v >> 16), static_cast<std::uint8_t>(v >> 8), static_cast<std::uint8_t>(v)};
}

// Where a mapped object sits in a PDO.
struct PdoField {
  std::uint8_t byte_offset = 0;
  std::uint8_t bytes = 0;  // 1, 2 or 4
};

struct PdoMap {
  std::array<PdoEntry, kMaxPdoEntries> entries{};
  std::uint8_t count = 0;

  bool push(PdoEntry e) noexcept {
    if (count >= kMaxPdoEntries) return false;
    entries[count++] = e;
    return true;
  }
  // Total length in bits.
  int bits() const noexcept {
    int n = 0;
    for (std::uint8_t i = 0; i < count; ++i) n += entries[i].bits;
    return n;
  }
  // The frame's DLC, or -1 when the mapping is not whole bytes of 8/16/32-bit objects within 64 bits.
  int dlc() const noexcept;
  // The field of (index, subindex), nullopt when it is not mapped.
  std::optional<PdoField> locate(std::uint16_t index, std::uint8_t subindex) const noexcept;
  friend bool operator==(const PdoMap& a, const PdoMap& b) noexcept;
};

// The field's bytes of a frame as an unsigned value (little-endian); the caller checked the DLC.
std::uint32_t field_u32(const can_frame& f, PdoField field) noexcept;
// The same, sign-extended from the field's width.
std::int32_t field_i32(const can_frame& f, PdoField field) noexcept;
// Writes the low `field.bytes` bytes of v at the field (RPDOs the master sends).
void put_field(can_frame& f, PdoField field, std::uint32_t v) noexcept;

}  // namespace heave::canopen
