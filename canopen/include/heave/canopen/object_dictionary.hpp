// An object dictionary over storage the caller owns (CiA 301 §7.4): a table of (index, subindex)
// entries, each a span of bytes with its access and its present size. The SDO server reads and
// writes it; emulated devices keep one as a static table. No allocation: the table and the bytes
// are the caller's, typically std::arrays beside the dictionary.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <optional>
#include <span>
#include <type_traits>

namespace heave::canopen {

enum class Access : std::uint8_t { ReadOnly, WriteOnly, ReadWrite };

struct OdEntry {
  std::uint16_t index = 0;
  std::uint8_t subindex = 0;
  Access access = Access::ReadWrite;
  std::span<std::uint8_t> storage;  // the capacity
  std::size_t size = 0;             // the value's present length, <= storage.size()
  bool variable_size = false;       // DOMAIN / VISIBLE_STRING: a download sets the size (<= capacity)

  bool readable() const noexcept { return access != Access::WriteOnly; }
  bool writable() const noexcept { return access != Access::ReadOnly; }
};

// Builds an entry over a fixed-size integer (or float) the caller owns: size = sizeof(T).
template <class T>
OdEntry od_entry(std::uint16_t index, std::uint8_t subindex, Access access, T& value) noexcept {
  static_assert(std::is_trivially_copyable_v<T>);
  return OdEntry{index, subindex, access, {reinterpret_cast<std::uint8_t*>(&value), sizeof(T)}, sizeof(T), false};
}

class ObjectDictionary {
 public:
  explicit ObjectDictionary(std::span<OdEntry> entries) noexcept : entries_(entries) {}

  OdEntry* find(std::uint16_t index, std::uint8_t subindex) noexcept;
  const OdEntry* find(std::uint16_t index, std::uint8_t subindex) const noexcept;
  bool has_index(std::uint16_t index) const noexcept;

  // Little-endian integer access (CANopen's byte order) for an entry of exactly sizeof(T) bytes.
  template <class T>
  std::optional<T> get(std::uint16_t index, std::uint8_t subindex) const noexcept {
    const OdEntry* e = find(index, subindex);
    if (e == nullptr || e->size != sizeof(T)) return std::nullopt;
    T v{};
    std::memcpy(&v, e->storage.data(), sizeof(T));  // the build targets are little-endian
    return v;
  }
  template <class T>
  bool set(std::uint16_t index, std::uint8_t subindex, T v) noexcept {
    OdEntry* e = find(index, subindex);
    if (e == nullptr || e->storage.size() < sizeof(T) || (!e->variable_size && e->size != sizeof(T))) return false;
    std::memcpy(e->storage.data(), &v, sizeof(T));
    e->size = sizeof(T);
    return true;
  }

 private:
  std::span<OdEntry> entries_;
};

}  // namespace heave::canopen
