// The SDO abort texts and frame helpers shared by the client and the server (CiA 301 §7.2.4).
#include "heave/canopen/object_dictionary.hpp"
#include "heave/canopen/sdo.hpp"

namespace heave::canopen {

std::string_view sdo_abort_text(std::uint32_t code) noexcept {
  switch (code) {
    case 0x05030000:
      return "Toggle bit not alternated";
    case 0x05040000:
      return "SDO protocol timed out";
    case 0x05040001:
      return "Client/server command specifier not valid or unknown";
    case 0x05040002:
      return "Invalid block size";
    case 0x05040003:
      return "Invalid sequence number";
    case 0x05040004:
      return "CRC error";
    case 0x05040005:
      return "Out of memory";
    case 0x06010000:
      return "Unsupported access to an object";
    case 0x06010001:
      return "Attempt to read a write only object";
    case 0x06010002:
      return "Attempt to write a read only object";
    case 0x06020000:
      return "Object does not exist in the object dictionary";
    case 0x06040041:
      return "Object cannot be mapped to the PDO";
    case 0x06040042:
      return "The number and length of the objects to be mapped would exceed PDO length";
    case 0x06040043:
      return "General parameter incompatibility reason";
    case 0x06040047:
      return "General internal incompatibility in the device";
    case 0x06060000:
      return "Access failed due to a hardware error";
    case 0x06070010:
      return "Data type does not match, length of service parameter does not match";
    case 0x06070012:
      return "Data type does not match, length of service parameter too high";
    case 0x06070013:
      return "Data type does not match, length of service parameter too low";
    case 0x06090011:
      return "Sub-index does not exist";
    case 0x06090030:
      return "Invalid value for parameter (download only)";
    case 0x06090031:
      return "Value of parameter written too high (download only)";
    case 0x06090032:
      return "Value of parameter written too low (download only)";
    case 0x06090036:
      return "Maximum value is less than minimum value";
    case 0x060A0023:
      return "Resource not available: SDO connection";
    case 0x08000000:
      return "General error";
    case 0x08000020:
      return "Data cannot be transferred or stored to the application";
    case 0x08000021:
      return "Data cannot be transferred or stored to the application because of local control";
    case 0x08000022:
      return "Data cannot be transferred or stored to the application because of the present device state";
    case 0x08000023:
      return "Object dictionary dynamic generation fails or no object dictionary is present";
    case 0x08000024:
      return "No data available";
    default:
      return "unknown SDO abort code";
  }
}

OdEntry* ObjectDictionary::find(std::uint16_t index, std::uint8_t subindex) noexcept {
  return const_cast<OdEntry*>(static_cast<const ObjectDictionary*>(this)->find(index, subindex));
}

const OdEntry* ObjectDictionary::find(std::uint16_t index, std::uint8_t subindex) const noexcept {
  for (const OdEntry& e : entries_)
    if (e.index == index && e.subindex == subindex) return &e;
  return nullptr;
}

bool ObjectDictionary::has_index(std::uint16_t index) const noexcept {
  for (const OdEntry& e : entries_)
    if (e.index == index) return true;
  return false;
}

namespace sdo_frame {

can_frame make(canid_t id, std::uint8_t byte0, std::uint16_t index, std::uint8_t subindex) noexcept {
  can_frame f{};
  f.can_id = id;
  f.can_dlc = kDlc;
  f.data[0] = byte0;
  f.data[1] = static_cast<std::uint8_t>(index & 0xFF);
  f.data[2] = static_cast<std::uint8_t>(index >> 8);
  f.data[3] = subindex;
  return f;
}

can_frame make_abort(canid_t id, std::uint16_t index, std::uint8_t subindex, std::uint32_t code) noexcept {
  can_frame f = make(id, kAbort << 5, index, subindex);
  for (int i = 0; i < 4; ++i) f.data[4 + i] = static_cast<std::uint8_t>(code >> (8 * i));
  return f;
}

std::uint16_t index_of(const std::uint8_t* d) noexcept {
  return static_cast<std::uint16_t>(d[1] | (static_cast<unsigned>(d[2]) << 8));
}

std::uint32_t u32_at(const std::uint8_t* d) noexcept {
  return static_cast<std::uint32_t>(d[0]) | (static_cast<std::uint32_t>(d[1]) << 8) |
         (static_cast<std::uint32_t>(d[2]) << 16) | (static_cast<std::uint32_t>(d[3]) << 24);
}

}  // namespace sdo_frame
}  // namespace heave::canopen
