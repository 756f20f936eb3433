// The rig side of signed policies and commands (docs/hardening.md): LcmLink with a key, over LCM's
// in-process provider memq:// (the real LCM library and decode path), driving a RigCore that ticks
// against the scripted MockRig. Every rejection path of the signing is exercised, and a rejected
// message never disturbs the policy executing.
#include <string>

#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>

#include "heave/auth/auth.hpp"
#include "heave/command_t.hpp"
#include "heave/common/lcm_subscribe.hpp"
#include "heave/policy_t.hpp"
#include "heave/rig/io/lcm_link.hpp"
#include "heave/status_t.hpp"

#include "rig_harness.hpp"

namespace heave::rig::io {
namespace {

using C = heave::command_t;
using S = heave::status_t;

const heave::auth::Key& rig_key() {
  static const heave::auth::Key k = heave::auth::parse_key_hex(std::string(64, 'c'));
  return k;
}
const heave::auth::Key& other_key() {
  static const heave::auth::Key k = heave::auth::parse_key_hex(std::string(64, 'd'));
  return k;
}

struct StatusSink {
  S last{};
  void on(const lcm::ReceiveBuffer*, const std::string&, const S* s) { last = *s; }
};

class SignedLink : public ::testing::Test {
 protected:
  SignedLink() : link_(h_.core, options()) {
    heave::lcm_subscribe<&StatusSink::on>(link_.lcm(), "HEAVE_STATUS", &sink_);
  }
  static LcmLinkOptions options() {
    LcmLinkOptions o;
    o.url = "memq://";
    o.status_rate_hz = 1000.0;
    o.key = rig_key();
    return o;
  }
  void pump() {
    for (int i = 0; i < 4; ++i) link_.service(0);
    while (link_.lcm().handleTimeout(0) > 0) {
    }
  }
  // The host's messages: signed with `key` unless null.
  C command(std::int8_t cmd, std::int64_t seq, const heave::auth::Key* key = &rig_key()) {
    C m{};
    m.utime = 1;
    m.run_id = 7;
    m.seq = seq;
    m.command = cmd;
    if (key) heave::auth::sign(m, *key);
    return m;
  }
  heave::policy_t policy(std::int64_t seq, double amplitude_m, const heave::auth::Key* key = &rig_key()) {
    heave::policy_t m{};
    m.utime = 1;
    m.run_id = 7;
    m.seq = seq;
    m.period_s = 1.0;
    m.amplitude_m = amplitude_m;
    m.num_params = 5;
    const auto p = heave::Waveform::preset_params(heave::Preset::Sine);
    m.params.assign(p.begin(), p.end());
    if (key) heave::auth::sign(m, *key);
    return m;
  }
  void send(const C& m) {
    link_.lcm().publish("HEAVE_COMMAND", &m);
    pump();
  }
  void send(const heave::policy_t& m) {
    link_.lcm().publish("HEAVE_POLICY", &m);
    pump();
  }
  // Centre, load seq 1 and start, all through the signed link; returns once RUNNING.
  void start_running() {
    h_.ticks(2);
    send(command(C::CENTER, 100));
    ASSERT_TRUE(h_.run_until([&] { return h_.state() == S::READY; }, 60000)) << link_.last_rejection();
    send(policy(1, 0.03));
    send(command(C::START, 101));
    ASSERT_TRUE(h_.run_until([&] { return h_.state() == S::RUNNING && h_.status().policy_seq == 1; }, 3000))
        << link_.last_rejection();
  }
  // The rejection HEAVE_STATUS carries now.
  std::string status_rejection() {
    pump();
    return sink_.last.rejection;
  }
  void expect_policy_one_keeps_running() {
    h_.ticks(2100);  // two more boundaries: a pending swap would have happened
    const S st = h_.status();
    EXPECT_EQ(st.state, int8_t{S::RUNNING});
    EXPECT_EQ(st.policy_seq, 1);
    EXPECT_EQ(st.pending_seq, -1);
    EXPECT_EQ(h_.bad_commands, 0);
  }

