// The bus backends behind open_bus(): inproc:, unix:@ (client + UnixBusHub), socketcan:.
#include "heave/common/can_bus.hpp"

#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstddef>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "heave/common/can_bus_hub.hpp"
#include "heave/common/can_frames.hpp"

namespace heave::can {
namespace {

using namespace std::chrono_literals;

std::string unique_name(const char* tag) { return std::string("heave-test-") + tag + "-" + std::to_string(::getpid()); }

can_frame sync_frame(std::uint8_t k) { return encode(Sync{k}); }

std::string open_error(const std::string& uri) {
  try {
    open_bus(uri);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

// Receives one frame, pumping `hub` (if any) while waiting: a hub only relays when pumped.
bool receive_within(Bus& bus, can_frame& f, UnixBusHub* hub = nullptr) {
  for (int i = 0; i < 200; ++i) {
    if (hub != nullptr) hub->pump();
    if (bus.receive(f)) return true;
    bus.wait_readable(5ms);
  }
  return false;
}

TEST(InprocBus, FrameRoundTripsToEveryOtherParticipantOnly) {
  const std::string uri = "inproc:" + unique_name("rt");
  auto a = open_bus(uri), b = open_bus(uri), c = open_bus(uri);
  ASSERT_TRUE(a->send(sync_frame(7)));
  can_frame f;
  for (Bus* r : {b.get(), c.get()}) {
    ASSERT_TRUE(r->receive(f));
    Sync s;
    ASSERT_TRUE(decode(f, s));
    EXPECT_EQ(s.counter, 7);
  }
  EXPECT_FALSE(a->receive(f)) << "a sender does not hear its own frame (SocketCAN default)";
  EXPECT_FALSE(b->receive(f));
  EXPECT_EQ(a->stats().frames_sent, 1u);
  EXPECT_EQ(b->stats().frames_received, 1u);
}

TEST(InprocBus, DifferentNamesAreDifferentBuses) {
  auto a = open_bus("inproc:" + unique_name("x")), b = open_bus("inproc:" + unique_name("y"));
  ASSERT_TRUE(a->send(sync_frame(1)));
  can_frame f;
  EXPECT_FALSE(b->receive(f));
}

TEST(InprocBus, FullRingDropsAndCountsInsteadOfBlocking) {
  const std::string uri = "inproc:" + unique_name("full");
  auto a = open_bus(uri), b = open_bus(uri);
  int sent = 0;
  while (a->send(sync_frame(static_cast<std::uint8_t>(sent))) && sent < 100000) ++sent;
  EXPECT_LT(sent, 100000) << "ring must be bounded";
  EXPECT_EQ(a->stats().send_failures, 1u);
  can_frame f;
  int got = 0;
  while (b->receive(f)) {
    Sync s;
    ASSERT_TRUE(decode(f, s));
    EXPECT_EQ(s.counter, static_cast<std::uint8_t>(got)) << "frames arrive in order";
    ++got;
  }
  EXPECT_EQ(got, sent);
}

TEST(InprocBus, WaitReadableTimesOutWhenSilentAndWakesOnData) {
  const std::string uri = "inproc:" + unique_name("wait");
  auto a = open_bus(uri), b = open_bus(uri);
  EXPECT_FALSE(b->wait_readable(2ms));
  ASSERT_TRUE(a->send(sync_frame(3)));
  EXPECT_TRUE(b->wait_readable(1s));
}

TEST(UnixBus, HubRelaysAmongThreeClientsAndItself) {
  const std::string name = unique_name("relay");
  UnixBusHub hub("@" + name);
  auto c1 = open_bus("unix:@" + name), c2 = open_bus("unix:@" + name), c3 = open_bus("unix:@" + name);
  hub.pump();
  ASSERT_EQ(hub.client_count(), 3u);
  ASSERT_TRUE(c1->send(sync_frame(42)));
  can_frame f;
  Sync s;
  for (Bus* r : {c2.get(), c3.get(), static_cast<Bus*>(&hub)}) {
    ASSERT_TRUE(receive_within(*r, f, &hub));
    ASSERT_TRUE(decode(f, s));
    EXPECT_EQ(s.counter, 42);
  }
  EXPECT_FALSE(c1->receive(f)) << "no echo to the sender";
  // The hub's own sends (heave-sim's devices) reach every client.
  ASSERT_TRUE(hub.send(encode(Emergency{Node::Drive, Emergency::kOverCurrent, 0x01, {1, 2, 3, 4, 5}})));
  for (Bus* r : {c1.get(), c2.get(), c3.get()}) {
    ASSERT_TRUE(receive_within(*r, f));
    Emergency e;
    ASSERT_TRUE(decode(f, e));
    EXPECT_EQ(e.error_code, Emergency::kOverCurrent);
    EXPECT_EQ(e.detail[4], 5);
  }
}

// A burst longer than one recvmmsg/sendmmsg batch (16) arrives whole and in order, both ways.
TEST(UnixBus, BurstsLongerThanOneBatchArriveWholeAndInOrder) {
  const std::string name = unique_name("burst");
  UnixBusHub hub("@" + name);
  auto client = open_bus("unix:@" + name);
  hub.pump();
  ASSERT_EQ(hub.client_count(), 1u);
  std::array<can_frame, 40> out;
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = sync_frame(static_cast<std::uint8_t>(i));
  ASSERT_EQ(hub.send_many(out.data(), out.size()), out.size());
  EXPECT_EQ(hub.stats().frames_sent, out.size());
  ASSERT_EQ(client->send_many(out.data(), out.size()), out.size());
  for (Bus* r : {client.get(), static_cast<Bus*>(&hub)}) {
    std::array<can_frame, 64> in;
    std::size_t got = 0;
    for (int tries = 0; tries < 200 && got < out.size(); ++tries) {
      r->wait_readable(5ms);
      got += r->receive_many(in.data() + got, in.size() - got);
    }
    ASSERT_EQ(got, out.size()) << r->uri();
    for (std::size_t i = 0; i < got; ++i) {
      Sync s;
      ASSERT_TRUE(decode(in[i], s));
      EXPECT_EQ(s.counter, i) << "frame " << i << " out of order on " << r->uri();
    }
    can_frame f;
    EXPECT_FALSE(r->receive(f)) << "nothing beyond the burst";
  }
}

int raw_connect(const std::string& name) {
  const int fd = ::socket(AF_UNIX, SOCK_SEQPACKET, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::memcpy(addr.sun_path + 1, name.data(), name.size());
  const auto len = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + 1 + name.size());
  EXPECT_EQ(::connect(fd, reinterpret_cast<sockaddr*>(&addr), len), 0) << std::strerror(errno);
  return fd;
}

TEST(UnixBus, HubRejectsDatagramsThatAreNotExactly16Bytes) {
  const std::string name = unique_name("size");
  UnixBusHub hub("@" + name);
  auto good = open_bus("unix:@" + name);
  const int raw = raw_connect(name);
  hub.pump();
  const unsigned char short_dgram[8] = {0x80, 0, 0, 0, 1, 0, 0, 0};
  unsigned char long_dgram[CAN_MTU + 1] = {};
  ASSERT_EQ(::send(raw, short_dgram, sizeof short_dgram, 0), 8);
  ASSERT_EQ(::send(raw, long_dgram, sizeof long_dgram, 0), static_cast<ssize_t>(sizeof long_dgram));
  const can_frame ok = sync_frame(5);
  ASSERT_EQ(::send(raw, &ok, sizeof ok, 0), static_cast<ssize_t>(CAN_MTU));
  can_frame f;
  ASSERT_TRUE(receive_within(*good, f, &hub));
  Sync s;
  ASSERT_TRUE(decode(f, s));
  EXPECT_EQ(s.counter, 5) << "only the well-formed frame is relayed";
  EXPECT_FALSE(good->receive(f));
  EXPECT_EQ(hub.stats().malformed, 2u);
  ::close(raw);
}

TEST(UnixBus, ClientRejectsWrongSizeDatagramsFromItsPeer) {
  const std::string name = unique_name("csize");
  const int srv = ::socket(AF_UNIX, SOCK_SEQPACKET, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::memcpy(addr.sun_path + 1, name.data(), name.size());
  const auto len = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + 1 + name.size());
  ASSERT_EQ(::bind(srv, reinterpret_cast<sockaddr*>(&addr), len), 0);
  ASSERT_EQ(::listen(srv, 1), 0);
  auto client = open_bus("unix:@" + name);
  const int peer = ::accept(srv, nullptr, nullptr);
  ASSERT_GE(peer, 0);
  const unsigned char bad[12] = {};
  const can_frame ok = sync_frame(77);
  ASSERT_EQ(::send(peer, bad, sizeof bad, 0), 12);
  ASSERT_EQ(::send(peer, &ok, sizeof ok, 0), static_cast<ssize_t>(CAN_MTU));
  can_frame f;
  ASSERT_TRUE(receive_within(*client, f));
  Sync s;
  ASSERT_TRUE(decode(f, s));
  EXPECT_EQ(s.counter, 77);
  EXPECT_EQ(client->stats().malformed, 1u);
  ::close(peer);
  ::close(srv);
}

TEST(UnixBus, PeerGoneMakesTheBusSilentNotBroken) {
  const std::string name = unique_name("gone");
  auto hub = std::make_unique<UnixBusHub>("@" + name);
  auto client = open_bus("unix:@" + name);
  hub->pump();
  hub.reset();  // heave-sim exits
  can_frame f;
  EXPECT_FALSE(client->receive(f));
  EXPECT_FALSE(client->wait_readable(3ms));
  EXPECT_FALSE(client->send(sync_frame(1)));
  EXPECT_GE(client->stats().send_failures, 1u);
}

TEST(UnixBus, HubDropsAClientThatHungUpAndKeepsServingTheOthers) {
  const std::string name = unique_name("drop");
  UnixBusHub hub("@" + name);
  auto a = open_bus("unix:@" + name);
  auto b = open_bus("unix:@" + name);
  hub.pump();
  ASSERT_EQ(hub.client_count(), 2u);
  b.reset();
  hub.pump();
  EXPECT_EQ(hub.client_count(), 1u);
  ASSERT_TRUE(hub.send(sync_frame(2)));
  can_frame f;
  EXPECT_TRUE(receive_within(*a, f));
}

TEST(UnixBus, ConnectingWithoutAHubSaysToStartOne) {
  const std::string msg = open_error("unix:@" + unique_name("nohub"));
  EXPECT_NE(msg.find("connect"), std::string::npos) << msg;
  EXPECT_NE(msg.find("heave-sim"), std::string::npos) << msg;
}

TEST(UnixBus, SecondHubOnTheSameNameIsRefused) {
  const std::string name = unique_name("twice");
  UnixBusHub hub("@" + name);
  try {
    UnixBusHub again("@" + name);
    FAIL() << "a second hub must not bind the same name";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("already"), std::string::npos) << e.what();
  }
}

TEST(OpenBus, BadUrisNameTheUriAndTheAllowedForms) {
  for (const char* uri : {"vcan0", "tcp:foo", "unix:", "unix:noat"}) {
    const std::string msg = open_error(uri);
    ASSERT_FALSE(msg.empty()) << uri;
    EXPECT_NE(msg.find(uri), std::string::npos) << msg;
  }
  EXPECT_NE(open_error("tcp:foo").find("unix:@NAME"), std::string::npos);
  EXPECT_NE(open_error("unix:@" + std::string(200, 'a')).find("characters"), std::string::npos);
}

TEST(SocketCanBus, OpeningFailsWithAMessageThatSaysWhatToDo) {
  // This kernel has no AF_CAN: the message must say so and name the fix. On a kernel that has it,
  // a nonexistent interface must be named instead. Either way opening throws.
  const int probe = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
  const bool has_af_can = probe >= 0;
  if (probe >= 0) ::close(probe);
  const std::string msg = open_error("socketcan:heavenoif0");
  ASSERT_FALSE(msg.empty());
  EXPECT_NE(msg.find("socketcan:heavenoif0"), std::string::npos) << msg;
  if (has_af_can) {
    EXPECT_NE(msg.find("if_nametoindex"), std::string::npos) << msg;
  } else {
    EXPECT_NE(msg.find("AF_CAN"), std::string::npos) << msg;
    EXPECT_NE(msg.find("modprobe can can_raw vcan"), std::string::npos) << msg;
    EXPECT_NE(msg.find("unix:@NAME"), std::string::npos) << msg;
  }
  EXPECT_NE(open_error("socketcan:waytoolonginterfacename").find("at most 15"), std::string::npos);
}

}  // namespace
}  // namespace heave::can
