// The session and the rig's waveform limits (docs/design.md §6.1, §6.2): a learner whose reward
// keeps rising past a limit stops at it and the run goes on; a rig that refuses every policy ends
// the run with its reason instead of repeating one policy for ever.
#include <algorithm>
#include <string>

#include <gtest/gtest.h>

#include "fake_rig.hpp"

namespace heave::session {
namespace {

using testing::FakeRig;

LearnConfig config_of(int flaps) {
  LearnConfig c;
  c.run_id = 91;
  c.stop.max_flaps = flaps;
  c.priming.max_flaps = 0;
  return c;
}

// Found by the 1,000,000-flap demo and the 86,400-flap soak (docs/benchmarks.md "Long runs"): the
// mean walked past the speed limit, and from then on every draw was refused and no trial was told.
TEST(SessionLimits, AMeanDrawnTowardTheSpeedLimitStaysInsideAndTheRunGoesOn) {
  FakeRig rig;
  LearnConfig c = config_of(1500);
  // Sharper waveforms earn more, without end: the optimum is on the limit. A low limit (the sine's
  // peak speed is 2 pi A / T = 0.31 m/s) makes the mean meet it within the run.
  c.policy.limits.max_speed_mps = 0.45;
  rig.limits = c.policy.limits;
  rig.reward_of_shape = [](const Waveform& w) { return 1.0 + w.peak_speed_mps(); };
  Session s(c, nullptr, rig);
  drive(s, rig, 5000);
  ASSERT_EQ(s.phase(), Session::Phase::Done) << s.outcome();
  EXPECT_GT(s.host_rejected(), 0) << "the run never met the limit, so it tests nothing";
  EXPECT_TRUE(s.mean_waveform().validate(c.policy.limits).empty());
  EXPECT_GT(s.mean_waveform().peak_speed_mps(), 0.40) << "the mean should have learned up to the limit";
  EXPECT_GT(s.progress().trials, 1400) << "runs stalled: trials told " << s.progress().trials;
}

TEST(SessionLimits, ARigThatRefusesEveryPolicyEndsTheRunWithItsReason) {
  FakeRig rig;
  for (std::int64_t q = 4; q < 1000; ++q) rig.reject_seq.insert(q);
  Session s(config_of(500), nullptr, rig);
  drive(s, rig, 2000);
  ASSERT_EQ(s.phase(), Session::Phase::Failed) << s.outcome();
  EXPECT_NE(s.outcome().find("refused " + std::to_string(kMaxRigRefusalsInARow) + " policies in a row"),
            std::string::npos)
      << s.outcome();
  EXPECT_NE(s.outcome().find("knots beyond travel (test)"), std::string::npos) << s.outcome();
  EXPECT_EQ(rig.commands.back(), std::int8_t{heave::command_t::STOP});
  EXPECT_LT(rig.sent_seqs.size(), 3u + kMaxRigRefusalsInARow + 2u);
}

}  // namespace
}  // namespace heave::session
