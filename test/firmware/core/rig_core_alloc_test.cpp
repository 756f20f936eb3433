// The 1 kHz tick must never allocate: a global operator new hook (allocation_counter.hpp) counts
// every allocation made while RigCore::tick / on_frame run, over 100,000 ticks covering centering,
// running with a new policy every period, stop, a fault and its clearing.
#include <vector>

#include <gtest/gtest.h>

#include "heave/test/allocation_counter.hpp"

#include "rig_harness.hpp"

namespace heave::rig::test {
namespace {

using C = heave::command_t;

struct CountingHarness : Harness {
  long ticks_counted = 0;
  long allocations = 0;  // inside tick()/on_frame() over every rt_tick
  void rt_tick() {
    {
      heave::test::CountingAllocations counting;
      core.tick(t_us, out);
      rig.handle(core, out, t_us);  // calls core.on_frame for every answer
    }
    allocations += heave::test::allocations();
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
  {
    heave::test::CountingAllocations counting;
    std::vector<int> probe(3);
    probe[0] = 1;
  }
  ASSERT_EQ(heave::test::allocations(), 1);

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

  EXPECT_EQ(h.allocations, 0) << "allocations inside tick()/on_frame()";
  EXPECT_GE(h.ticks_counted, 100000);
  EXPECT_GT(h.trials.size(), 60u) << "the run really ran";
}

}  // namespace
}  // namespace heave::rig::test
