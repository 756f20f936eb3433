// The closed loop makes no heap allocation per tick: loop + inproc bus + RigCore (and the plant and
// device emulator on the other side) over 100,000 lockstep ticks while running the sine preset.
// Its own binary because it replaces the global operator new with a counting one.
#include <atomic>
#include <cstdlib>
#include <new>
#include <vector>

#include <gtest/gtest.h>

#include "heave/simrig/sim_rig.hpp"

namespace {
std::atomic<long> g_allocations{0};
std::atomic<bool> g_counting{false};
}  // namespace

// Counting replacements of the global allocation functions. noinline: GCC otherwise inlines them
// into call sites and (wrongly) reports free() on memory from operator new.
[[gnu::noinline]] void* operator new(std::size_t n) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
[[gnu::noinline]] void* operator new[](std::size_t n) { return operator new(n); }
[[gnu::noinline]] void operator delete(void* p) noexcept { std::free(p); }
[[gnu::noinline]] void operator delete[](void* p) noexcept { std::free(p); }
[[gnu::noinline]] void operator delete(void* p, std::size_t) noexcept { std::free(p); }
[[gnu::noinline]] void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace heave::simrig {
namespace {

TEST(RigPlantAllocations, NoHeapAllocationInTheTickOver100000Ticks) {
  SimRigOptions o;
  o.rig = heave::rig::load_config(HEAVE_RIG_CONFIG_FILE);
  SimRig rig(o);
  ASSERT_TRUE(rig.center());
  const auto w = heave::Waveform::from_preset(heave::Preset::Sine, 1.0, 0.03);
  ASSERT_TRUE(rig.policy(1, w).accepted);
  ASSERT_TRUE(rig.command(heave::command_t::START).accepted);
  {  // the hook itself works: an allocation inside the window is counted
    g_counting.store(true);
    auto* probe = new std::vector<int>(3);
    g_counting.store(false);
    delete probe;
    ASSERT_EQ(g_allocations.exchange(0), 2);
  }
  long seen = 0;
  for (int i = 0; i < 100000; ++i) {
    // The host's next policy every period (LCM side, outside the tick), as a learning run would,
    // so the host watchdog stays fed.
    if (i % 1000 == 500) {
      ASSERT_TRUE(rig.policy(2 + i / 1000, w).accepted);
    }
    g_counting.store(true);
    rig.step_rt();
    g_counting.store(false);
    seen = g_allocations.load();
    if (seen != 0) break;
    rig.drain();  // trials and raw samples leave through the LCM side; not part of the tick
  }
  EXPECT_EQ(seen, 0) << "heap allocations inside the tick";
  EXPECT_EQ(rig.state(), std::int8_t{heave::status_t::RUNNING}) << "the rig kept running the whole time";
  EXPECT_GE(rig.trials().size(), 95u);
}

}  // namespace
}  // namespace heave::simrig
