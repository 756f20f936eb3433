#include "heave/rig/io/control_loop.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <time.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <thread>

#include "heave/common/clock.hpp"
#include "heave/common/error.hpp"
#include "heave/rig/io/wakeup.hpp"
#include "heave/rig/rig_core.hpp"

namespace heave::rig::io {
namespace {

using heave::clock::mono_ns;

timespec to_timespec(std::int64_t ns) noexcept {
  return timespec{static_cast<time_t>(ns / 1000000000), static_cast<long>(ns % 1000000000)};
}

// Touch a stack region once after mlockall so the tick never page-faults on a fresh stack page.
void prefault_stack() noexcept {
  volatile unsigned char buf[64 * 1024];
  for (std::size_t i = 0; i < sizeof buf; i += 4096) buf[i] = 0;
}

}  // namespace

void LatencyHistogram::add(double us) noexcept {
  if (!(us >= 0)) us = 0;  // NaN or a clock step backwards counts as zero latency
  const int bin = us >= kBins ? kBins : static_cast<int>(us);
  ++bins_[static_cast<std::size_t>(bin)];
  ++count_;
  if (us > max_us_) max_us_ = us;
}

void LatencyHistogram::clear() noexcept {
  bins_.fill(0);
  count_ = 0;
  max_us_ = 0;
}

TimingSummary LatencyHistogram::summary() const noexcept {
  TimingSummary s;
  s.count = count_;
  s.max_us = max_us_;
  if (count_ == 0) return s;
  // Percentile = upper edge of the bin holding it, capped by the true maximum.
  const auto rank = [&](double q) {
    const auto target = static_cast<std::int64_t>(std::ceil(q * static_cast<double>(count_)));
    std::int64_t seen = 0;
    for (int b = 0; b <= kBins; ++b) {
      seen += bins_[static_cast<std::size_t>(b)];
      if (seen >= target) return std::min(static_cast<double>(b + 1), max_us_);
    }
    return max_us_;
  };
  s.p50_us = rank(0.50);
  s.p99_us = rank(0.99);
  return s;
}

ControlLoop::ControlLoop(RigCore& core, can::Bus& bus, LoopOptions options) : core_(core), bus_(bus), opt_(options) {
  const double period_s = core_.config().control.tick_period_s;
  tick_period_ns_ = static_cast<std::int64_t>(std::llround(period_s * 1e9));
  const double status_hz = core_.config().link.status_rate_hz;
  interval_ticks_ = std::max(1, static_cast<int>(std::lround(1.0 / (status_hz * period_s))));
  if (opt_.rt_priority < 0 || opt_.rt_priority > kMaxRtPriority)
    throw std::invalid_argument("SCHED_FIFO priority " + std::to_string(opt_.rt_priority) + " is outside 0.." +
                                std::to_string(kMaxRtPriority) +
                                " (0 = off; the cap keeps the loop below the kernel's IRQ threads at 50)");
  if (opt_.cpu >= CPU_SETSIZE)
    throw std::invalid_argument("CPU " + std::to_string(opt_.cpu) + " is outside 0.." +
                                std::to_string(CPU_SETSIZE - 1) + " (-1 = no affinity)");
}

std::string ControlLoop::setup_realtime() {
  std::string warnings;
  // SCHED_OTHER threads sleep up to 50 µs past their deadline by default (timer slack, to batch
  // wake-ups); the loop wants its absolute deadline, so ask for the minimum (SCHED_FIFO has none).
  if (prctl(PR_SET_TIMERSLACK, 1UL, 0UL, 0UL, 0UL) != 0)
    warnings += std::string("prctl(PR_SET_TIMERSLACK) failed: ") + std::strerror(errno) + ". ";
  if (opt_.lock_memory) {
    if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0)
      warnings += std::string("mlockall(MCL_CURRENT|MCL_FUTURE) failed: ") + std::strerror(errno) +
                  " (raise RLIMIT_MEMLOCK: ulimit -l unlimited, or LimitMEMLOCK=infinity in the unit); "
                  "page faults may then delay ticks. ";
    prefault_stack();
  }
  if (opt_.rt_priority > 0) {
    sched_param sp{};
    sp.sched_priority = opt_.rt_priority;
    if (const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp); rc != 0)
      throw heave::Error("SCHED_FIFO priority " + std::to_string(opt_.rt_priority) + " refused: " + std::strerror(rc) +
                         " (needs CAP_SYS_NICE or an rtprio limit: ulimit -r " + std::to_string(opt_.rt_priority) +
                         "); drop --rt-priority to run without it");
  }
  if (opt_.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(static_cast<unsigned>(opt_.cpu), &set);
    if (const int rc = pthread_setaffinity_np(pthread_self(), sizeof set, &set); rc != 0)
      throw heave::Error("pinning the loop to CPU " + std::to_string(opt_.cpu) + " failed: " + std::strerror(rc) +
                         " (is that CPU online and allowed?)");
  }
  return warnings;
}

