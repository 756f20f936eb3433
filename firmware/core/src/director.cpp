#include "heave/rig/director.hpp"

#include "heave/command_t.hpp"

namespace heave::rig {

const char* state_name(RigState s) noexcept {
  switch (s) {
    case RigState::Idle:
      return "IDLE";
    case RigState::Centering:
      return "CENTERING";
    case RigState::Ready:
      return "READY";
    case RigState::Running:
      return "RUNNING";
    case RigState::Stopping:
      return "STOPPING";
    case RigState::Fault:
      return "FAULT";
    case RigState::Estop:
      return "ESTOP";
  }
  return "?";
}

CommandResult Director::command(std::int8_t cmd, bool cause_cleared) noexcept {
  using C = heave::command_t;
  const auto ok = CommandResult{true, nullptr};
  switch (cmd) {
    case C::ESTOP:
      state_ = RigState::Estop;
      stop_pending_ = false;
      return ok;
    case C::HEARTBEAT:
      return ok;
    case C::CENTER:
      if (state_ == RigState::Idle || state_ == RigState::Ready) {
        state_ = RigState::Centering;
        return ok;
      }
      return {false, "CENTER needs IDLE or READY (send STOP first, or CLEAR_FAULT after a fault)"};
    case C::START:
      if (state_ == RigState::Ready) {
        state_ = RigState::Running;
        stop_pending_ = false;
        fault_ = FaultRecord{};  // a latched controlled-stop code is acknowledged by restarting
        return ok;
      }
      return {false, "START needs READY (send CENTER first and wait for READY)"};
    case C::STOP:
      if (state_ == RigState::Running)
        stop_pending_ = true;
      else if (state_ == RigState::Centering)
        state_ = RigState::Idle;
      return ok;  // in READY/IDLE/STOPPING/FAULT/ESTOP there is nothing to stop
    case C::CLEAR_FAULT:
      if (state_ == RigState::Fault || state_ == RigState::Estop) {
        if (!cause_cleared) return {false, "CLEAR_FAULT refused: the fault's cause is still present"};
        state_ = RigState::Idle;
        fault_ = FaultRecord{};
        return ok;
      }
      fault_ = FaultRecord{};  // acknowledges a latched controlled-stop code
      return ok;
    default:
      return {false, "unknown command code (valid: CENTER=1 START=2 STOP=3 ESTOP=4 CLEAR_FAULT=5 HEARTBEAT=6)"};
  }
}

void Director::centering_done() noexcept {
  if (state_ == RigState::Centering) state_ = RigState::Ready;
}

void Director::period_boundary() noexcept {
  if (state_ == RigState::Running && stop_pending_) {
    state_ = RigState::Stopping;
    stop_pending_ = false;
  }
}

void Director::stop_settled() noexcept {
  if (state_ == RigState::Stopping) state_ = RigState::Ready;
}

bool Director::on_fault(const FaultRecord& f) noexcept {
  if (f.code == FaultCode::None) return false;
  const bool disable = fault_info(f.code).action == FaultAction::DisableNow;
  if (state_ == RigState::Fault || state_ == RigState::Estop) {
    if (fault_.code == FaultCode::None) fault_ = f;  // the first cause is the one reported
    return true;
  }
  if (disable || state_ == RigState::Centering) {
    state_ = RigState::Fault;
    stop_pending_ = false;
    fault_ = f;
    return true;
  }
  if (fault_.code == FaultCode::None) fault_ = f;  // keep the first cause
  if (state_ == RigState::Running) stop_pending_ = true;
  return false;
}

void Director::shutdown() noexcept {
  switch (state_) {
    case RigState::Running:
      stop_pending_ = true;
      break;
    case RigState::Centering:
    case RigState::Ready:
      state_ = RigState::Idle;
      break;  // holding is no longer needed: disable
    default:
      break;
  }
}

}  // namespace heave::rig