  test::Harness h_;
  LcmLink link_;
  StatusSink sink_;
};

TEST_F(SignedLink, SignedCommandsAndPoliciesDriveTheRig) {
  start_running();
  send(policy(2, 0.035));
  h_.ticks(1100);
  EXPECT_EQ(h_.status().policy_seq, 2);
  const auto c = link_.counters();
  EXPECT_EQ(c.unauthenticated, 0u);
  EXPECT_EQ(c.replayed, 0u);
  EXPECT_EQ(c.policies_rejected + c.commands_rejected, 0u) << link_.last_rejection();
}

TEST_F(SignedLink, UnsignedPolicyIsRejectedAndTheCurrentOneKeepsRunning) {
  start_running();
  send(policy(2, 0.035, nullptr));
  EXPECT_NE(status_rejection().find("HEAVE_POLICY seq 2 rejected: unsigned"), std::string::npos)
      << sink_.last.rejection;
  EXPECT_EQ(link_.counters().unauthenticated, 1u);
  expect_policy_one_keeps_running();
}

TEST_F(SignedLink, PolicySignedWithAnotherKeyIsRejected) {
  start_running();
  send(policy(2, 0.035, &other_key()));
  EXPECT_NE(status_rejection().find("tag does not match"), std::string::npos) << sink_.last.rejection;
  expect_policy_one_keeps_running();
}

TEST_F(SignedLink, PolicyAlteredAfterSigningIsRejected) {
  start_running();
  heave::policy_t p = policy(2, 0.035);
  p.amplitude_m = 0.05;  // a man in the middle raises the amplitude
  send(p);
  EXPECT_NE(status_rejection().find("tag does not match"), std::string::npos) << sink_.last.rejection;
  p = policy(3, 0.035);
  p.tag.resize(31);
  p.tag_length = 31;
  send(p);
  EXPECT_NE(status_rejection().find("tag_length 31"), std::string::npos) << sink_.last.rejection;
  EXPECT_EQ(link_.counters().unauthenticated, 2u);
  expect_policy_one_keeps_running();
}

TEST_F(SignedLink, ReplayedPolicyIsRejectedEvenWithAValidTag) {
  start_running();
  const heave::policy_t first = policy(1, 0.03);
  send(first);  // the very message that was accepted, recorded and sent again
  EXPECT_NE(status_rejection().find("replayed: seq 1 of run 7"), std::string::npos) << sink_.last.rejection;
  EXPECT_EQ(link_.counters().replayed, 1u);
  expect_policy_one_keeps_running();
}

TEST_F(SignedLink, UnsignedForgedOrReplayedCommandsAreRejected) {
  start_running();
  send(command(C::STOP, 102, nullptr));
  EXPECT_NE(status_rejection().find("HEAVE_COMMAND seq 102 rejected: unsigned"), std::string::npos)
      << sink_.last.rejection;
  send(command(C::ESTOP, 103, &other_key()));  // not even an e-stop from an unknown sender
  EXPECT_NE(status_rejection().find("tag does not match"), std::string::npos) << sink_.last.rejection;
  send(command(C::CENTER, 100));  // the recorded CENTER of this run, replayed
  EXPECT_NE(status_rejection().find("replayed: command seq 100"), std::string::npos) << sink_.last.rejection;
  const auto c = link_.counters();
  EXPECT_EQ(c.unauthenticated, 2u);
  EXPECT_EQ(c.replayed, 1u);
  EXPECT_EQ(c.commands_rejected, 3u);
  expect_policy_one_keeps_running();
  send(command(C::ESTOP, 104));  // the real host's e-stop still works at once
  h_.ticks(2);
  EXPECT_EQ(h_.state(), int8_t{S::ESTOP});
  EXPECT_TRUE(h_.core.drive_disabled());
}

TEST(UnsignedLink, WithoutAKeyUnsignedMessagesPass) {
  test::Harness h;
  LcmLinkOptions o;
  o.url = "memq://";
  LcmLink link(h.core, o);
  ASSERT_FALSE(link.options().key.has_value());
  C c{};
  c.seq = 1;
  c.run_id = 7;
  c.command = C::CENTER;
  h.ticks(2);
  link.lcm().publish("HEAVE_COMMAND", &c);
  for (int i = 0; i < 3; ++i) link.service(0);
  EXPECT_EQ(link.counters().commands_rejected, 0u) << link.last_rejection();
  EXPECT_EQ(link.counters().unauthenticated, 0u);
}

}  // namespace
}  // namespace heave::rig::io
