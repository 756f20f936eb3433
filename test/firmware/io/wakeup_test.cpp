// Wakeup: the eventfd through which the control loop wakes the LCM thread.
#include "heave/rig/io/wakeup.hpp"

#include <poll.h>

#include <chrono>
#include <thread>

#include <gtest/gtest.h>

namespace heave::rig::io {
namespace {

bool readable(const Wakeup& w, int timeout_ms = 0) {
  pollfd p{w.fd(), POLLIN, 0};
  return ::poll(&p, 1, timeout_ms) == 1 && (p.revents & POLLIN) != 0;
}

TEST(Wakeup, NotifyMakesItReadableAndDrainClearsIt) {
  Wakeup w;
  EXPECT_FALSE(readable(w));
  EXPECT_FALSE(w.drain()) << "nothing pending: drain must not block and must say so";
  w.notify();
  EXPECT_TRUE(readable(w));
  EXPECT_TRUE(w.drain());
  EXPECT_FALSE(readable(w));
}

TEST(Wakeup, NotificationsBeforeADrainCoalesce) {
  Wakeup w;
  for (int i = 0; i < 10000; ++i) w.notify();
  EXPECT_TRUE(w.drain());
  EXPECT_FALSE(w.drain());
  EXPECT_FALSE(readable(w));
}

TEST(Wakeup, ANotifyFromAnotherThreadEndsAWait) {
  Wakeup w;
  std::thread t([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    w.notify();
  });
  EXPECT_TRUE(readable(w, 60000)) << "poll timed out: the notify did not wake it";
  t.join();
  EXPECT_TRUE(w.drain());
}

}  // namespace
}  // namespace heave::rig::io
