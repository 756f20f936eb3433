// CiA 402's power drive system state machine (CiA 402-2 §8.1, "state machine" and "device control
// commands"), both the statusword patterns a master decodes and the transitions a device makes.
#include "heave/canopen/cia402.hpp"

namespace heave::canopen::cia402 {

std::string_view name(State s) noexcept {
  switch (s) {
    case State::NotReadyToSwitchOn:
      return "Not ready to switch on";
    case State::SwitchOnDisabled:
      return "Switch on disabled";
    case State::ReadyToSwitchOn:
      return "Ready to switch on";
    case State::SwitchedOn:
      return "Switched on";
    case State::OperationEnabled:
      return "Operation enabled";
    case State::QuickStopActive:
      return "Quick stop active";
    case State::FaultReactionActive:
      return "Fault reaction active";
    case State::Fault:
      return "Fault";
    case State::Unknown:
      break;
  }
  return "unknown state";
}

std::string_view name(Command c) noexcept {
  switch (c) {
    case Command::Shutdown:
      return "shutdown";
    case Command::SwitchOn:
      return "switch on";
    case Command::EnableOperation:
      return "enable operation";
    case Command::DisableVoltage:
      return "disable voltage";
    case Command::QuickStop:
      return "quick stop";
    case Command::DisableOperation:
      return "disable operation";
    case Command::FaultReset:
      return "fault reset";
    case Command::None:
      break;
  }
  return "no command";
}

State decode(std::uint16_t sw) noexcept {
  // The profile's patterns over bits 0..3, 5, 6 (bit 5 matters only where it tells states apart).
  switch (sw & 0x4F) {
    case 0x00:
      return State::NotReadyToSwitchOn;
    case 0x40:
      return State::SwitchOnDisabled;
    case 0x0F:
      return State::FaultReactionActive;
    case 0x08:
      return State::Fault;
    default:
      break;
  }
  switch (sw & 0x6F) {
    case 0x21:
      return State::ReadyToSwitchOn;
    case 0x23:
      return State::SwitchedOn;
    case 0x27:
      return State::OperationEnabled;
    case 0x07:
      return State::QuickStopActive;
    default:
      return State::Unknown;
  }
}

std::uint16_t encode(State s, bool voltage_enabled, bool remote) noexcept {
  std::uint16_t sw = 0;
  switch (s) {
    case State::NotReadyToSwitchOn:
      sw = 0x00;
      break;
    case State::SwitchOnDisabled:
      sw = 0x40;
      break;
    case State::ReadyToSwitchOn:
      sw = 0x21;
      break;
    case State::SwitchedOn:
      sw = 0x23;
      break;
    case State::OperationEnabled:
      sw = 0x27;
      break;
    case State::QuickStopActive:
      sw = 0x07;
      break;
    case State::FaultReactionActive:
      sw = 0x0F;
      break;
    case State::Fault:
      sw = 0x08;
      break;
    case State::Unknown:
      sw = 0x4F;
      break;  // matches no pattern
  }
  if (voltage_enabled) sw |= statusword::kVoltageEnabled;
  if (remote) sw |= statusword::kRemote;
  return sw;
}

Command command_of(std::uint16_t cw) noexcept {
  if ((cw & controlword::kFaultResetBit) != 0) return Command::FaultReset;
  if ((cw & controlword::kEnableVoltageBit) == 0) return Command::DisableVoltage;  // 0 x x 0 x
  if ((cw & controlword::kQuickStopBit) == 0) return Command::QuickStop;           // 0 x 0 1 x
  switch (cw & 0x0F) {
    case 0x06:
    case 0x0E:
      return Command::Shutdown;  // 0 x 1 1 0
    case 0x07:
      return Command::SwitchOn;  // 0 0 1 1 1 (= disable operation)
    case 0x0F:
      return Command::EnableOperation;
    default:
      return Command::None;
  }
}

void DriveEnabler::enable() noexcept {
  target_ = Target::Enabled;
  outcome_ = Outcome::Enabling;
  resets_ = 0;
}

std::uint16_t DriveEnabler::fault_step() noexcept {
  // Bit 7 high for kResetHold_cycles, then low for a cycle: each rise is one reset attempt.
  if (reset_high_) {
    if (++hold_ < kResetHold_cycles) return controlword::kFaultReset;
    reset_high_ = false;
    return controlword::kDisableVoltage;
  }
  if (resets_ >= max_resets_) {
    outcome_ = Outcome::GaveUp;
    return controlword::kDisableVoltage;
  }
  ++resets_;
  reset_high_ = true;
  hold_ = 0;
  return controlword::kFaultReset;
}

std::uint16_t DriveEnabler::step(std::uint16_t sw) noexcept {
  state_ = decode(sw);
  if (state_ != State::Fault) reset_high_ = false;
  if (outcome_ == Outcome::GaveUp) return controlword::kDisableVoltage;  // until enable() is called
  if (target_ == Target::Disabled) {
    outcome_ = Outcome::Disabled;
    return controlword::kDisableVoltage;
  }
  if (target_ == Target::QuickStop) {
    outcome_ = Outcome::Disabled;
    return state_ == State::OperationEnabled || state_ == State::QuickStopActive ? controlword::kQuickStop
                                                                                 : controlword::kDisableVoltage;
  }
  if (state_ != State::OperationEnabled && outcome_ == Outcome::Enabled) outcome_ = Outcome::Enabling;
  switch (state_) {
    case State::Fault:
      return fault_step();
    case State::SwitchOnDisabled:
      return controlword::kShutdown;
    case State::ReadyToSwitchOn:
      return controlword::kSwitchOn;
    case State::SwitchedOn:
      return controlword::kEnableOperation;
    case State::OperationEnabled:
      outcome_ = Outcome::Enabled;
      return controlword::kEnableOperation;
    case State::QuickStopActive:
      return controlword::kDisableVoltage;  // 12, then walk up again
    case State::NotReadyToSwitchOn:
    case State::FaultReactionActive:
    case State::Unknown:
      break;  // the drive is busy or says nothing we know: wait, power stage off
  }
  return controlword::kDisableVoltage;
}

State DeviceStateMachine::apply(std::uint16_t cw) noexcept {
  const bool reset_edge = (cw & controlword::kFaultResetBit) != 0 && (last_cw_ & controlword::kFaultResetBit) == 0;
  last_cw_ = cw;
  const Command c = command_of(cw);
  switch (state_) {
    case State::Fault:
      if (reset_edge && !cause_present_) {  // 15
        state_ = State::SwitchOnDisabled;
        error_code_ = 0;
      }
      break;
    case State::SwitchOnDisabled:
      if (c == Command::Shutdown) state_ = State::ReadyToSwitchOn;  // 2
      break;
    case State::ReadyToSwitchOn:
      if (c == Command::SwitchOn) state_ = State::SwitchedOn;                                         // 3
      if (c == Command::EnableOperation) state_ = State::OperationEnabled;                            // 3 + 4
      if (c == Command::DisableVoltage || c == Command::QuickStop) state_ = State::SwitchOnDisabled;  // 7
      break;
    case State::SwitchedOn:
      if (c == Command::EnableOperation) state_ = State::OperationEnabled;                            // 4
      if (c == Command::Shutdown) state_ = State::ReadyToSwitchOn;                                    // 6
      if (c == Command::DisableVoltage || c == Command::QuickStop) state_ = State::SwitchOnDisabled;  // 10
      break;
    case State::OperationEnabled:
      if (c == Command::DisableOperation || c == Command::SwitchOn) state_ = State::SwitchedOn;  // 5
      if (c == Command::Shutdown) state_ = State::ReadyToSwitchOn;                               // 8
      if (c == Command::DisableVoltage) state_ = State::SwitchOnDisabled;                        // 9
      if (c == Command::QuickStop) state_ = State::QuickStopActive;                              // 11
      break;
    case State::QuickStopActive:
      if (c == Command::DisableVoltage) state_ = State::SwitchOnDisabled;   // 12
      if (c == Command::EnableOperation) state_ = State::OperationEnabled;  // 16
      break;
    case State::NotReadyToSwitchOn:
    case State::FaultReactionActive:
    case State::Unknown:
      break;  // controlwords do not act here
  }
  return state_;
}

void DeviceStateMachine::fault(std::uint16_t error_code) noexcept {
  error_code_ = error_code;
  cause_present_ = true;
  if (state_ != State::Fault) state_ = State::FaultReactionActive;  // 13
}

void DeviceStateMachine::fault_reaction_done() noexcept {
  if (state_ == State::FaultReactionActive) state_ = State::Fault;  // 14
}

void DeviceStateMachine::quick_stop_done() noexcept {
  if (state_ == State::QuickStopActive) state_ = State::SwitchOnDisabled;  // 12
}

}  // namespace heave::canopen::cia402
