// SessionRig (session_rig.hpp): a SimRig as a learning session's rig. A short session finishes on
// its budget with the rig's trials in order, a policy the rig refuses is counted with its reason,
// run() reports a too-short time limit, and the simulated clock makes a run reproducible bit for
// bit (as `heave demo` and test/e2e/learning_test.cpp rely on).
#include "heave/simrig/session_rig.hpp"

#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "heave/common/rig_spec.hpp"
#include "heave/session/run_directory.hpp"

namespace heave::simrig {
namespace {

namespace fs = std::filesystem;
constexpr int kFlaps = 20;

session::LearnConfig learn_config() {
  session::LearnConfig c;
  c.run_id = 3;
  c.policy.period_s = rig_spec::kNominalPeriod_s;
  c.policy.amplitude_m = rig_spec::kNominalAmplitude_m;
  c.stop.max_flaps = kFlaps;
  return c;
}

struct Outcome {
  bool in_time = false;
  session::Session::Phase phase = session::Session::Phase::WaitRig;
  std::string outcome;
  double sim_time_s = 0.0;
  std::int64_t rejected = 0;
  std::vector<heave::trial_t> trials;  // as the session logged them
  std::set<std::int64_t> policy_seqs;  // every policy it sent
  std::int64_t trials_told = 0;        // trials told to the learner
  std::string learner_state;
  std::int64_t priming_flaps = 0;  // logged before the budget's flaps (docs/design.md §6.2)
};

Outcome run(std::uint64_t seed, double noise,
            double max_sim_s = rig_spec::kNominalPeriod_s * (2.0 * kFlaps + session::kPrimingMaxFlaps + 200.0)) {
  const fs::path d = fs::temp_directory_path() / ("heave_session_rig_" + std::to_string(::getpid()));
  fs::remove_all(d);
  SessionRigOptions o;
  o.seed = seed;
  o.noise_level = noise;
  SessionRig rig(o);
  Outcome r;
  {
    auto dir = session::RunDirectory::create(d, learn_config());
    dir->set_durable(false);
    session::Session s(learn_config(), dir.get(), rig, nullptr);
    r.in_time = rig.run(s, max_sim_s);
    r.phase = s.phase();
    r.outcome = s.outcome();
    r.trials_told = s.progress().trials;
    r.learner_state = s.learner().save();
    r.priming_flaps = s.progress().priming_flaps;
  }
  r.sim_time_s = rig.sim_time_s();
  r.rejected = rig.rejected_policies();
  for (const auto& e : session::RunDirectory::read_log(d / session::RunDirectory::kLogFile)) {
    if (e.kind == session::LoggedEvent::Kind::Trial) r.trials.push_back(e.trial);
    if (e.kind == session::LoggedEvent::Kind::Policy) r.policy_seqs.insert(e.policy.seq);
  }
  fs::remove_all(d);
  return r;
}

TEST(SessionRig, ANoiseFreeSessionRunsToItsBudgetWithTheRigsTrialsInOrder) {
  const Outcome r = run(1, 0.0);
  ASSERT_TRUE(r.in_time);
  EXPECT_EQ(r.phase, session::Session::Phase::Done) << r.outcome;
  EXPECT_NE(r.outcome.find("flap budget of 20"), std::string::npos) << r.outcome;
  EXPECT_EQ(r.rejected, 0);
  // Priming's flaps (at least two 5-flap windows), then the budget's, each a period of simulated
  // time, after bring-up (centring takes some).
  EXPECT_GE(r.priming_flaps, 10);
  ASSERT_EQ(r.trials.size(), static_cast<std::size_t>(kFlaps + r.priming_flaps));
  EXPECT_GT(r.sim_time_s, static_cast<double>(r.trials.size()) * rig_spec::kNominalPeriod_s);
  for (std::size_t i = 0; i < r.trials.size(); ++i) {
    const heave::trial_t& t = r.trials[i];
    EXPECT_EQ(t.trial_index, static_cast<std::int64_t>(i)) << "no gaps, no repeats";
    EXPECT_EQ(t.run_id, 3);
    EXPECT_TRUE(r.policy_seqs.count(t.policy_seq)) << "trial " << i << " ran seq " << t.policy_seq << ", never sent";
    EXPECT_EQ(t.flags & heave::trial_t::POLICY_LATE, 0) << "in lockstep no policy is late (trial " << i << ")";
    EXPECT_GT(t.reward, 0.0) << i;
    EXPECT_NEAR(t.period_s, 1.0, 1e-9) << i;
    if (i > 0) {
      EXPECT_GT(t.policy_seq, r.trials[i - 1].policy_seq)
          << "one flap per policy (priming's too): a new seq every period";
      EXPECT_GT(t.utime, r.trials[i - 1].utime);
    }
  }
  EXPECT_EQ(r.trials_told, kFlaps) << "priming flaps are no trials";
}

TEST(SessionRig, TheSameSeedRunsBitForBitAndAnotherDoesNot) {
  const Outcome a = run(7, 1.0), b = run(7, 1.0), c = run(8, 1.0);
  ASSERT_TRUE(a.in_time && b.in_time && c.in_time);
  ASSERT_EQ(a.trials.size(), b.trials.size());
  for (std::size_t i = 0; i < a.trials.size(); ++i) {
    EXPECT_EQ(std::bit_cast<std::uint64_t>(a.trials[i].reward), std::bit_cast<std::uint64_t>(b.trials[i].reward)) << i;
    EXPECT_EQ(std::bit_cast<std::uint64_t>(a.trials[i].distance_m),
              std::bit_cast<std::uint64_t>(b.trials[i].distance_m));
    EXPECT_EQ(std::bit_cast<std::uint64_t>(a.trials[i].work_J), std::bit_cast<std::uint64_t>(b.trials[i].work_J));
    EXPECT_EQ(a.trials[i].policy_seq, b.trials[i].policy_seq);
    EXPECT_EQ(a.trials[i].utime, b.trials[i].utime) << "rig time is simulated time";
  }
  EXPECT_EQ(a.learner_state, b.learner_state);
  EXPECT_EQ(std::bit_cast<std::uint64_t>(a.sim_time_s), std::bit_cast<std::uint64_t>(b.sim_time_s));
  ASSERT_FALSE(c.trials.empty());
  EXPECT_NE(a.trials.back().reward, c.trials.back().reward) << "the plant's noise seed must matter";
}

// As heave-rig --raw: every tick's sample reaches Session::on_raw, whose [log] filter keeps them all
// at raw_every_flaps = 1, in tick order with no gap, and the measured signals are the plant's.
TEST(SessionRig, EveryTicksRawSampleReachesTheRunDirectory) {
  const fs::path d = fs::temp_directory_path() / ("heave_session_rig_raw_" + std::to_string(::getpid()));
  fs::remove_all(d);
  session::LearnConfig c = learn_config();
  c.stop.max_flaps = 3;
  c.log.raw_every_flaps = 1;
  SessionRigOptions o;
  o.noise_level = 0.0;
  o.after_finish_s = 2.0;
  SessionRig rig(o);
  {
    auto dir = session::RunDirectory::create(d, c);
    dir->set_durable(false);
    session::Session s(c, dir.get(), rig, nullptr);
    ASSERT_TRUE(rig.run(s, 200.0));
  }
  const auto raw = session::RunDirectory::read_raw(d / session::RunDirectory::kLogFile);
  fs::remove_all(d);
  ASSERT_GT(raw.size(), 1000u);
  const double ticks = rig.sim_time_s() / rig_spec::kTick_s;
  EXPECT_NEAR(static_cast<double>(raw.size()), ticks, 2.0) << "every tick, the stop's 2 s too";
  double max_abs_z = 0.0, max_abs_force = 0.0;
  constexpr std::int8_t kRunning = heave::status_t::RUNNING;
  int running = 0;
  for (std::size_t i = 1; i < raw.size(); ++i) {
    EXPECT_EQ(raw[i].tick, raw[i - 1].tick + 1) << i;
    if (raw[i].state != kRunning) continue;  // z is centred once centring has found the centre
    max_abs_z = std::max(max_abs_z, std::abs(raw[i].z_m));
    max_abs_force = std::max(max_abs_force, std::abs(raw[i].force_N));
    ++running;
  }
  EXPECT_GT(running, 3000) << "priming's and the budget's flaps";
  EXPECT_NEAR(max_abs_z, rig_spec::kNominalAmplitude_m, 0.2 * rig_spec::kNominalAmplitude_m);
  EXPECT_GT(max_abs_force, 0.1) << "the load cell feels the flapping";
  EXPECT_NE(raw.back().state, kRunning) << "the stop after the session is logged";
}

TEST(SessionRig, ARefusedPolicyIsCountedWithTheRigsReason) {
  SessionRig rig(SessionRigOptions{});
  EXPECT_EQ(rig.rejected_policies(), 0);
  EXPECT_EQ(rig.last_rejection(), "");
  heave::policy_t p{};
  p.run_id = 3;
  p.seq = 1;
  p.period_s = 1.0;
  p.amplitude_m = 0.05;
  p.num_params = 3;
  p.params = {0.5, 1.0, 0.5};
  rig.send_policy(p);
  EXPECT_EQ(rig.rejected_policies(), 1);
  EXPECT_NE(rig.last_rejection().find("exactly 5"), std::string::npos) << rig.last_rejection();
  p.seq = 2;
  p.num_params = 5;
  const auto sine = Waveform::preset_params(Preset::Sine);
  p.params.assign(sine.begin(), sine.end());
  rig.send_policy(p);  // a good one is taken and leaves the count alone
  EXPECT_EQ(rig.rejected_policies(), 1);
  p.seq = 2;  // again: stale
  rig.send_policy(p);
  EXPECT_EQ(rig.rejected_policies(), 2);
  EXPECT_NE(rig.last_rejection().find("stale"), std::string::npos) << rig.last_rejection();
}

TEST(SessionRig, RunSaysFalseWhenTheSimulatedTimeRunsOut) {
  SessionRig rig(SessionRigOptions{});
  session::Session s(learn_config(), nullptr, rig, nullptr);
  EXPECT_FALSE(rig.run(s, 2.0));  // 20 flaps of 1 s cannot fit
  EXPECT_FALSE(s.finished()) << s.outcome();
  EXPECT_GT(rig.sim_time_s(), 2.0);
  EXPECT_LT(rig.sim_time_s(), 2.0 + 2 * rig_spec::kTick_s);
}

}  // namespace
}  // namespace heave::simrig
