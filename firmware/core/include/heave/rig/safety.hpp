// Safety: every check the rig makes on each tick, in one place (thesis §3.4, docs/design.md §5.3). check()
// returns the first fault found this tick (FaultCode::None when all is well); the caller applies
// the fault's documented action (faults.hpp, docs/faults.md). noexcept, allocation-free.
#pragma once

#include <array>
#include <cstdint>

#include "heave/rig/config.hpp"
#include "heave/rig/drivers.hpp"
#include "heave/rig/faults.hpp"

namespace heave::rig {

struct SafetyContext {
  std::int64_t now_us = 0;
  std::int64_t tick = 0;
  bool centred = false;           // centre known and motion is centred: travel limit applies
  bool drive_active = false;      // drive enabled this tick: speed/saturation limits apply
  bool saturated = false;         // the control law saturated this tick
  bool running = false;           // RUNNING: host watchdog applies
  std::int64_t last_host_us = 0;  // last policy or command from the host
  bool contact = true;            // every device has answered once: lost samples and heartbeats count
  bool drive_resetting = false;   // a fault reset of the drive is under way: its fault bit is expected
};

class Safety {
 public:
  explicit Safety(const RigConfig& cfg) noexcept;
  // Start timing heartbeats and lost samples from now (at start-up and after CLEAR_FAULT).
  void arm(std::int64_t now_us) noexcept;
  // Sensor, bus and timing checks; consumes the latched bus events.
  FaultRecord check(const Sample& s, BusEvents& ev, const Drivers& drv, const SafetyContext& ctx) noexcept;
  // A command that was computed but must not reach the drive.
  static FaultRecord non_finite(double value, std::int64_t tick) noexcept;

  std::int32_t lost_in_row() const noexcept { return lost_in_row_; }
  std::int64_t lost_total() const noexcept { return lost_total_; }
  std::int64_t saturated_ticks() const noexcept { return saturated_ticks_; }

 private:
  FaultRecord sensors(const Sample& s, const Drivers& drv, std::int64_t tick) noexcept;
  FaultRecord bus(BusEvents& ev, const Drivers& drv, const SafetyContext& ctx) noexcept;

  SafetyConfig cfg_;
  double dt_s_;
  std::int64_t armed_us_ = 0;
  std::int32_t lost_in_row_ = 0;
  std::int64_t lost_total_ = 0;
  std::int64_t saturated_ticks_ = 0;
  bool contact_ = true;
  bool drive_resetting_ = false;
  std::array<bool, kNumDevices> prev_fresh_{};
};

}  // namespace heave::rig
