// heave::lcm_subscribe: LCM's member-handler subscription without the (handler->*method)
// expression GCC 12 miscompiles under -fsanitize=vptr (docs/hardening.md). Over memq:// (the real
// LCM library, no network); the handlers sit in a polymorphic class, the case that crashed.
#include "heave/common/lcm_subscribe.hpp"

#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "heave/status_t.hpp"

namespace {

struct Listener {
  virtual ~Listener() = default;
};

struct Sink : Listener {
  std::vector<std::string> raw_channels;
  std::vector<int> raw_sizes;
  std::vector<std::int64_t> ticks;
  void on_raw(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
    raw_channels.push_back(channel);
    raw_sizes.push_back(static_cast<int>(rbuf->data_size));
  }
  void on_status(const lcm::ReceiveBuffer*, const std::string& channel, const heave::status_t* st) {
    EXPECT_EQ(channel, "STATUS");
    ticks.push_back(st->ticks);
  }
};

void deliver(lcm::LCM& lcm) {
  while (lcm.handleTimeout(0) > 0) {
  }
}

TEST(LcmSubscribe, RawAndDecodedHandlersGetTheirChannelsMessages) {
  lcm::LCM lcm("memq://");
  ASSERT_TRUE(lcm.good());
  Sink sink;
  ASSERT_NE(heave::lcm_subscribe<&Sink::on_raw>(lcm, "RAW", &sink), nullptr);
  ASSERT_NE(heave::lcm_subscribe<&Sink::on_status>(lcm, "STATUS", &sink), nullptr);
  const unsigned char bytes[3] = {1, 2, 3};
  lcm.publish("RAW", bytes, 3);
  heave::status_t st{};
  st.ticks = 42;
  lcm.publish("STATUS", &st);
  lcm.publish("OTHER", bytes, 3);  // nobody subscribed
  deliver(lcm);
  ASSERT_EQ(sink.raw_channels.size(), 1u);
  EXPECT_EQ(sink.raw_channels[0], "RAW");
  EXPECT_EQ(sink.raw_sizes[0], 3);
  ASSERT_EQ(sink.ticks.size(), 1u);
  EXPECT_EQ(sink.ticks[0], 42);
}

TEST(LcmSubscribe, UnsubscribingStopsDelivery) {
  lcm::LCM lcm("memq://");
  Sink sink;
  lcm::Subscription* sub = heave::lcm_subscribe<&Sink::on_raw>(lcm, "RAW", &sink);
  const unsigned char byte = 7;
  lcm.publish("RAW", &byte, 1);
  deliver(lcm);
  ASSERT_EQ(lcm.unsubscribe(sub), 0);
  lcm.publish("RAW", &byte, 1);
  deliver(lcm);
  EXPECT_EQ(sink.raw_channels.size(), 1u);
}

}  // namespace
