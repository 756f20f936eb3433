// Fault codes of heave-rig (docs/faults.md is the table for people): each has a code, a message and
// one of two documented actions. The tick only stores a FaultRecord (no strings); messages are
// formatted on the non-RT side.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace heave::rig {

enum class FaultCode : std::int32_t {
  None = 0,
  NonFinite = 1,              // NaN/Inf in a sensor value or the control law
  TravelLimit = 2,            // |z| beyond safety.travel_limit_m
  SpeedLimit = 3,             // |z-dot| beyond safety.speed_limit_mps
  SaturationTooLong = 4,      // torque saturated longer than safety.saturation_max_s
  SensorTimeout = 5,          // safety.lost_samples_limit SYNCs in a row without every PDO
  LinearEncoderJump = 6,      // z jumped more than safety.linear_jump_m between samples
  RotaryEncoderJump = 7,      // angle jumped more than safety.rotary_jump_rad between samples
  EncoderSignal = 8,          // an encoder reported a signal error
  LoadCellOverRange = 9,      // ADC over-range flag or |F_z| beyond safety.loadcell_limit_N
  CanBusOff = 10,             // error frame: bus-off or TX timeout
  CanErrorPassive = 11,       // error frame: controller error-passive
  CanRxOverflow = 12,         // error frame: RX/TX buffer overflow (frames lost)
  DriveEmergency = 13,        // EMCY from the drive (or any device) with a non-zero error code
  DriveFault = 14,            // drive PDO status has its fault bit
  HeartbeatLost = 15,         // a device silent longer than safety.heartbeat_timeout_s
  HostWatchdog = 16,          // RUNNING with no policy/command for safety.host_watchdog_s
  StrokeMismatch = 17,        // centering span differs from centering.stroke_m beyond tolerance
  CenteringTimeout = 18,      // centering did not finish within centering.timeout_s
  TareNotAtRest = 19,         // z moved during the load-cell tare
  DeviceNotOperational = 20,  // a device's heartbeat reports a state other than operational
  DeviceConfig = 21,          // boot: an SDO abort or timeout, or an identity/resolution/mode mismatch
  DriveLeftOperation = 22,    // the drive left Operation enabled on its own while enabled
};

enum class FaultAction : std::uint8_t {
  DisableNow,      // drive disabled this tick, state FAULT; CLEAR_FAULT then CENTER to resume
  ControlledStop,  // finish the period, ramp to centre, hold (READY); code reported until START/CLEAR_FAULT
};

struct FaultRecord {
  FaultCode code = FaultCode::None;
  double value = 0.0;  // what was measured
  double limit = 0.0;  // the bound it broke
  std::int64_t tick = 0;
  std::int32_t detail = 0;  // e.g. node id or device error code
  // DeviceConfig: the object of the failed transfer and the SDO abort code (0: a value mismatch,
  // then value = read, limit = expected).
  std::uint16_t object_index = 0;
  std::uint8_t object_subindex = 0;
  std::uint32_t abort_code = 0;
};

struct FaultInfo {
  FaultCode code;
  std::string_view name;  // e.g. "TRAVEL_LIMIT"
  FaultAction action;
  std::string_view summary;  // what it means
};

const FaultInfo& fault_info(FaultCode code) noexcept;
std::string_view fault_action_name(FaultAction action) noexcept;
// "TRAVEL_LIMIT: |z| = 0.0512 m beyond limit 0.048 m (tick 1234); action: drive disabled"
std::string format_fault(const FaultRecord& f);
inline constexpr int kNumFaultCodes = 23;

}  // namespace heave::rig