void ControlLoop::drain_bus(std::int64_t now_us) noexcept {
  std::array<can_frame, 16> batch;
  for (;;) {
    const std::size_t n = bus_.receive_many(batch.data(), batch.size());
    for (std::size_t i = 0; i < n; ++i) core_.on_frame(batch[i], now_us);
    if (n < batch.size()) return;  // nothing more was waiting
  }
}

void ControlLoop::wait_for_answers() noexcept {
  const auto deadline = std::chrono::steady_clock::now() + opt_.answer_timeout;
  while (!core_.all_answered()) {
    const auto left =
        std::chrono::duration_cast<std::chrono::microseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0 || !bus_.wait_readable(left)) return;  // the core counts them as lost
    drain_bus(sim_now_us_);
  }
  answers_drained_ = true;
}

void ControlLoop::wait_for_policy(const std::atomic<bool>& stop) noexcept {
  if (!core_.wants_next_policy()) {
    policy_wait_gave_up_ = false;
    return;
  }
  // Waited out once at this boundary: tick on so the period repeats (POLICY_LATE) and the host
  // watchdog can see the time pass, instead of waiting again before every remaining tick.
  if (policy_wait_gave_up_) return;
  const auto deadline = std::chrono::steady_clock::now() + opt_.wait_policy_timeout;
  while (core_.wants_next_policy() && !stop.load(std::memory_order_relaxed) &&
         std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::microseconds(200));  // between ticks: simulated time stands still
  policy_wait_gave_up_ = core_.wants_next_policy();
}

void ControlLoop::tick_and_send() noexcept {
  const std::int64_t now_us = opt_.clock == ClockMode::Lockstep ? sim_now_us_ : mono_ns() / 1000;
  // Lockstep: the answers were just read to the end and the devices send nothing unasked, so a
  // second look would only cost a system call (a tenth of a lockstep tick).
  if (!answers_drained_) drain_bus(now_us);
  answers_drained_ = false;
  record_rx_latency();
  FrameOutbox out;
  core_.tick(now_us, out);
  bus_.send_many(out.begin(), out.count);  // SYNC + drive command in one burst
  wake_link();
  ++iterations_;
  if (opt_.clock == ClockMode::Lockstep) sim_now_us_ += tick_period_ns_ / 1000;
}

// One signal per finished trial (published at once: the host's next policy waits on it) and one
// per crossing of a quarter of the raw-sample queue (drained long before it fills, even in
// lockstep far above real time); the LCM thread sleeps in between.
void ControlLoop::wake_link() noexcept {
  if (link_wakeup_ == nullptr) return;
  const std::size_t trials = core_.trials_waiting();
  const bool raw_high = core_.raw_waiting() >= RigCore::raw_capacity() / 4;
  if (trials > trials_waiting_ || (raw_high && !raw_wake_sent_)) link_wakeup_->notify();
  trials_waiting_ = trials;
  raw_wake_sent_ = raw_high;
}

void ControlLoop::await_answers() noexcept {
  if (opt_.clock == ClockMode::Lockstep) wait_for_answers();
}

