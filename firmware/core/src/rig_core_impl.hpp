// RigCore's private state, shared by rig_core.cpp (the tick) and rig_core_link.cpp (LCM side).
#pragma once

#include <atomic>
#include <cstdint>
#include <mutex>
#include <string>

#include "heave/rig/centering_controller.hpp"
#include "heave/rig/control_law.hpp"
#include "heave/rig/device_boot.hpp"
#include "heave/rig/director.hpp"
#include "heave/rig/drive_control.hpp"
#include "heave/rig/drivers.hpp"
#include "heave/rig/faults.hpp"
#include "heave/rig/policy_table.hpp"
#include "heave/rig/reward_calculator.hpp"
#include "heave/rig/rig_core.hpp"
#include "heave/rig/safety.hpp"
#include "heave/rig/spsc_queue.hpp"

namespace heave::rig {

struct CommandItem {
  std::int8_t command = 0;
  std::int64_t run_id = -1;
  std::int64_t seq = -1;
};

// What the tick publishes for HEAVE_STATUS (plain data; strings are made on the LCM side).
struct StatusData {
  std::int64_t utime = 0;
  std::int64_t run_id = -1;
  std::int8_t state = 0;
  FaultRecord fault{};
  double z_m = 0, z_ref_m = 0, angle_rad = 0, rate_radps = 0, force_N = 0, torque_Nm = 0;
  std::int64_t policy_seq = -1, pending_seq = -1;
  std::int64_t trial_index = 0, ticks = 0, lost_samples = 0;
  const char* refusal = nullptr;  // the director's last refusal of a command (static string)
  std::int64_t refusal_event = -1;
};

struct RigCore::Impl {
  explicit Impl(const RigConfig& c);

  // --- tick (rig_core.cpp) ---
  void tick(std::int64_t now_us, FrameOutbox& out) noexcept;
  void apply_commands(const Sample& s, std::int64_t now_us) noexcept;
  void apply_command(const CommandItem& c, const Sample& s, std::int64_t now_us) noexcept;
  void take_policies(std::int64_t now_us) noexcept;
  void fault(const FaultRecord& f) noexcept;
  ControlOutput control(const Sample& s, std::int64_t now_us) noexcept;
  ControlOutput centering_step(const Sample& s) noexcept;
  ControlOutput running_step(const Sample& s, std::int64_t now_us) noexcept;
  ControlOutput stopping_step(const Sample& s) noexcept;
  void start_period(const BoundaryOutcome& b, const Sample& s) noexcept;
  void end_period(std::int64_t now_us) noexcept;
  RewardSample reward_sample(const Sample& s, double err) const noexcept;
  bool cause_cleared(const Sample& s) const noexcept;
  void publish(const Sample& s, const ControlOutput& u, std::int64_t now_us) noexcept;
  void expire_center_wait(std::int64_t now_us) noexcept;
  // Every device's heartbeat within the timeout, and one not Operational: a boot would restart them.
  bool devices_restartable(std::int64_t now_us) const noexcept;
  void boot_tick(const Sample& s, std::int64_t now_us, FrameOutbox& out) noexcept;
  std::uint16_t drive_step(const Sample& s, bool want, bool& enable) noexcept;

  RigConfig cfg;
  DriveRpdoLayout drive_rpdo;  // located once from cfg
  Drivers drivers;
  Safety safety;
  CenteringController centering;
  ControlLaw law;
  PolicyTables tables;
  RewardCalculator reward;
  Director director;
  DeviceBoot boot;
  DriveControl drive;

  SpscQueue<PolicyEntry, 16> policy_q;
  SpscQueue<CommandItem, 32> command_q;
  SpscQueue<heave::trial_t, 64> trial_q;
  SpscQueue<heave::raw_sample_t, 8192> raw_q;
  TripleBuffer<StatusData> status_buf;

  // RT-only state
  std::int64_t tick_count = 0;
  std::uint8_t sync_counter = 0;  // CiA 301 SYNC counter, 1..240
  bool boot_reported = false;     // the boot's failure has become a fault
  bool gave_up_reported = false;  // the drive's fault resets ran out and that is a fault
  bool estop_now = false;         // this tick's e-stop: quick stop to the drive
  bool armed = false;
  bool centred = false;
  bool contact = false;         // every device has answered a SYNC since start-up
  bool center_waiting = false;  // CENTER arrived before first contact
  std::int64_t center_waiting_since_us = 0;
  CommandItem center_command{};
  std::int64_t run_id = -1;
  std::int64_t trial_index = 0;
  std::int64_t period_ticks = 0;
  std::int64_t phase_ticks = 0;
  std::int64_t last_host_us = 0;
  double z_ref = 0.0;
  double ramp_ref = 0.0;
  std::int64_t settled_ticks = 0;
  bool last_saturated = false;
  std::int64_t status_every = 50;
  const char* refusal = nullptr;
  std::int64_t refusal_event = -1;

  // Shared with other threads
  // Written by the tick only (relaxed: lock-free counters), read by anyone.
  std::atomic<std::int64_t> dropped_trials{0}, dropped_raw{0};
  std::atomic<bool> estop_request{false};
  std::atomic<bool> shutdown_request{false};
  std::atomic<bool> drive_off{true};
  std::atomic<bool> wants_policy{false};
  std::atomic<bool> answered{false};
  std::atomic<std::int8_t> state_now{0};
  std::atomic<std::int64_t> ticks_now{0};
  std::atomic<std::int64_t> event_counter{0};  // orders rejections from both sides

  // LCM side (non-RT), under mutex
  mutable std::mutex link_mutex;
  std::int64_t link_run_id = -1;
  std::int64_t last_policy_seq = -1;
  std::int64_t last_command_seq = -1;
  std::int64_t rejected_seq = -1;
  std::string rejection;
  std::int64_t rejection_event = -1;
  std::int64_t seq_gaps = 0;
  mutable StatusData latest{};
};

}  // namespace heave::rig
