// The closed loop makes no heap allocation per tick: loop + inproc bus + RigCore (and the plant and
// device emulator on the other side) over 100,000 lockstep ticks while running the sine preset.
// Its own binary because it replaces the global operator new with a counting one
// (allocation_counter.hpp).
#include <vector>

#include <gtest/gtest.h>

#include "heave/simrig/sim_rig.hpp"
#include "heave/test/allocation_counter.hpp"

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
    heave::test::start_counting();
    auto* probe = new std::vector<int>(3);
    heave::test::stop_counting();
    delete probe;
    ASSERT_EQ(heave::test::allocations(), 2);
  }
  long seen = 0;
  for (int i = 0; i < 100000; ++i) {
    // The host's next policy every period (LCM side, outside the tick), as a learning run would,
    // so the host watchdog stays fed.
    if (i % 1000 == 500) {
      ASSERT_TRUE(rig.policy(2 + i / 1000, w).accepted);
    }
    heave::test::start_counting();
    rig.step_rt();
    heave::test::stop_counting();
    seen = heave::test::allocations();
    if (seen != 0) break;
    rig.drain();  // trials and raw samples leave through the LCM side; not part of the tick
  }
  EXPECT_EQ(seen, 0) << "heap allocations inside the tick";
  EXPECT_EQ(rig.state(), std::int8_t{heave::status_t::RUNNING}) << "the rig kept running the whole time";
  EXPECT_GE(rig.trials().size(), 95u);
}

}  // namespace
}  // namespace heave::simrig
