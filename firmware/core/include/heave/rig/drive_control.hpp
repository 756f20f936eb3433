// DriveControl: the CiA 402 power state machine of the drive as the rig uses it (docs/can.md,
// "The drive"): walked up to Operation enabled only while the rig wants torque, disable voltage
// otherwise, quick stop on e-stop, a latched fault reset after CLEAR_FAULT (bounded retries, never
// walking the drive up), and the drive leaving Operation enabled on its own reported as an event.
// One step() per tick; noexcept and allocation-free.
#pragma once

#include <cstdint>

#include "heave/canopen/cia402.hpp"

namespace heave::rig {

class DriveControl {
 public:
  static constexpr int kMaxFaultResets = 3;
  // The controlword to send this tick for the statusword last received.
  std::uint16_t step(std::uint16_t statusword, bool want_enabled, bool quick_stop) noexcept;
  void request_fault_reset() noexcept { resetting_ = true; }
  bool resetting() const noexcept { return resetting_; }
  bool operation_enabled() const noexcept { return state_ == heave::canopen::cia402::State::OperationEnabled; }
  bool gave_up() const noexcept { return gave_up_; }
  bool left_operation() const noexcept { return left_; }  // this tick: wanted and enabled, now not
  heave::canopen::cia402::State state() const noexcept { return state_; }

 private:
  heave::canopen::cia402::DriveEnabler enabler_{kMaxFaultResets};
  heave::canopen::cia402::State state_ = heave::canopen::cia402::State::Unknown;
  bool walking_ = false, resetting_ = false, was_enabled_ = false, left_ = false, gave_up_ = false;
};

}  // namespace heave::rig
