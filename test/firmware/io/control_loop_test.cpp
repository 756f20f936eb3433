// ControlLoop: timing histograms, lockstep answers and timeouts, safe stop on a stop request.
#include "heave/rig/io/control_loop.hpp"

#include <poll.h>

#include <atomic>
#include <thread>

#include <gtest/gtest.h>

#include "heave/canopen/nmt.hpp"
#include "heave/common/can_bus.hpp"
#include "heave/common/clock.hpp"
#include "heave/rig/config.hpp"
#include "heave/rig/faults.hpp"
#include "heave/rig/io/wakeup.hpp"
#include "heave/rig/rig_core.hpp"

#include "../rig_mock.hpp"

namespace heave::rig::io {
namespace {

using namespace std::chrono_literals;

std::string unique_bus(const char* tag) { return std::string("inproc:loop-") + tag + "-" + std::to_string(::getpid()); }

// The four CANopen devices of the RigCore tests' mock (test/firmware/rig_mock.hpp) on a bus, in a
// thread of their own: they answer the boot and every SYNC. A test double of heave-sim's emulator.
class EchoDevices {
 public:
  explicit EchoDevices(const std::string& uri) : bus_(heave::can::open_bus(uri)) {
    devices_.sink = [](void* c, const can_frame& f, std::int64_t) noexcept {
      static_cast<heave::can::Bus*>(c)->send(f);
    };
    devices_.sink_context = bus_.get();
    thread_ = std::thread([this] { run(); });
  }
  ~EchoDevices() {
    stop_ = true;
    thread_.join();
  }
  std::atomic<int> syncs{0};

 private:
  void run() {
    can_frame f;
    std::int64_t now_us = 0;
    while (!stop_) {
      if (!bus_->wait_readable(2ms)) continue;
      while (bus_->receive(f)) {
        if (heave::canopen::parse_sync(f)) {
          ++syncs;
          now_us += 1000;  // device time: a millisecond a SYNC
        }
        devices_.handle_frames(&f, &f + 1, now_us);
      }
    }
  }
  std::unique_ptr<heave::can::Bus> bus_;
  heave::rig::test::MockRig devices_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

LoopOptions lockstep_options() {
  LoopOptions o;
  o.clock = ClockMode::Lockstep;
  o.answer_timeout = 2s;  // generous: the devices are a thread on a loaded machine
  return o;
}

TEST(LatencyHistogram, PercentilesAndExactMaximum) {
  LatencyHistogram h;
  for (int i = 1; i <= 100; ++i) h.add(i - 0.5);  // one sample in each bin 0..99
  auto s = h.summary();
  EXPECT_EQ(s.count, 100);
  EXPECT_DOUBLE_EQ(s.p50_us, 50.0);  // upper edge of the bin holding the 50th sample
  EXPECT_DOUBLE_EQ(s.p99_us, 99.0);
  EXPECT_DOUBLE_EQ(s.max_us, 99.5);
  h.add(12345.0);  // beyond the last bin: counted in overflow, maximum still exact
  s = h.summary();
  EXPECT_DOUBLE_EQ(s.max_us, 12345.0);
  h.clear();
  EXPECT_EQ(h.summary().count, 0);
}

TEST(ControlLoop, PriorityAboveTheIrqThreadsIsRefusedWithTheReason) {
  RigCore core{RigConfig{}};
  auto bus = heave::can::open_bus(unique_bus("prio"));
  LoopOptions o;
  o.rt_priority = 80;
  try {
    ControlLoop loop(core, *bus, o);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("0..49"), std::string::npos) << e.what();
  }
}

TEST(ControlLoop, LockstepWithAnsweringDevicesLosesNoSamples) {
  const std::string uri = unique_bus("echo");
  RigCore core{RigConfig{}};
  auto bus = heave::can::open_bus(uri);
  EchoDevices devices(uri);
  const LoopOptions o = lockstep_options();
  ControlLoop loop(core, *bus, o);
  for (int i = 0; i < 300; ++i) loop.step();
  EXPECT_EQ(core.ticks(), 300);
  const auto st = core.status_snapshot();  // published every 50 ticks at 20 Hz: tick 251
  EXPECT_GT(st.ticks, 200);
  EXPECT_EQ(st.lost_samples, 0);
  EXPECT_EQ(loop.sim_time_us(), 300 * 1000) << "lockstep time is simulated: one tick period per step";
  EXPECT_EQ(loop.compute_total().count, 300);
}

// A bus that stamps every received frame as if the kernel had seen it 300 µs earlier (SO_TIMESTAMP
// on socketcan; the in-process bus has none).
class StampedBus final : public heave::can::Bus {
 public:
  explicit StampedBus(heave::can::Bus& inner) : inner_(inner) {}
  bool send(const can_frame& f) noexcept override { return inner_.send(f); }
  bool receive(can_frame& f) noexcept override {
    if (!inner_.receive(f)) return false;
    rx_us_ = heave::clock::wall_us() - kAge_us;
    return true;
  }
  bool wait_readable(std::chrono::microseconds t) noexcept override { return inner_.wait_readable(t); }
  const heave::can::BusStats& stats() const noexcept override { return inner_.stats(); }
  std::string uri() const override { return inner_.uri(); }
  std::int64_t last_rx_time_us() const noexcept override { return rx_us_; }
  static constexpr std::int64_t kAge_us = 300;

