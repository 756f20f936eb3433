#include "heave/rig/faults.hpp"

#include <array>
#include <cstdio>

#include "heave/canopen/cia402.hpp"
#include "heave/canopen/emcy.hpp"
#include "heave/canopen/sdo.hpp"

namespace heave::rig {

namespace {
using A = FaultAction;
constexpr std::array<FaultInfo, kNumFaultCodes> kTable{{
    {FaultCode::None, "NONE", A::ControlledStop, "no fault"},
    {FaultCode::NonFinite, "NON_FINITE", A::DisableNow, "NaN/Inf in a sensor value or the torque command"},
    {FaultCode::TravelLimit, "TRAVEL_LIMIT", A::DisableNow, "|z| beyond safety.travel_limit_m"},
    {FaultCode::SpeedLimit, "SPEED_LIMIT", A::DisableNow, "|z-dot| beyond safety.speed_limit_mps"},
    {FaultCode::SaturationTooLong, "SATURATION_TOO_LONG", A::DisableNow,
     "torque saturated longer than safety.saturation_max_s"},
    {FaultCode::SensorTimeout, "SENSOR_TIMEOUT", A::DisableNow,
     "safety.lost_samples_limit SYNCs in a row without a PDO from every device"},
    {FaultCode::LinearEncoderJump, "LINEAR_ENCODER_JUMP", A::DisableNow,
     "z changed more than safety.linear_jump_m between consecutive samples"},
    {FaultCode::RotaryEncoderJump, "ROTARY_ENCODER_JUMP", A::DisableNow,
     "wing angle changed more than safety.rotary_jump_rad between consecutive samples"},
    {FaultCode::EncoderSignal, "ENCODER_SIGNAL", A::DisableNow, "an encoder reported a signal error"},
    {FaultCode::LoadCellOverRange, "LOADCELL_OVER_RANGE", A::DisableNow,
     "load-cell ADC over-range or |F_z| beyond safety.loadcell_limit_N"},
    {FaultCode::CanBusOff, "CAN_BUS_OFF", A::DisableNow, "CAN controller bus-off or TX timeout"},
    {FaultCode::CanErrorPassive, "CAN_ERROR_PASSIVE", A::ControlledStop, "CAN controller error-passive"},
    {FaultCode::CanRxOverflow, "CAN_RX_OVERFLOW", A::ControlledStop, "CAN RX/TX buffer overflow: frames lost"},
    {FaultCode::DriveEmergency, "DEVICE_EMERGENCY", A::DisableNow, "EMCY frame with a non-zero error code"},
    {FaultCode::DriveFault, "DRIVE_FAULT", A::DisableNow, "drive status reports a fault"},
    {FaultCode::HeartbeatLost, "HEARTBEAT_LOST", A::DisableNow,
     "a device silent longer than safety.heartbeat_timeout_s"},
    {FaultCode::HostWatchdog, "HOST_WATCHDOG", A::ControlledStop,
     "RUNNING with no policy or command for safety.host_watchdog_s"},
    {FaultCode::StrokeMismatch, "STROKE_MISMATCH", A::DisableNow,
     "centering span differs from centering.stroke_m by more than centering.stroke_tolerance_m"},
    {FaultCode::CenteringTimeout, "CENTERING_TIMEOUT", A::DisableNow,
     "centering did not finish within centering.timeout_s"},
    {FaultCode::TareNotAtRest, "TARE_NOT_AT_REST", A::DisableNow,
     "z moved more than calibration.tare_rest_tolerance_m during the load-cell tare"},
    {FaultCode::DeviceNotOperational, "DEVICE_NOT_OPERATIONAL", A::DisableNow,
     "a device's heartbeat reports an NMT state other than operational (stopped, pre-operational, a reboot)"},
    {FaultCode::DeviceConfig, "DEVICE_CONFIG", A::DisableNow,
     "boot: a device refused or did not answer its configuration, or its identity does not match rig.toml"},
    {FaultCode::DriveLeftOperation, "DRIVE_LEFT_OPERATION", A::DisableNow,
     "the drive left Operation enabled on its own while the rig was driving it"},
}};
}  // namespace

const FaultInfo& fault_info(FaultCode code) noexcept {
  const auto i = static_cast<std::size_t>(code);
  return i < kTable.size() ? kTable[i] : kTable[0];
}

std::string_view fault_action_name(FaultAction action) noexcept {
  return action == FaultAction::DisableNow ? "drive disabled at once (FAULT); CLEAR_FAULT then CENTER"
                                           : "finish the period, ramp to centre, hold (READY); reported until START";
}

namespace {
// What the CANopen side adds: the object and abort text of a failed boot, the error code's name.
std::string detail_text(const FaultRecord& f) {
  char buf[96];
  if (f.code == FaultCode::DeviceConfig) {
    std::snprintf(buf, sizeof buf, "; node %d, object %04Xh:%02X: ", f.detail, unsigned(f.object_index),
                  unsigned(f.object_subindex));
    std::string s(buf);
    if (f.abort_code != 0) {
      std::snprintf(buf, sizeof buf, "SDO abort %08Xh ", unsigned(f.abort_code));
      s += buf;
      s += heave::canopen::sdo_abort_text(f.abort_code);
    } else {
      std::snprintf(buf, sizeof buf, "read 0x%08X, rig.toml expects 0x%08X", unsigned(std::uint32_t(f.value)),
                    unsigned(std::uint32_t(f.limit)));
      s += buf;
    }
    return s;
  }
  if (f.code == FaultCode::DriveFault || f.code == FaultCode::DriveEmergency) {
    const auto code = static_cast<std::uint16_t>(f.code == FaultCode::DriveFault ? f.detail : f.value);
    std::snprintf(buf, sizeof buf, "; error code %04Xh: ", unsigned(code));
    return std::string(buf) + std::string(heave::canopen::emcy_class_name(code));
  }
  return {};
}
}  // namespace

std::string format_fault(const FaultRecord& f) {
  if (f.code == FaultCode::None) return "";
  const FaultInfo& info = fault_info(f.code);
  char buf[160];
  std::snprintf(buf, sizeof buf, " (value %.6g, limit %.6g, detail %d, tick %lld)", f.value, f.limit, f.detail,
                static_cast<long long>(f.tick));
  std::string s(info.name);
  s += ": ";
  s += info.summary;
  s += buf;
  s += detail_text(f);
  s += "; action: ";
  s += fault_action_name(info.action);
  return s;
}

}  // namespace heave::rig
