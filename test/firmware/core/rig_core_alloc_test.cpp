// The 1 kHz tick must never allocate: a global operator new hook counts every allocation made
// while RigCore::tick / on_frame run, over 100,000 ticks covering centering, running with a new
// policy every period, stop, a fault and its clearing.
#include <atomic>
#include <cstdlib>
#include <new>
#include <vector>

#include <gtest/gtest.h>

#include "rig_harness.hpp"

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};
}  // namespace

// Replacing the global operators with malloc/free is the standard's own pattern; GCC's
// mismatched-new-delete check does not know these are the replacements.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t n) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop

namespace heave::rig::test {
namespace {

using C = heave::command_t;

struct CountingHarness : Harness {
  long ticks_counted = 0;
  void rt_tick() {
    g_counting = true;
    core.tick(t_us, out);
    rig.handle(core, out, t_us);  // calls core.on_frame for every answer
    g_counting = false;
    ++ticks_counted;
    t_us += 1000;
    heave::trial_t tr;
    while (core.pop_trial(tr)) trials.push_back(tr);
    heave::raw_sample_t r;
    while (core.pop_raw(r)) {
    }
  }
};

TEST(RigCoreAllocation, TickNeverAllocatesOver100kTicks) {
  CountingHarness h;
  h.trials.reserve(1000);
  // The hook itself works (so a zero below means something).
  g_counting = true;
  {
    std::vector<int> probe(3);
    probe[0] = 1;
  }
  g_counting = false;
  ASSERT_EQ(g_allocations.exchange(0), 1);

  h.rt_tick();
  h.rt_tick();  // first contact
  h.command(C::CENTER);
  while (h.state() != heave::status_t::READY && h.ticks_counted < 50000) h.rt_tick();
  ASSERT_EQ(h.state(), std::int8_t{heave::status_t::READY});
  h.policy(heave::Preset::Sine, 1.0, 0.03);
  h.command(C::START);
  const heave::Preset presets[] = {heave::Preset::Triangle, heave::Preset::Square, heave::Preset::Sine};
  int next = 0;
  while (h.ticks_counted < 90000) {
    h.rt_tick();
    if (h.core.wants_next_policy()) h.policy(presets[next++ % 3], 1.0, 0.03);  // non-RT side, not counted
    if (h.ticks_counted % 500 == 0) (void)h.core.status_snapshot();
  }
  h.command(C::STOP);
  for (int i = 0; i < 5000; ++i) h.rt_tick();
  h.rig.loadcell_over_range = true;  // fault path
  for (int i = 0; i < 2000; ++i) h.rt_tick();
  h.rig.loadcell_over_range = false;
  h.command(C::CLEAR_FAULT);
  while (h.ticks_counted < 100000) h.rt_tick();

  EXPECT_EQ(g_allocations.load(), 0) << "allocations inside tick()/on_frame()";
  EXPECT_GE(h.ticks_counted, 100000);
  EXPECT_GT(h.trials.size(), 60u) << "the run really ran";
}

}  // namespace
}  // namespace heave::rig::test
