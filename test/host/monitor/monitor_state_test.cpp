// MonitorState: what the page is told, from messages alone (docs/monitor.md §2).
#include "heave/monitor/monitor_state.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "heave/raw_batch_t.hpp"

namespace heave::monitor {
namespace {

using nlohmann::json;

heave::policy_t policy(std::int64_t seq, double p1) {
  heave::policy_t p{};
  p.run_id = 7;
  p.seq = seq;
  p.period_s = 1.0;
  p.amplitude_m = 0.05;
  p.num_params = 5;
  p.params = {p1, 0.87, 1.0, 0.87, 0.5};
  return p;
}

heave::trial_t trial(std::int64_t index, std::int64_t seq, double reward, std::int64_t run_id = 7) {
  heave::trial_t t{};
  t.run_id = run_id;
  t.trial_index = index;
  t.policy_seq = seq;
  t.period_s = 1.0;
  t.reward = reward;
  t.distance_m = 0.1 * reward;
  return t;
}

const Update* find(const std::vector<Update>& u, const std::string& event) {
  for (const Update& x : u)
    if (x.event == event) return &x;
  return nullptr;
}

TEST(MonitorState, PrimingFlapsRunTheFirstPolicyAndStayOutOfTheAverageAndBest) {
  MonitorState s({.budget_flaps = 10, .priming = true, .source = "test"});
  // Priming: seqs 1..3 carry the START policy's knots; seq 4 is the first candidate.
  for (std::int64_t seq = 1; seq <= 5; ++seq) s.on_policy(policy(seq, seq <= 3 ? 0.5 : 0.5 + 0.01 * seq), 0);
  const double rewards[] = {9.0, 9.5, 9.9, 2.0, 3.0};
  for (int i = 0; i < 5; ++i) s.on_trial(trial(i, i + 1, rewards[i]), 1'000'000 * i);
  const MonitorCounts c = s.counts();
  EXPECT_EQ(c.flaps, 5);
  EXPECT_EQ(c.priming_flaps, 3);
  EXPECT_EQ(c.learning_flaps, 2);
  EXPECT_DOUBLE_EQ(c.best_reward, 3.0);  // the priming flaps' 9.9 is not a learning result
  EXPECT_DOUBLE_EQ(c.moving_average, 2.5);
  EXPECT_DOUBLE_EQ(c.last_reward, 3.0);
  const json snap = json::parse(s.snapshot().json);
  EXPECT_EQ(snap["counts"]["remaining"], 8);
  EXPECT_EQ(snap["flaps"]["priming"], json({true, true, true, false, false}));
  EXPECT_TRUE(snap["flaps"]["avg"][0].is_null());
  EXPECT_DOUBLE_EQ(snap["flaps"]["reward"][4].get<double>(), 3.0);
}

TEST(MonitorState, ANewStartPrimesAgainAndWithoutPrimingEveryFlapCounts) {
  MonitorState s;
  for (std::int64_t seq = 1; seq <= 6; ++seq) s.on_policy(policy(seq, seq == 2 || seq == 5 ? 0.6 : 0.5), 0);
  s.on_trial(trial(0, 1, 1.0), 0);  // priming
  s.on_trial(trial(1, 2, 1.0), 1);  // candidate
  s.on_trial(trial(0, 4, 1.0), 2);  // START again (after a fault): priming on seq 4's knots
  s.on_trial(trial(1, 5, 1.0), 3);
  EXPECT_EQ(s.counts().priming_flaps, 2);
  EXPECT_EQ(s.counts().learning_flaps, 2);

  MonitorState off({.budget_flaps = 0, .priming = false, .source = ""});
  off.on_policy(policy(1, 0.5), 0);
  off.on_trial(trial(0, 1, 1.0), 0);
  EXPECT_EQ(off.counts().priming_flaps, 0);
  const json snap = json::parse(off.snapshot().json);
  EXPECT_TRUE(snap["counts"]["remaining"].is_null());  // no budget known
}

TEST(MonitorState, TheMovingAverageSpansTheLastFiftyLearningFlaps) {
  MonitorState s({.budget_flaps = 0, .priming = false, .source = ""});
  for (int i = 0; i < 80; ++i) s.on_trial(trial(i + 1, i + 1, i), i);  // joined mid-run: no priming
  double sum = 0;
  for (int i = 30; i < 80; ++i) sum += i;
  EXPECT_DOUBLE_EQ(s.counts().moving_average, sum / kAverageWindow);
  EXPECT_DOUBLE_EQ(s.counts().best_reward, 79.0);
}

TEST(MonitorState, TheWaveformShownIsThePolicyThatRanScaledToItsAmplitude) {
  MonitorState s;
  s.on_policy(policy(3, 0.5), 0);
  const auto u = s.on_trial(trial(0, 3, 1.0), 0);
  const Update* p = find(u, "policy");
  ASSERT_NE(p, nullptr);
  const json j = json::parse(p->json);
  EXPECT_EQ(j["seq"], 3);
  double peak = 0;
  for (const auto& z : j["z_m"]) peak = std::max(peak, std::abs(z.get<double>()));
  EXPECT_NEAR(peak, 0.05, 0.05 * 0.01);  // sampled at 200 points: within 1 % of the exact peak
  EXPECT_EQ(find(s.on_trial(trial(1, 3, 1.0), 1), "policy"), nullptr);  // the same policy: not sent again
  EXPECT_EQ(find(s.on_trial(trial(2, 4, 1.0), 2), "policy"), nullptr);  // never heard: nothing to draw
}

TEST(MonitorState, AMeasuredPeriodClosesOnItsBoundarySample) {
  MonitorState s;
  std::vector<Update> got;
  auto raw = [&](double phase, double z, std::int64_t seq) {
    heave::raw_sample_t r{};
    r.phase_s = phase;
    r.z_m = z;
    r.z_ref_m = z;
    r.policy_seq = seq;
    for (auto& u : s.on_raw(r, 10'000'000)) got.push_back(u);
  };
  raw(0.5, 9.0, 1);  // joined mid-period: ignored until a boundary
  for (int k = 0; k < 1000; ++k) raw(0.001 * k, std::sin(2 * M_PI * 0.001 * k), 2);
  raw(0.0, 0.0, 3);  // the boundary: closes seq 2's period
  ASSERT_EQ(got.size(), 1u);
  const json j = json::parse(got[0].json);
  EXPECT_EQ(got[0].event, "period");
  EXPECT_EQ(j["seq"], 2);
  EXPECT_EQ(s.counts().periods, 1);
  EXPECT_DOUBLE_EQ(j["phase_s"].front().get<double>(), 0.0);
  EXPECT_NEAR(j["phase_s"].back().get<double>(), 1.0, 1e-6);
  EXPECT_LE(j["z_m"].size(), 401u);
  for (const auto& z : j["z_m"]) EXPECT_LE(std::abs(z.get<double>()), 1.0 + 1e-6);  // not the 9.0 before

  // A lost boundary sample (HEAVE_RAW is UDP): the phase going back closes the period all the same.
  for (int k = 1; k < 1000; ++k) raw(0.001 * k, 0.5, 3);
  raw(0.001, 0.5, 4);
  EXPECT_EQ(s.counts().periods, 2);
  EXPECT_EQ(json::parse(s.snapshot().json)["period"]["seq"], 3);
  EXPECT_NEAR(json::parse(s.snapshot().json)["period"]["phase_s"].back().get<double>(), 0.999, 1e-6);
}

// HEAVE_RAW comes as the rig's batches of 16: the page draws the same period as from the samples.
TEST(MonitorState, BatchesOfSamplesDrawTheSamePeriodAsTheSamples) {
  std::vector<heave::raw_sample_t> stream;
  for (int k = 0; k < 1000; ++k) {
    heave::raw_sample_t r{};
    r.phase_s = 0.001 * k;
    r.z_m = std::sin(2 * M_PI * 0.001 * k);
    r.z_ref_m = r.z_m;
    r.policy_seq = 2;
    stream.push_back(r);
  }
  heave::raw_sample_t boundary{};
  boundary.policy_seq = 3;
  stream.push_back(boundary);  // closes seq 2's period
  MonitorState one, batched;
  std::vector<Update> from_samples, from_batches;
  for (const auto& r : stream)
    for (auto& u : one.on_raw(r, 10'000'000)) from_samples.push_back(u);
  for (std::size_t i = 0; i < stream.size(); i += 16) {
    heave::raw_batch_t b{};
    b.samples.assign(stream.begin() + static_cast<std::ptrdiff_t>(i),
                     stream.begin() + static_cast<std::ptrdiff_t>(std::min(stream.size(), i + 16)));
    b.n = static_cast<std::int16_t>(b.samples.size());
    for (auto& u : batched.on_raw(b, 10'000'000)) from_batches.push_back(u);
  }
  ASSERT_EQ(from_batches.size(), 1u);
  ASSERT_EQ(from_samples.size(), 1u);
  EXPECT_EQ(from_batches[0].event, "period");
  EXPECT_EQ(from_batches[0].json, from_samples[0].json);
  EXPECT_EQ(batched.counts().periods, 1);
  EXPECT_EQ(json::parse(from_batches[0].json)["seq"], 2);
}

TEST(MonitorState, StateChangesFaultsAndRejectionsAreLoggedOnceEach) {
  MonitorState s;
  heave::status_t st{};
  st.state = heave::status_t::READY;
  st.rejected_seq = -1;
  auto u = s.on_status(st, 0);
  ASSERT_NE(find(u, "log"), nullptr);
  EXPECT_NE(find(u, "status"), nullptr);
  EXPECT_TRUE(s.on_status(st, 1000).empty());  // nothing new, within the signals' 5 Hz
  EXPECT_NE(find(s.on_status(st, kSignalsPeriodUs + 1), "status"), nullptr);
  st.state = heave::status_t::FAULT;
  st.fault_code = 5;
  st.fault_message = "SENSOR_TIMEOUT: no PDO (value 3, limit 3)";
  u = s.on_status(st, kSignalsPeriodUs + 2);
  int logs = 0;
  for (const Update& x : u) logs += x.event == "log";
  EXPECT_EQ(logs, 2);  // the state change and the fault
  EXPECT_EQ(json::parse(find(u, "status")->json)["fault_name"], "SENSOR_TIMEOUT");
  st.rejected_seq = 12;
  st.rejection = "num_params: 4, expected 5";
  u = s.on_status(st, kSignalsPeriodUs + 3);
  ASSERT_NE(find(u, "log"), nullptr);
  EXPECT_EQ(json::parse(find(u, "log")->json)["kind"], "rejection");
  EXPECT_EQ(json::parse(s.snapshot().json)["log"].size(), 4u);
}

TEST(MonitorState, ATrialThatNeverArrivedIsCountedAndLogged) {
  MonitorState s({.budget_flaps = 0, .priming = false, .source = ""});
  s.on_trial(trial(0, 1, 1.0), 0);
  const auto u = s.on_trial(trial(3, 4, 1.0), 1);  // trial_index 1 and 2 lost in transit
  ASSERT_NE(find(u, "log"), nullptr);
  EXPECT_EQ(json::parse(find(u, "log")->json)["kind"], "loss");
  EXPECT_EQ(s.counts().missed_flaps, 2);
  EXPECT_EQ(s.counts().flaps, 2);
  s.on_trial(trial(0, 5, 1.0), 2);  // a new START is no loss
  EXPECT_EQ(s.counts().missed_flaps, 2);
}

TEST(MonitorState, AnotherRunStartsTheHistoryAfresh) {
  MonitorState s({.budget_flaps = 0, .priming = false, .source = ""});
  s.on_trial(trial(0, 1, 1.0, 7), 0);
  s.on_trial(trial(1, 2, 1.0, 7), 1);
  const auto u = s.on_trial(trial(0, 1, 2.0, 8), 2);
  EXPECT_NE(find(u, "snapshot"), nullptr);
  EXPECT_EQ(s.counts().flaps, 1);
  EXPECT_EQ(json::parse(s.snapshot().json)["run_id"], 8);
}

TEST(MonitorState, FaultNamesComeFromTheRigsMessage) {
  EXPECT_EQ(fault_name(16, "HOST_WATCHDOG: RUNNING with no policy"), "HOST_WATCHDOG");
  EXPECT_EQ(fault_name(0, ""), "");
  EXPECT_EQ(fault_name(9, "garbled"), "fault 9");
  EXPECT_STREQ(state_name(heave::status_t::RUNNING), "RUNNING");
  EXPECT_STREQ(state_name(42), "?");
}

}  // namespace
}  // namespace heave::monitor
