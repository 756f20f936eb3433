// Director (thesis §3.4): the rig's state machine, keeping policy execution, reward and timing in
// step. States are status_t's constants. Pure logic: RigCore feeds it commands, centering results,
// period boundaries and faults, and drives the hardware from state().
//   IDLE --CENTER--> CENTERING --done--> READY --START--> RUNNING --STOP--> (period ends) STOPPING
//   STOPPING --centred and still--> READY;  any --ESTOP--> ESTOP (drive off at once)
//   any --DisableNow fault--> FAULT (drive off);  FAULT/ESTOP --CLEAR_FAULT--> IDLE
//   ControlledStop fault (host watchdog, CAN error-passive/overflow) while RUNNING: as STOP, with
//   the code latched and reported until START or CLEAR_FAULT.
#pragma once

#include <cstdint>

#include "heave/rig/faults.hpp"

namespace heave::rig {

enum class RigState : std::int8_t {
  Idle = 0,
  Centering = 1,
  Ready = 2,
  Running = 3,
  Stopping = 4,
  Fault = 5,
  Estop = 6
};
const char* state_name(RigState s) noexcept;

// Refusals of a command in the current state (static strings, RT-safe).
struct CommandResult {
  bool accepted = false;
  const char* refusal = nullptr;  // why refused (names the state and what is needed)
};

class Director {
 public:
  RigState state() const noexcept { return state_; }
  bool drive_enabled() const noexcept {
    return state_ == RigState::Centering || state_ == RigState::Ready || state_ == RigState::Running ||
           state_ == RigState::Stopping;
  }
  bool stop_pending() const noexcept { return stop_pending_; }
  const FaultRecord& fault() const noexcept { return fault_; }

  // command_t constants. `cause_cleared`: for CLEAR_FAULT, the core's check that the condition is gone.
  CommandResult command(std::int8_t cmd, bool cause_cleared = true) noexcept;
  void centering_done() noexcept;
  // The current period ended: a pending stop starts STOPPING now.
  void period_boundary() noexcept;
  // The ramp to centre finished and the yoke is still.
  void stop_settled() noexcept;
  // A fault: applies its documented action. Returns true when the drive must be disabled now.
  bool on_fault(const FaultRecord& f) noexcept;
  // Safe-stop request from the loop (signal).
  void shutdown() noexcept;

 private:
  RigState state_ = RigState::Idle;
  bool stop_pending_ = false;
  FaultRecord fault_{};
};

}  // namespace heave::rig
