// The objects of the device profiles the rig's sensors would speak (index, subindex, type), the
// ones heave-rig would read or configure over SDO or map into TPDOs (docs/can.md, "CANopen
// library"):
//   CiA 406 (encoders): the linear encoder on the carriage and the rotary encoder on the wing shaft;
//   CiA 404 (measuring devices and closed-loop controllers): the load cell's measuring amplifier,
//   its analogue input function block, channel 1.
#pragma once

#include <cstdint>

namespace heave::canopen {

struct ObjectRef {
  std::uint16_t index;
  std::uint8_t subindex;
  std::uint8_t size_bytes;  // 0 = variable (VISIBLE_STRING / DOMAIN)
};

// CiA 301 objects every device has, and the ones the boot sequence reads (identity check).
namespace cia301 {
constexpr ObjectRef kDeviceType{0x1000, 0, 4};  // low 16 bits: the profile number (402, 404, 406)
constexpr ObjectRef kErrorRegister{0x1001, 0, 1};
constexpr ObjectRef kManufacturerDeviceName{0x1008, 0, 0};
constexpr ObjectRef kProducerHeartbeatTime_ms{0x1017, 0, 2};
constexpr ObjectRef kIdentityVendorId{0x1018, 1, 4};
constexpr ObjectRef kIdentityProductCode{0x1018, 2, 4};
constexpr ObjectRef kIdentityRevision{0x1018, 3, 4};
constexpr ObjectRef kIdentitySerial{0x1018, 4, 4};
constexpr ObjectRef kConsumerHeartbeatTime{0x1016, 1, 4};  // bits 16..22 node, 0..15 time [ms]
constexpr ObjectRef kCommunicationCyclePeriod_us{0x1006, 0, 4};
constexpr std::uint16_t kRpdoCommunicationBase = 0x1400, kRpdoMappingBase = 0x1600;
constexpr std::uint16_t kTpdoCommunicationBase = 0x1800, kTpdoMappingBase = 0x1A00;
constexpr std::uint8_t kPdoCobIdSub = 1, kPdoTransmissionTypeSub = 2;
constexpr std::uint8_t kTransmissionSyncEvery = 1;  // synchronous, every SYNC
constexpr std::uint16_t device_profile(std::uint32_t device_type) { return device_type & 0xFFFF; }
}  // namespace cia301

// CiA 406: encoders.
namespace cia406 {
constexpr std::uint16_t kProfile = 406;
constexpr ObjectRef kOperatingParameters{0x6000, 0, 2};          // bit 0: code sequence (direction), bit 2: scaling
constexpr ObjectRef kMeasuringUnitsPerRevolution{0x6001, 0, 4};  // rotary: steps per turn
constexpr ObjectRef kTotalMeasuringRange{0x6002, 0, 4};
constexpr ObjectRef kPresetValue{0x6003, 0, 4};
constexpr ObjectRef kPositionValue{0x6004, 0, 4};  // the value the TPDO carries [steps]
constexpr ObjectRef kSpeedValue{0x6030, 1, 2};
constexpr ObjectRef kOperatingStatus{0x6500, 0, 2};
constexpr ObjectRef kSingleTurnResolution{0x6501, 0, 4};  // rotary: physical steps per turn; linear: step [nm]
constexpr ObjectRef kNumberOfRevolutions{0x6502, 0, 2};
constexpr ObjectRef kAlarms{0x6503, 0, 2};
constexpr ObjectRef kWarnings{0x6505, 0, 2};
constexpr ObjectRef kOffsetValue{0x6509, 0, 4};
}  // namespace cia406

// CiA 404: measuring devices; the analogue input (AI) function block, channel `ch` = subindex 1..
namespace cia404 {
constexpr std::uint16_t kProfile = 404;
constexpr ObjectRef ai_field_value(std::uint8_t ch) { return {0x6100, ch, 2}; }  // AI input FV: the ADC's raw value
constexpr ObjectRef ai_sensor_type(std::uint8_t ch) { return {0x6110, ch, 2}; }
constexpr ObjectRef ai_operating_mode(std::uint8_t ch) { return {0x6112, ch, 1}; }
constexpr ObjectRef ai_input_offset(std::uint8_t ch) { return {0x6124, ch, 4}; }
constexpr ObjectRef ai_autozero(std::uint8_t ch) { return {0x6125, ch, 4}; }            // write to tare
constexpr ObjectRef ai_scaling_factor(std::uint8_t ch) { return {0x6126, ch, 4}; }      // REAL32
constexpr ObjectRef ai_process_value_real(std::uint8_t ch) { return {0x6130, ch, 4}; }  // AI input PV, REAL32
constexpr ObjectRef ai_physical_unit(std::uint8_t ch) { return {0x6131, ch, 4}; }
constexpr ObjectRef ai_decimal_digits(std::uint8_t ch) { return {0x6132, ch, 1}; }
constexpr ObjectRef ai_status(std::uint8_t ch) { return {0x6150, ch, 1}; }
constexpr ObjectRef ai_process_value_i32(std::uint8_t ch) { return {0x9130, ch, 4}; }  // AI input PV, INTEGER32
namespace ai_status_bits {                                                             // 6150h
constexpr std::uint8_t kNotValid = 0x01, kPositiveOverload = 0x02, kNegativeOverload = 0x04;
}
}  // namespace cia404

}  // namespace heave::canopen
