// The socketcan: backend's read and write paths. This kernel has no AF_CAN, so the backend runs on
// one end of an AF_UNIX datagram socketpair, set up as open_socketcan sets up a CAN_RAW socket
// (O_NONBLOCK, SO_TIMESTAMP): one datagram per frame, as a raw CAN socket delivers them. What is
// checked is the backend's own code: the exact CAN_MTU size check, CAN FD and truncated frames
// skipped and counted, the SO_TIMESTAMP receive time, EAGAIN, and a full send queue.
#include <fcntl.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <memory>

#include <gtest/gtest.h>

#include "can_bus_internal.hpp"  // white-box: the SocketCAN backend behind open_bus()

namespace heave::can {
namespace {

std::int64_t wall_us() {
  timeval tv;
  ::gettimeofday(&tv, nullptr);
  return std::int64_t{tv.tv_sec} * 1000000 + tv.tv_usec;
}

can_frame frame(canid_t id, std::uint8_t first) {
  can_frame f{};
  f.can_id = id;
  f.len = 8;
  for (int i = 0; i < 8; ++i) f.data[i] = static_cast<std::uint8_t>(first + i);
  return f;
}

// bus: the backend on one end; peer: the other end, standing for the CAN controller.
struct Pair {
  std::unique_ptr<Bus> bus;
  int peer = -1;
  Pair() {
    int sv[2];
    if (::socketpair(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0, sv) != 0) throw std::runtime_error("socketpair");
    const int on = 1;
    bus = detail::wrap_socketcan_fd("socketcan:test0", sv[0]);  // owns sv[0] from here
    peer = sv[1];
    if (::setsockopt(sv[0], SOL_SOCKET, SO_TIMESTAMP, &on, sizeof on) != 0 ||
        ::fcntl(sv[0], F_SETFL, ::fcntl(sv[0], F_GETFL) | O_NONBLOCK) != 0 ||
        ::fcntl(sv[1], F_SETFL, ::fcntl(sv[1], F_GETFL) | O_NONBLOCK) != 0) {
      ::close(peer);
      throw std::runtime_error("socket options");
    }
  }
  ~Pair() { ::close(peer); }
  void put(const void* bytes, std::size_t n) const { ASSERT_EQ(::send(peer, bytes, n, 0), static_cast<ssize_t>(n)); }
};

TEST(SocketCanBus, ReceivesAClassicFrameExactlyWithItsKernelTimestamp) {
  Pair p;
  const can_frame sent = frame(0x181, 10);
  const std::int64_t before = wall_us();
  p.put(&sent, sizeof sent);
  const std::int64_t after = wall_us();
  can_frame got{};
  ASSERT_TRUE(p.bus->receive(got));
  EXPECT_EQ(got.can_id, sent.can_id);
  EXPECT_EQ(got.len, sent.len);
  EXPECT_EQ(std::memcmp(got.data, sent.data, 8), 0);
  // SO_TIMESTAMP is the kernel's receive time (CLOCK_REALTIME), between the two clock reads.
  EXPECT_GE(p.bus->last_rx_time_us(), before);
  EXPECT_LE(p.bus->last_rx_time_us(), after);
  EXPECT_EQ(p.bus->stats().frames_received, 1u);
  EXPECT_EQ(p.bus->stats().malformed, 0u);
  EXPECT_FALSE(p.bus->receive(got)) << "an empty queue is EAGAIN: no frame, no error";
  EXPECT_EQ(p.bus->stats().frames_received, 1u);
}

TEST(SocketCanBus, SkipsCanFdTruncatedAndShortDatagramsAndCountsThem) {
  Pair p;
  std::array<std::uint8_t, CANFD_MTU> fd_frame{};  // a CAN FD frame: 72 bytes, not this protocol
  fd_frame[0] = 0x81;
  p.put(fd_frame.data(), fd_frame.size());
  const std::array<std::uint8_t, 8> short_frame{};  // less than a struct can_frame
  p.put(short_frame.data(), short_frame.size());
  const std::array<std::uint8_t, CAN_MTU + 1> long_frame{};  // one byte too many: truncated on read
  p.put(long_frame.data(), long_frame.size());
  const can_frame good = frame(0x701, 0);
  p.put(&good, sizeof good);
  can_frame got{};
  ASSERT_TRUE(p.bus->receive(got)) << "the classic frame behind three bad ones must come through";
  EXPECT_EQ(got.can_id, 0x701u);
  EXPECT_EQ(p.bus->stats().malformed, 3u);
  EXPECT_EQ(p.bus->stats().frames_received, 1u);
  EXPECT_FALSE(p.bus->receive(got));
}

TEST(SocketCanBus, WaitReadableSeesAFrameAndTimesOutWithout) {
  Pair p;
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_FALSE(p.bus->wait_readable(std::chrono::microseconds(2000)));
  EXPECT_GE(std::chrono::steady_clock::now() - t0, std::chrono::microseconds(1900)) << "it must wait, not spin out";
  const can_frame f = frame(0x080, 0);
  p.put(&f, sizeof f);
  EXPECT_TRUE(p.bus->wait_readable(std::chrono::microseconds(2000)));
}

TEST(SocketCanBus, SendsExactlyOneCanMtuPerFrameAndCountsAFullQueueAsFailures) {
  Pair p;
  const can_frame f = frame(0x201, 3);
  ASSERT_TRUE(p.bus->send(f));
  std::array<std::uint8_t, 2 * CAN_MTU> buf{};
  ASSERT_EQ(::recv(p.peer, buf.data(), buf.size(), 0), static_cast<ssize_t>(CAN_MTU));
  EXPECT_EQ(std::memcmp(buf.data(), &f, CAN_MTU), 0);
  // Nobody reads the peer: the queue fills, and a send then fails at once (EAGAIN), never blocks.
  int sent = 0;
  while (p.bus->send(f) && sent < 1000000) ++sent;
  EXPECT_LT(sent, 1000000) << "the queue never filled";
  EXPECT_EQ(p.bus->stats().frames_sent, static_cast<unsigned long long>(sent) + 1);
  EXPECT_EQ(p.bus->stats().send_failures, 1u);
  const std::array<can_frame, 3> burst{f, f, f};
  EXPECT_EQ(p.bus->send_many(burst.data(), burst.size()), 0u);
  EXPECT_EQ(p.bus->stats().send_failures, 4u);
}

}  // namespace
}  // namespace heave::can
