// The drive's power state machine as the rig drives it (docs/can.md, "The drive").
#include "heave/rig/drive_control.hpp"

namespace heave::rig {

namespace cia402 = heave::canopen::cia402;
using cia402::State;

std::uint16_t DriveControl::step(std::uint16_t sw, bool want, bool quick_stop) noexcept {
  state_ = cia402::decode(sw);
  const bool faulted = state_ == State::Fault || state_ == State::FaultReactionActive;
  left_ = want && was_enabled_ && !faulted && state_ != State::OperationEnabled;
  was_enabled_ = want && state_ == State::OperationEnabled;
  if (quick_stop) {
    enabler_.quick_stop();
    walking_ = resetting_ = false;
    return enabler_.step(sw);
  }
  if (resetting_ && !faulted) resetting_ = false;  // the reset worked (or there was no fault)
  const bool walk = want || resetting_;
  if (walk && !walking_) enabler_.enable();
  if (!walk && walking_) enabler_.disable();
  walking_ = walk;
  std::uint16_t cw = enabler_.step(sw);
  gave_up_ = enabler_.outcome() == cia402::DriveEnabler::Outcome::GaveUp;
  if (gave_up_) resetting_ = false;
  // Only resetting: the fault reset edge, never a walk up to Operation enabled.
  if (!want && state_ != State::Fault) cw = cia402::controlword::kDisableVoltage;
  return cw;
}

}  // namespace heave::rig
