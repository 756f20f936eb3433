// ControlLoop: the 1 kHz loop around RigCore (docs/design.md §4.2, §4.4): receive every frame -> core.on_frame,
// core.tick, send the outbox; then
//   realtime: sleep to the next absolute deadline (clock_nanosleep, CLOCK_MONOTONIC, TIMER_ABSTIME);
//   lockstep: wait only until every device answered the SYNC (bus wait_readable, with a timeout that
//             the core counts as lost samples), so simulated time runs as fast as the plant.
// Wake-up latency, compute time and deadline misses go into fixed histograms (no allocation) and are
// published through atomics for HEAVE_STATUS. A stop request (SIGINT/SIGTERM) asks the core for a
// safe stop and the loop keeps ticking until the core says it is safe to exit.
#pragma once

#include <array>
#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <string>

#include "heave/common/can_bus.hpp"
#include "heave/status_t.hpp"

namespace heave::rig {
class RigCore;
}  // namespace heave::rig

namespace heave::rig::io {

class Wakeup;

enum class ClockMode { Realtime, Lockstep };

struct LoopOptions {
  ClockMode clock = ClockMode::Realtime;
  bool wait_policy = false;  // lockstep: at a boundary, wait for the host's next policy
  bool lock_memory = true;   // mlockall(MCL_CURRENT | MCL_FUTURE) in realtime mode
  int rt_priority = 0;       // SCHED_FIFO priority, 0 = stay SCHED_OTHER; capped at kMaxRtPriority
  int cpu = -1;              // pin the loop thread to this CPU, -1 = no affinity
  std::chrono::microseconds answer_timeout{100000};      // lockstep: wait this long for the PDOs
  std::chrono::milliseconds wait_policy_timeout{10000};  // --wait-policy gives up after this (POLICY_LATE)
  std::chrono::milliseconds shutdown_timeout{30000};     // safe stop must finish within this
  double duration_s = 0.0;  // stop by itself after this much loop time, 0 = run until stopped
};

// Threaded IRQ handlers run at SCHED_FIFO 50 (PREEMPT_RT's default). The loop must stay below them:
// it waits for the CAN controller's interrupt to deliver the PDOs, so starving that IRQ thread would
// make the loop miss its own samples. 49 is the highest priority that is still below.
inline constexpr int kMaxRtPriority = 49;

// Summary of one timing histogram [us].
struct TimingSummary {
  double p50_us = 0, p99_us = 0, max_us = 0;
  std::int64_t count = 0;
};

// Fixed-size histogram with 1 µs bins up to kBins µs (and one overflow bin); the maximum is exact.
class LatencyHistogram {
 public:
  static constexpr int kBins = 2000;
  void add(double us) noexcept;
  void clear() noexcept;
  TimingSummary summary() const noexcept;
  std::int64_t count() const noexcept { return count_; }

 private:
  std::array<std::uint32_t, kBins + 1> bins_{};
  std::int64_t count_ = 0;
  double max_us_ = 0;
};

class ControlLoop {
 public:
  ControlLoop(RigCore& core, can::Bus& bus, LoopOptions options);

  // Realtime setup (non-RT): mlockall, SCHED_FIFO, affinity. Returns warnings for what could not be
  // done but is not required; throws std::runtime_error for what was asked for and failed.
  std::string setup_realtime();
  // Runs until `stop` becomes true and the core is safe to exit (or duration_s passed).
  // Returns true when the loop ended in a safe state (drive disabled or holding).
  bool run(const std::atomic<bool>& stop);
  // One iteration (frames in, tick, frames out, lockstep wait); exposed for tests and benches.
  void step() noexcept;
  // The two halves of a lockstep step, for one-thread compositions (`heave simulate`, integration
  // tests) that let the device emulator answer in between: tick_and_send() then, after the devices
  // polled the bus, await_answers() (returns at once when every answer is already waiting).
  void tick_and_send() noexcept;
  void await_answers() noexcept;
  // The LCM thread's wake-up (LcmLink::wakeup()): after a tick that finished a trial, or that
  // filled the raw-sample queue to a quarter, the loop signals it. Set before run(); null = none.
  void set_link_wakeup(Wakeup* wakeup) noexcept { link_wakeup_ = wakeup; }

  // Thread-safe: fills the loop's status fields (wake latency p50/p99/max of the last interval,
  // compute max, deadline misses).
  void decorate_status(heave::status_t& st) const noexcept;
  // Whole-run summaries (read after run() returns).
  TimingSummary wake_latency_total() const noexcept { return wake_total_.summary(); }
  TimingSummary compute_total() const noexcept { return compute_total_.summary(); }
  // Kernel receive time of the newest frame (SO_TIMESTAMP) to the tick that used it; empty on a
  // backend without kernel timestamps (docs/heave-rig.md, "Running on a real CAN interface").
  TimingSummary rx_to_tick_total() const noexcept { return rx_to_tick_.summary(); }
  std::int64_t deadline_misses() const noexcept { return misses_.load(std::memory_order_relaxed); }
  std::int64_t iterations() const noexcept { return iterations_; }
  std::int64_t sim_time_us() const noexcept { return sim_now_us_; }

 private:
  void drain_bus(std::int64_t now_us) noexcept;
  void wait_for_answers() noexcept;
  void wait_for_policy(const std::atomic<bool>& stop) noexcept;
  void record(double wake_us, double compute_us) noexcept;
  void record_rx_latency() noexcept;
  void wake_link() noexcept;

  RigCore& core_;
  can::Bus& bus_;
  LoopOptions opt_;
  std::int64_t sim_now_us_ = 0;
  std::int64_t iterations_ = 0;
  Wakeup* link_wakeup_ = nullptr;
  std::size_t trials_waiting_ = 0;    // at the last wake_link(): a larger count is a new trial
  bool raw_wake_sent_ = false;        // the raw queue stood above the mark at the last wake_link()
  bool answers_drained_ = false;      // lockstep: every device answered and the bus was read empty
  bool policy_wait_gave_up_ = false;  // --wait-policy timed out at this boundary: run it late, once
  std::int64_t tick_period_ns_;
  int interval_ticks_;  // ticks per published timing interval

  LatencyHistogram wake_interval_, compute_interval_, wake_total_, compute_total_, rx_to_tick_;
  std::int64_t last_rx_us_ = 0;  // the newest frame's kernel time already counted
  std::atomic<float> pub_wake_p50_{0}, pub_wake_p99_{0}, pub_wake_max_{0}, pub_compute_max_{0};
  std::atomic<std::int64_t> misses_{0};
};

}  // namespace heave::rig::io
