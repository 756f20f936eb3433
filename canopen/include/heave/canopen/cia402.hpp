// CiA 402 (drives and motion control): the statusword (6041h) decoded to the power drive system's
// state machine, the controlword (6040h) commands, a master-side enabler that walks a drive to
// Operation enabled with a bounded number of fault resets, and a device-side state machine for
// emulated drives (docs/can.md, "CANopen library"). Value types and switch statements: nothing
// allocates, locks or throws, so the 1 kHz tick may call any of it.
#pragma once

#include <cstdint>
#include <optional>
#include <string_view>

namespace heave::canopen::cia402 {

// Objects of the profile we would use (index; subindex 0).
constexpr std::uint16_t kErrorCode = 0x603F;
constexpr std::uint16_t kControlword = 0x6040;
constexpr std::uint16_t kStatusword = 0x6041;
constexpr std::uint16_t kQuickStopOptionCode = 0x605A;
constexpr std::uint16_t kModesOfOperation = 0x6060;
constexpr std::uint16_t kModesOfOperationDisplay = 0x6061;
constexpr std::uint16_t kPositionActualValue = 0x6064;
constexpr std::uint16_t kVelocityActualValue = 0x606C;
constexpr std::uint16_t kTargetTorque = 0x6071;  // per mille of the rated torque (6076h)
constexpr std::uint16_t kMaxTorque = 0x6072;
constexpr std::uint16_t kRatedTorque = 0x6076;
constexpr std::uint16_t kTorqueActualValue = 0x6077;
constexpr std::uint16_t kCurrentActualValue = 0x6078;
constexpr std::uint16_t kSupportedDriveModes = 0x6502;

// Modes of operation (6060h).
enum class Mode : std::int8_t {
  ProfilePosition = 1,
  ProfileVelocity = 3,
  ProfileTorque = 4,
  Homing = 6,
  InterpolatedPosition = 7,
  CyclicSynchronousPosition = 8,
  CyclicSynchronousVelocity = 9,
  CyclicSynchronousTorque = 10,  // what the rig's drive runs: a torque setpoint every SYNC
};

enum class State : std::uint8_t {
  NotReadyToSwitchOn,
  SwitchOnDisabled,
  ReadyToSwitchOn,
  SwitchedOn,
  OperationEnabled,
  QuickStopActive,
  FaultReactionActive,
  Fault,
  Unknown,  // a statusword that matches none of the profile's patterns
};
std::string_view name(State s) noexcept;

namespace statusword {  // 6041h bits
constexpr std::uint16_t kReadyToSwitchOn = 1u << 0, kSwitchedOn = 1u << 1, kOperationEnabled = 1u << 2,
                        kFault = 1u << 3, kVoltageEnabled = 1u << 4, kQuickStop = 1u << 5,  // 0 = quick stop active
    kSwitchOnDisabled = 1u << 6, kWarning = 1u << 7, kRemote = 1u << 9, kTargetReached = 1u << 10,
                        kInternalLimitActive = 1u << 11;
}
State decode(std::uint16_t statusword) noexcept;
// The statusword a device in `s` reports (bits 0..3, 5, 6; voltage enabled and remote as given).
std::uint16_t encode(State s, bool voltage_enabled = true, bool remote = true) noexcept;

namespace controlword {  // 6040h: the device control commands (bits 0..3 and 7)
constexpr std::uint16_t kSwitchOnBit = 1u << 0, kEnableVoltageBit = 1u << 1, kQuickStopBit = 1u << 2,
                        kEnableOperationBit = 1u << 3, kFaultResetBit = 1u << 7, kHaltBit = 1u << 8;
constexpr std::uint16_t kShutdown = 0x0006;         // transitions 2, 6, 8
constexpr std::uint16_t kSwitchOn = 0x0007;         // 3 (also "disable operation", 5)
constexpr std::uint16_t kEnableOperation = 0x000F;  // 4, 16 (from Ready to switch on: 3 + 4)
constexpr std::uint16_t kDisableVoltage = 0x0000;   // 7, 9, 10, 12
constexpr std::uint16_t kQuickStop = 0x0002;        // 7, 10, 11
constexpr std::uint16_t kDisableOperation = 0x0007;
constexpr std::uint16_t kFaultReset = 0x0080;  // 15, on the bit's rising edge
}  // namespace controlword

enum class Command : std::uint8_t {
  Shutdown,
  SwitchOn,
  EnableOperation,
  DisableVoltage,
  QuickStop,
  DisableOperation,
  FaultReset,
  None
};
std::string_view name(Command c) noexcept;
// The command a controlword encodes (fault reset is reported while bit 7 is set; the device acts on
// its rising edge). Switch on and disable operation share a pattern: SwitchOn is returned.
Command command_of(std::uint16_t controlword) noexcept;

// Master side: call step() once per cycle with the drive's statusword; send the controlword it
// returns. It walks Switch on disabled -> Ready -> Switched on -> Operation enabled; a Fault is
// reset (a rising edge on bit 7, held for kResetHold_cycles) at most max_fault_resets times, after
// which it gives up and sends disable voltage. Not ready / fault reaction: it waits.
class DriveEnabler {
 public:
  enum class Outcome : std::uint8_t { Enabling, Enabled, GaveUp, Disabled };
  static constexpr int kResetHold_cycles = 2;

