// RigCore: the whole I/O-free firmware logic of heave-rig behind one object (thesis §3.4, docs/design.md §4.1).
// The control loop (control_loop.hpp, rig-io) owns the bus and the clock and calls, every tick:
//     for each received frame: core.on_frame(frame, rx_time_us);
//     core.tick(now_us, outbox);            // outbox is cleared by tick() then filled
//     send every outbox frame, in order;   // DRIVE_COMMAND first, then SYNC k (+ rig heartbeat)
//     lockstep: wait until core.all_answered() (or a timeout: those samples count as lost)
// The LCM thread calls submit_policy / submit_command / pop_trial / pop_raw / status_snapshot.
// Exactly one RT thread and one LCM thread; the hand-offs are lock-free SPSC queues.
//
// Time: now_us is the loop's clock (realtime: CLOCK_MONOTONIC µs; lockstep: pass simulated time,
// tick * 1000, so heartbeat/watchdog timeouts count device time). Waveform phase and the reward's dt
// use the nominal tick period (control.tick_period_s): the devices sample on SYNC, one per tick.
//
// Period bookkeeping (for recomputing rewards from HEAVE_RAW): the sample of the boundary tick
// closes the ending period and opens the next one (raw_sample_t.phase_s == 0 there), so a trial
// integrates samples [start, next start] inclusive: num_samples = period ticks + 1. Outside a
// period raw_sample_t.phase_s is -1 (the first such sample after a period still closes it).
//
// Start-up: until every device has answered one SYNC, silence is not a fault (nothing can move);
// a CENTER sent before that waits for first contact up to safety.heartbeat_timeout_s, then is
// refused (status_t.rejection says why). From first contact on, lost samples and heartbeats count.
//
// Changes after the first version are listed here:
//   - the first-contact rule above (behaviour only, no API change).
//   - wants_next_policy() is false once a stop is pending (a --wait-policy loop must not stall it).
#pragma once

#include <linux/can.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "heave/command_t.hpp"
#include "heave/policy_t.hpp"
#include "heave/raw_sample_t.hpp"
#include "heave/rig/config.hpp"
#include "heave/status_t.hpp"
#include "heave/trial_t.hpp"

namespace heave::rig {

// Frames the tick wants sent, fixed capacity (no allocation).
struct FrameOutbox {
  static constexpr std::size_t kCapacity = 8;
  std::array<can_frame, kCapacity> frames{};
  std::size_t count = 0;
  void clear() noexcept { count = 0; }
  bool push(const can_frame& f) noexcept {
    if (count >= kCapacity) return false;
    frames[count++] = f;
    return true;
  }
  const can_frame* begin() const noexcept { return frames.data(); }
  const can_frame* end() const noexcept { return frames.data() + count; }
};

struct PolicyDecision {
  bool accepted = false;  // validated and queued for the next boundary
  std::int64_t seq = -1;
  std::int64_t missing = 0;          // seq gap before this one (reported, never skipped silently)
  std::vector<std::string> reasons;  // why rejected (each names what was wrong and what is right)
  std::string summary() const;       // reasons joined, or "accepted"
};

struct CommandDecision {
  bool accepted = false;  // queued for the tick (the director may still refuse it in its state;
                          // that refusal shows in status_t.rejection)
  std::string reason;     // why rejected, "" when accepted
};

class RigCore {
 public:
  explicit RigCore(const RigConfig& cfg);  // cfg already validated by load_config()
  ~RigCore();
  RigCore(const RigCore&) = delete;
  RigCore& operator=(const RigCore&) = delete;

  // --- RT side: control thread only; noexcept, no allocation, lock or throw ---
  void on_frame(const can_frame& f, std::int64_t rx_time_us) noexcept;
  void tick(std::int64_t now_us, FrameOutbox& out) noexcept;
  bool all_answered() const noexcept;  // every device answered the last SYNC sent (booting: no SDO awaited)
  bool booted() const noexcept;        // every device configured and started (docs/can.md, "Boot sequence")
  // Bring the rig to a safe stop from the RT side (SIGINT/SIGTERM): RUNNING -> STOPPING, else hold
  // or disable. The loop keeps ticking until safe_to_exit().
  void request_shutdown() noexcept;
  bool safe_to_exit() const noexcept;  // drive disabled or centred and holding after a shutdown
  // Thread-safe reads.
  bool drive_disabled() const noexcept;
  bool wants_next_policy() const noexcept;  // RUNNING, a boundary within ~a quarter period, none pending
  std::int8_t state() const noexcept;       // status_t::IDLE ... ESTOP
  std::int64_t ticks() const noexcept;
  // Samples and trials the tick could not queue (the LCM thread fell behind): lost, not waiting.
  std::int64_t dropped_raw() const noexcept;
  std::int64_t dropped_trials() const noexcept;
  // What waits for the LCM thread: trials and raw samples not yet popped.
  std::size_t trials_waiting() const noexcept;
  std::size_t raw_waiting() const noexcept;
  static std::size_t raw_capacity() noexcept;

  // --- LCM thread (non-RT) ---
  PolicyDecision submit_policy(const heave::policy_t& msg);
  CommandDecision submit_command(const heave::command_t& msg);
  bool pop_trial(heave::trial_t& out) noexcept;     // trials completed at period boundaries
  bool pop_raw(heave::raw_sample_t& out) noexcept;  // one per tick when link.raw_samples
  // Latest state for HEAVE_STATUS. Loop timing fields (wake latency, compute, deadline misses) are
  // left 0 for the loop to fill in; version too.
  heave::status_t status_snapshot() const;

  const RigConfig& config() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace heave::rig