 private:
  heave::can::Bus& inner_;
  std::int64_t rx_us_ = 0;
};

TEST(ControlLoop, MeasuresReceiveToTickFromTheKernelsTimestamps) {
  const std::string uri = unique_bus("stamped");
  RigCore core{RigConfig{}};
  auto inner = heave::can::open_bus(uri);
  StampedBus bus(*inner);
  EchoDevices devices(uri);
  ControlLoop loop(core, bus, lockstep_options());
  for (int i = 0; i < 200; ++i) loop.step();
  const TimingSummary rx = loop.rx_to_tick_total();
  // One sample per tick after the first (whose SYNC nobody had answered yet).
  EXPECT_GE(rx.count, 190);
  EXPECT_LE(rx.count, 200);
  EXPECT_GE(rx.p50_us, StampedBus::kAge_us) << "at least the frames' age when the tick reads the clock";
  ControlLoop plain(core, *inner, lockstep_options());
  plain.step();
  EXPECT_EQ(plain.rx_to_tick_total().count, 0) << "a bus without kernel timestamps records nothing";
}

bool readable(const Wakeup& w) {
  pollfd p{w.fd(), POLLIN, 0};
  return ::poll(&p, 1, 0) == 1;
}

// The LCM thread sleeps between statuses; the loop must wake it before the raw queue overflows,
// and once per crossing, not on every tick above the mark.
TEST(ControlLoop, WakesTheLinkOnceWhenTheRawQueueReachesAQuarter) {
  const std::string uri = unique_bus("rawwake");
  RigCore core{RigConfig{}};  // raw_samples on: one sample queued per tick
  auto bus = heave::can::open_bus(uri);
  EchoDevices devices(uri);
  const LoopOptions o = lockstep_options();
  ControlLoop loop(core, *bus, o);
  Wakeup wakeup;
  loop.set_link_wakeup(&wakeup);
  const auto mark = static_cast<int>(RigCore::raw_capacity() / 4);
  for (int i = 0; i < mark - 1; ++i) loop.step();
  EXPECT_FALSE(readable(wakeup)) << core.raw_waiting() << " samples waiting, below the mark " << mark;
  loop.step();
  ASSERT_EQ(core.raw_waiting(), static_cast<std::size_t>(mark));
  EXPECT_TRUE(wakeup.drain()) << "the tick that reached the mark must signal";
  for (int i = 0; i < 100; ++i) loop.step();
  EXPECT_FALSE(readable(wakeup)) << "signalled again while still above the mark";
  heave::raw_sample_t r;
  while (core.pop_raw(r)) {
  }  // the link drained the queue
  for (int i = 0; i < mark; ++i) loop.step();
  EXPECT_TRUE(wakeup.drain()) << "a second crossing must signal again";
  EXPECT_EQ(core.trials_waiting(), 0u) << "at rest (READY) no trial is produced";
}

// Nobody drains the raw queue: the tick never blocks on it, and what it cannot queue is counted
// (heave-rig prints it at exit), not silently lost.
TEST(ControlLoop, ARawQueueNobodyDrainsCountsWhatTheTickDropped) {
  const std::string uri = unique_bus("rawfull");
  RigCore core{RigConfig{}};  // raw_samples on: one sample queued per tick
  auto bus = heave::can::open_bus(uri);
  EchoDevices devices(uri);
  ControlLoop loop(core, *bus, lockstep_options());
  const auto capacity = static_cast<std::int64_t>(RigCore::raw_capacity());
  for (std::int64_t i = 0; i < capacity; ++i) loop.step();
  EXPECT_EQ(core.dropped_raw(), 0) << "the queue holds exactly its capacity";
  const std::int64_t queued = static_cast<std::int64_t>(core.raw_waiting());
  for (int i = 0; i < 250; ++i) loop.step();
  EXPECT_EQ(static_cast<std::int64_t>(core.raw_waiting()), queued) << "a full queue stays full";
  EXPECT_EQ(core.dropped_raw(), core.ticks() - queued) << "every tick's sample is queued or counted";
  EXPECT_EQ(core.dropped_trials(), 0) << "at rest (READY) no trial is produced";
}

TEST(ControlLoop, LockstepTimeoutCountsLostSamplesAndFaults) {
  const std::string uri = unique_bus("silent");
  RigConfig cfg;
  RigCore core{cfg};
  auto bus = heave::can::open_bus(uri);
  const LoopOptions o = lockstep_options();
  ControlLoop loop(core, *bus, o);
  {
    EchoDevices devices(uri);  // the boot, then first contact: from now on silence counts (rig_core.hpp)
    for (int i = 0; i < 2000 && !core.booted(); ++i) loop.step();
    ASSERT_TRUE(core.booted());
    for (int i = 0; i < 30; ++i) loop.step();
  }
  ASSERT_EQ(core.state(), std::int8_t{heave::status_t::IDLE});
  // The devices are gone: each step waits answer_timeout, then the core counts the samples lost.
  ControlLoop quick(core, *bus, [] {
    LoopOptions q;
    q.clock = ClockMode::Lockstep;
    q.answer_timeout = 200us;
    return q;
  }());
  // Past the limit and past the next status publication (every 50 ticks at 20 Hz).
  for (int i = 0; i < 120; ++i) quick.step();
  EXPECT_EQ(core.state(), std::int8_t{heave::status_t::FAULT});
  EXPECT_TRUE(core.drive_disabled());
  const auto st = core.status_snapshot();
  EXPECT_GE(st.lost_samples, cfg.safety.lost_samples_limit);
  EXPECT_EQ(st.fault_code, static_cast<std::int32_t>(FaultCode::SensorTimeout)) << st.fault_message;
}

TEST(ControlLoop, StopRequestEndsInASafeStateWithTheDriveDisabled) {
  const std::string uri = unique_bus("stop");
  RigCore core{RigConfig{}};
  auto bus = heave::can::open_bus(uri);
  EchoDevices devices(uri);
  const LoopOptions o = lockstep_options();
  ControlLoop loop(core, *bus, o);
  std::atomic<bool> stop{false};
  for (int i = 0; i < 50; ++i) loop.step();
  stop = true;
  EXPECT_TRUE(loop.run(stop));
  EXPECT_TRUE(core.drive_disabled());
  EXPECT_TRUE(core.safe_to_exit());
}

TEST(ControlLoop, RealtimeRunMeasuresEveryTickAndPublishesTiming) {
  RigCore core{RigConfig{}};
  auto bus = heave::can::open_bus(unique_bus("rt"));
  LoopOptions o;
  o.clock = ClockMode::Realtime;
  o.lock_memory = false;
  o.duration_s = 0.2;
  ControlLoop loop(core, *bus, o);
  std::atomic<bool> stop{false};
  loop.run(stop);
  const auto w = loop.wake_latency_total();
  EXPECT_EQ(w.count, loop.iterations()) << "every realtime tick records its wake-up latency";
  EXPECT_GT(w.count, 0);
  EXPECT_LE(w.p50_us, w.p99_us);
  EXPECT_LE(w.p99_us, w.max_us);
  heave::status_t st{};
  loop.decorate_status(st);
  EXPECT_EQ(st.deadline_misses, loop.deadline_misses());
  EXPECT_GE(st.wake_latency_max_us, st.wake_latency_p50_us);
}

}  // namespace
}  // namespace heave::rig::io