  explicit DriveEnabler(int max_fault_resets = 3) noexcept : max_resets_(max_fault_resets) {}
  std::uint16_t step(std::uint16_t statusword) noexcept;
  void disable() noexcept { target_ = Target::Disabled; }      // power stage off (disable voltage)
  void quick_stop() noexcept { target_ = Target::QuickStop; }  // stop by the drive's quick stop ramp
  void enable() noexcept;                                      // walk to Operation enabled again (resets the count)

  Outcome outcome() const noexcept { return outcome_; }
  int fault_resets() const noexcept { return resets_; }
  State last_state() const noexcept { return state_; }

 private:
  enum class Target : std::uint8_t { Enabled, Disabled, QuickStop };
  std::uint16_t fault_step() noexcept;
  int max_resets_;
  int resets_ = 0, hold_ = 0;
  bool reset_high_ = false;
  Target target_ = Target::Enabled;
  Outcome outcome_ = Outcome::Enabling;
  State state_ = State::Unknown;
};

// Device side (an emulated drive): the state machine of CiA 402 driven by controlwords and faults.
class DeviceStateMachine {
 public:
  // Start -> Not ready to switch on -> (initialisation done) Switch on disabled: transitions 0, 1.
  void boot() noexcept { state_ = State::SwitchOnDisabled; }
  // Applies one controlword (transitions 2..12, 15, 16); returns the state after it.
  State apply(std::uint16_t controlword) noexcept;
  // A fault: -> Fault reaction active (13); the fault reaction ends with fault_reaction_done() (14).
  void fault(std::uint16_t error_code) noexcept;
  void fault_reaction_done() noexcept;
  // The fault's cause is gone (a reset succeeds only then); a fault reset while it lasts is refused.
  void clear_fault_cause() noexcept { cause_present_ = false; }
  void quick_stop_done() noexcept;  // the quick stop ramp reached zero -> Switch on disabled (12)

  State state() const noexcept { return state_; }
  std::uint16_t statusword() const noexcept { return encode(state_, state_ != State::SwitchOnDisabled); }
  std::uint16_t error_code() const noexcept { return error_code_; }
  bool power_stage_on() const noexcept {
    return state_ == State::OperationEnabled || state_ == State::QuickStopActive ||
           state_ == State::FaultReactionActive;
  }

 private:
  State state_ = State::NotReadyToSwitchOn;
  std::uint16_t last_cw_ = 0, error_code_ = 0;
  bool cause_present_ = false;
};

}  // namespace heave::canopen::cia402