void ControlLoop::step() noexcept {
  const std::int64_t t0 = mono_ns();
  tick_and_send();
  await_answers();
  // Lockstep has no deadline: record the iteration time (tick plus the devices' answer) only.
  if (opt_.clock == ClockMode::Lockstep) record(0.0, static_cast<double>(mono_ns() - t0) / 1000.0);
}

// Both clocks are CLOCK_REALTIME; one sample per tick that has a frame it did not count yet.
void ControlLoop::record_rx_latency() noexcept {
  const std::int64_t rx_us = bus_.last_rx_time_us();
  if (rx_us <= 0 || rx_us == last_rx_us_) return;
  last_rx_us_ = rx_us;
  rx_to_tick_.add(static_cast<double>(heave::clock::wall_us() - rx_us));
}

void ControlLoop::record(double wake_us, double compute_us) noexcept {
  wake_interval_.add(wake_us);
  wake_total_.add(wake_us);
  compute_interval_.add(compute_us);
  compute_total_.add(compute_us);
  if (wake_interval_.count() >= interval_ticks_) {
    const TimingSummary w = wake_interval_.summary(), c = compute_interval_.summary();
    pub_wake_p50_.store(static_cast<float>(w.p50_us), std::memory_order_relaxed);
    pub_wake_p99_.store(static_cast<float>(w.p99_us), std::memory_order_relaxed);
    pub_wake_max_.store(static_cast<float>(w.max_us), std::memory_order_relaxed);
    pub_compute_max_.store(static_cast<float>(c.max_us), std::memory_order_relaxed);
    wake_interval_.clear();
    compute_interval_.clear();
  }
}

bool ControlLoop::run(const std::atomic<bool>& stop) {
  const std::int64_t start_ns = mono_ns();
  const auto duration_ns = static_cast<std::int64_t>(opt_.duration_s * 1e9);
  std::int64_t deadline_ns = start_ns + tick_period_ns_;
  std::int64_t shutdown_started_ns = -1;
  for (;;) {
    const bool want_stop =
        stop.load(std::memory_order_relaxed) || (duration_ns > 0 && mono_ns() - start_ns >= duration_ns);
    if (want_stop && shutdown_started_ns < 0) {
      shutdown_started_ns = mono_ns();
      core_.request_shutdown();
    }
    if (shutdown_started_ns >= 0) {
      if (core_.safe_to_exit()) return true;
      if (mono_ns() - shutdown_started_ns > opt_.shutdown_timeout.count() * 1000000) return core_.drive_disabled();
    }
    if (opt_.clock == ClockMode::Lockstep) {
      if (opt_.wait_policy && shutdown_started_ns < 0) wait_for_policy(stop);
      step();
      continue;
    }
    const timespec ts = to_timespec(deadline_ns);
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    }
    const std::int64_t woke_ns = mono_ns();
    step();
    const std::int64_t done_ns = mono_ns();
    record(static_cast<double>(woke_ns - deadline_ns) / 1000.0, static_cast<double>(done_ns - woke_ns) / 1000.0);
    deadline_ns += tick_period_ns_;
    if (done_ns > deadline_ns) {  // overran into the next period: count it and skip, never burst to catch up
      const std::int64_t behind = (done_ns - deadline_ns) / tick_period_ns_ + 1;
      misses_.fetch_add(behind, std::memory_order_relaxed);
      deadline_ns += behind * tick_period_ns_;
    }
  }
}

void ControlLoop::decorate_status(heave::status_t& st) const noexcept {
  st.wake_latency_p50_us = pub_wake_p50_.load(std::memory_order_relaxed);
  st.wake_latency_p99_us = pub_wake_p99_.load(std::memory_order_relaxed);
  st.wake_latency_max_us = pub_wake_max_.load(std::memory_order_relaxed);
  st.compute_max_us = pub_compute_max_.load(std::memory_order_relaxed);
  st.deadline_misses = misses_.load(std::memory_order_relaxed);
}

}  // namespace heave::rig::io
