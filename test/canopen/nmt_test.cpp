#include "heave/canopen/nmt.hpp"

#include <gtest/gtest.h>

namespace heave::canopen {
namespace {

TEST(Nmt, CommandFrameIsIdZeroDlcTwoCommandThenNode) {
  const can_frame f = make_nmt(NmtCommand::Start, 4);
  EXPECT_EQ(f.can_id, 0x000u);
  EXPECT_EQ(f.can_dlc, 2);
  EXPECT_EQ(f.data[0], 0x01);
  EXPECT_EQ(f.data[1], 0x04);
  EXPECT_EQ(make_nmt(NmtCommand::ResetCommunication, 0).data[0], 0x82);
  const auto r = parse_nmt(make_nmt(NmtCommand::EnterPreOperational, 0));
  ASSERT_TRUE(r);
  EXPECT_EQ(r->command, NmtCommand::EnterPreOperational);
  EXPECT_EQ(r->node, 0);
  can_frame bad = f;
  bad.data[0] = 0x03;  // no such command
  EXPECT_FALSE(parse_nmt(bad));
  bad = f;
  bad.can_dlc = 1;
  EXPECT_FALSE(parse_nmt(bad));
  EXPECT_EQ(name(NmtCommand::ResetNode), "reset node");
}

TEST(Nmt, HeartbeatAndSyncFrames) {
  const can_frame hb = make_heartbeat(3, NmtState::PreOperational);
  EXPECT_EQ(hb.can_id, 0x703u);
  EXPECT_EQ(hb.can_dlc, 1);
  EXPECT_EQ(hb.data[0], 0x7F);
  const auto h = parse_heartbeat(hb);
  ASSERT_TRUE(h);
  EXPECT_EQ(h->node, 3);
  EXPECT_EQ(h->state, NmtState::PreOperational);
  can_frame odd = hb;
  odd.data[0] = 0x06;
  EXPECT_FALSE(parse_heartbeat(odd));
  EXPECT_EQ(name(NmtState::Operational), "operational");

  EXPECT_EQ(make_sync(0).can_dlc, 0);
  EXPECT_EQ(make_sync(7).can_dlc, 1);
  EXPECT_EQ(parse_sync(make_sync(240))->counter, 240);
  can_frame s = make_sync(1);
  s.data[0] = 241;  // above CiA 301's range
  EXPECT_FALSE(parse_sync(s));
}

TEST(HeartbeatConsumer, BootUpThenStateChangesThenTimeoutOnceThenResumed) {
  HeartbeatConsumer c;
  ASSERT_TRUE(c.watch(1, 50'000));
  ASSERT_TRUE(c.watch(2, 200'000));
  EXPECT_FALSE(c.state(1));

  auto e = c.on_frame(make_heartbeat(1, NmtState::BootUp), 0);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->kind, HeartbeatEvent::Kind::BootUp);
  EXPECT_EQ(c.boot_ups(1), 1u);
  e = c.on_frame(make_heartbeat(1, NmtState::PreOperational), 10'000);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->kind, HeartbeatEvent::Kind::StateChanged);
  EXPECT_FALSE(c.on_frame(make_heartbeat(1, NmtState::PreOperational), 20'000));  // nothing new
  EXPECT_FALSE(c.on_frame(make_heartbeat(9, NmtState::Operational), 20'000));     // not watched

  HeartbeatEvent out[4];
  EXPECT_EQ(c.poll(70'000, out, 4), 0u);  // 50 ms since the last: not yet beyond
  EXPECT_EQ(c.poll(70'001, out, 4), 1u);
  EXPECT_EQ(out[0].kind, HeartbeatEvent::Kind::Timeout);
  EXPECT_EQ(out[0].node, 1);
  EXPECT_EQ(out[0].state, NmtState::PreOperational);
  EXPECT_TRUE(c.timed_out(1));
  EXPECT_EQ(c.poll(1'000'000, out, 4), 0u);  // reported once; node 2 never heard: not monitored

  e = c.on_frame(make_heartbeat(1, NmtState::PreOperational), 1'100'000);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->kind, HeartbeatEvent::Kind::Resumed);
  EXPECT_FALSE(c.timed_out(1));

  e = c.on_frame(make_heartbeat(1, NmtState::BootUp), 1'200'000);  // it rebooted
  ASSERT_TRUE(e);
  EXPECT_EQ(e->kind, HeartbeatEvent::Kind::BootUp);
  EXPECT_EQ(c.boot_ups(1), 2u);
}

TEST(HeartbeatConsumer, RefusesBadNodesAndAFullTable) {
  HeartbeatConsumer c;
  EXPECT_FALSE(c.watch(0, 1000));
  EXPECT_FALSE(c.watch(128, 1000));
  EXPECT_FALSE(c.watch(5, 0));
  for (std::uint8_t n = 1; n <= HeartbeatConsumer::kMaxConsumed; ++n) EXPECT_TRUE(c.watch(n, 1000));
  EXPECT_FALSE(c.watch(100, 1000));
  EXPECT_TRUE(c.watch(1, 5000));  // a new timeout for a watched node needs no slot
}

}  // namespace
}  // namespace heave::canopen
