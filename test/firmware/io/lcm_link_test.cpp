// LcmLink: raw decoding with reasons, hand-off to RigCore, status/trial/raw publishing. Uses LCM's
// in-process provider memq:// (the real LCM library, no network).
#include "heave/rig/io/lcm_link.hpp"

#include <chrono>
#include <cstdint>
#include <random>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>

#include "heave/command_t.hpp"
#include "heave/common/lcm_subscribe.hpp"
#include "heave/policy_t.hpp"
#include "heave/raw_batch_t.hpp"
#include "heave/raw_sample_t.hpp"
#include "heave/rig/config.hpp"
#include "heave/rig/rig_core.hpp"
#include "heave/status_t.hpp"

namespace heave::rig::io {
namespace {

heave::policy_t sine_policy(std::int64_t seq, double amplitude_m = 0.03) {
  heave::policy_t p{};
  p.utime = 1;
  p.run_id = 1;
  p.seq = seq;
  p.period_s = 1.0;
  p.amplitude_m = amplitude_m;
  p.num_params = 5;
  p.params = {0.5, 0.866, 1.0, 0.866, 0.5};
  p.tag_length = 0;
  return p;
}

template <class Msg>
std::vector<std::uint8_t> bytes_of(const Msg& m) {
  std::vector<std::uint8_t> b(static_cast<std::size_t>(m.getEncodedSize()));
  EXPECT_EQ(m.encode(b.data(), 0, static_cast<int>(b.size())), static_cast<int>(b.size()));
  return b;
}

// Big-endian int32 poke at `at` (LCM's wire order).
void poke32(std::vector<std::uint8_t>& b, std::size_t at, std::int32_t v) {
  const auto u = static_cast<std::uint32_t>(v);
  for (int i = 0; i < 4; ++i) b[at + static_cast<std::size_t>(i)] = std::uint8_t(u >> (24 - 8 * i));
}

TEST(LcmLinkDecode, AValidPolicyAndCommandPass) {
  const auto p = bytes_of(sine_policy(3));
  EXPECT_EQ(check_policy_bytes(p.data(), p.size(), 4096), std::nullopt);
  heave::command_t c{};
  c.command = heave::command_t::CENTER;
  const auto cb = bytes_of(c);
  EXPECT_EQ(check_command_bytes(cb.data(), cb.size(), 4096), std::nullopt);
}

TEST(LcmLinkDecode, WrongFingerprintIsNamed) {
  heave::command_t c{};
  const auto cb = bytes_of(c);  // a command sent on the policy channel
  const std::string why = check_policy_bytes(cb.data(), cb.size(), 4096).value_or("");
  EXPECT_NE(why.find("fingerprint"), std::string::npos) << why;
  EXPECT_NE(why.find("policy_t"), std::string::npos) << why;
}

TEST(LcmLinkDecode, OversizedAndShortMessagesAreNamed) {
  std::vector<std::uint8_t> big(5000, 0);
  EXPECT_NE(check_policy_bytes(big.data(), big.size(), 4096).value_or("").find("exceeds the limit of 4096"),
            std::string::npos);
  std::vector<std::uint8_t> tiny(7, 0);
  EXPECT_NE(check_command_bytes(tiny.data(), tiny.size(), 4096).value_or("").find("too short"), std::string::npos);
}

TEST(LcmLinkDecode, CountFieldsThatDoNotFitAreRejectedBeforeDecoding) {
  auto p = bytes_of(sine_policy(3));
  poke32(p, 48, -1);
  EXPECT_NE(check_policy_bytes(p.data(), p.size(), 4096).value_or("").find("num_params = -1"), std::string::npos);
  poke32(p, 48, 0x7fffffff);  // would make lcm's decode resize a vector to 16 GB
  EXPECT_NE(check_policy_bytes(p.data(), p.size(), 4096).value_or("").find("num_params"), std::string::npos);
  auto p2 = bytes_of(sine_policy(3));
  poke32(p2, 48 + 4 + 5 * 8, 99);  // tag_length beyond the end
  EXPECT_NE(check_policy_bytes(p2.data(), p2.size(), 4096).value_or("").find("tag_length = 99"), std::string::npos);
}

TEST(LcmLinkDecode, RandomBytesNeverPass) {
  std::mt19937 rng(7);
  for (int i = 0; i < 2000; ++i) {
    std::vector<std::uint8_t> b(static_cast<std::size_t>(rng() % 200));
    for (auto& x : b) x = static_cast<std::uint8_t>(rng());
    EXPECT_NE(check_policy_bytes(b.data(), b.size(), 4096), std::nullopt);
    EXPECT_NE(check_command_bytes(b.data(), b.size(), 4096), std::nullopt);
  }
}

struct StatusSink {
  heave::status_t last{};
  int count = 0;
  void on(const lcm::ReceiveBuffer*, const std::string&, const heave::status_t* s) {
    last = *s;
    ++count;
  }
};

class LcmLinkTest : public ::testing::Test {
 protected:
  LcmLinkTest() : core_(RigConfig{}), link_(core_, options()) {
    heave::lcm_subscribe<&StatusSink::on>(link_.lcm(), "HEAVE_STATUS", &sink_);
  }
  static LcmLinkOptions options() {
    LcmLinkOptions o;
    o.url = "memq://";
    o.status_rate_hz = 1000.0;  // every service() pass publishes
    return o;
  }
  // Delivers everything queued in memq and publishes a status that the sink then receives.
  void pump() {
    for (int i = 0; i < 4; ++i) link_.service(0);
    while (link_.lcm().handleTimeout(0) > 0) {
    }
  }
  void publish_raw(const std::string& channel, const std::vector<std::uint8_t>& b) {
    link_.lcm().publish(channel, b.data(), static_cast<unsigned>(b.size()));
  }

  RigCore core_;
  LcmLink link_;
  StatusSink sink_;
};

TEST_F(LcmLinkTest, GarbageOnThePolicyChannelShowsItsReasonInStatus) {
  publish_raw("HEAVE_POLICY", std::vector<std::uint8_t>(40, 0xAB));
  pump();
  ASSERT_GT(sink_.count, 0);
  EXPECT_NE(sink_.last.rejection.find("HEAVE_POLICY rejected"), std::string::npos) << sink_.last.rejection;
  EXPECT_NE(sink_.last.rejection.find("fingerprint"), std::string::npos) << sink_.last.rejection;
  const auto c = link_.counters();
  EXPECT_EQ(c.policies_received, 1u);
  EXPECT_EQ(c.policies_rejected, 1u);
  EXPECT_EQ(c.malformed, 1u);
}

TEST_F(LcmLinkTest, AValidPolicyReachesTheCoreAndIsPending) {
  const auto p = sine_policy(1);
  link_.lcm().publish("HEAVE_POLICY", &p);
  pump();
  EXPECT_EQ(link_.counters().policies_rejected, 0u) << link_.last_rejection();
  EXPECT_EQ(link_.counters().malformed, 0u);
  ASSERT_GT(sink_.count, 0);
  EXPECT_EQ(sink_.last.rejection, "");
}

TEST_F(LcmLinkTest, APolicyBeyondTheRigsLimitsIsRejectedWithTheCoresReason) {
  const auto p = sine_policy(1, /*amplitude_m=*/0.5);  // ten times the yoke's travel
  link_.lcm().publish("HEAVE_POLICY", &p);
  pump();
  EXPECT_EQ(link_.counters().policies_rejected, 1u);
  EXPECT_EQ(link_.counters().malformed, 0u) << "it decoded; the core refused it";
  EXPECT_NE(link_.last_rejection().find("amplitude"), std::string::npos) << link_.last_rejection();
  ASSERT_GT(sink_.count, 0);
  EXPECT_EQ(sink_.last.rejected_seq, 1);
  EXPECT_FALSE(sink_.last.rejection.empty());
}

TEST_F(LcmLinkTest, TruncatedCommandIsRejected) {
  heave::command_t c{};
  c.command = heave::command_t::CENTER;
  auto b = bytes_of(c);
  b.resize(b.size() - 2);
  publish_raw("HEAVE_COMMAND", b);
  pump();
  EXPECT_EQ(link_.counters().commands_rejected, 1u);
  EXPECT_NE(sink_.last.rejection.find("HEAVE_COMMAND rejected"), std::string::npos) << sink_.last.rejection;
}

// The thread blocks between statuses (here 100 s apart) instead of polling every millisecond: a
// message still wakes it at once, and stop() ends the wait at once.
TEST(LcmLinkThread, SleepsBetweenStatusesYetAnswersAMessageAndStopsAtOnce) {
  using Clock = std::chrono::steady_clock;
  RigCore core{RigConfig{}};
  LcmLinkOptions o;
  o.url = "memq://";
  o.status_rate_hz = 0.01;
  LcmLink link(core, o);
  const auto wait_for = [&](auto pred) {
    const auto deadline = Clock::now() + std::chrono::seconds(30);
    while (!pred() && Clock::now() < deadline) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    return pred();
  };
  link.start();
  ASSERT_TRUE(wait_for([&] { return link.counters().status_published == 1; })) << "the first status is due at once";
  const std::vector<std::uint8_t> garbage(40, 0xAB);
  link.lcm().publish("HEAVE_POLICY", garbage.data(), static_cast<unsigned>(garbage.size()));
  ASSERT_TRUE(wait_for([&] { return link.counters().status_published == 2; }))
      << "the rejection's status must go out when the message arrives, not at the next 100 s period";
  EXPECT_EQ(link.counters().policies_rejected, 1u);
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_EQ(link.counters().status_published, 2u) << "nothing is due: no status until the period";
  const auto t0 = Clock::now();
  link.stop();
  EXPECT_LT(Clock::now() - t0, std::chrono::seconds(20)) << "stop() waited out the status period";
  EXPECT_EQ(link.counters().status_published, 3u) << "stop() publishes a final status";
}

// Every HEAVE_RAW datagram as received: the decoded batch and its size on the wire.
struct RawSink {
  std::vector<heave::raw_batch_t> batches;
  std::vector<std::size_t> sizes;
  void on(const lcm::ReceiveBuffer* rb, const std::string&, const heave::raw_batch_t* b) {
    batches.push_back(*b);
    sizes.push_back(rb->data_size);
  }
};

class LcmLinkRawTest : public ::testing::Test {
 protected:
  LcmLinkRawTest() : core_(RigConfig{}), link_(core_, options()) {
    lcm::Subscription* sub = heave::lcm_subscribe<&RawSink::on>(link_.lcm(), "HEAVE_RAW", &sink_);
    sub->setQueueCapacity(0);  // unbounded: memq would drop beyond LCM's default of 30 undelivered
  }
  static LcmLinkOptions options() {
    LcmLinkOptions o;
    o.url = "memq://";
    o.publish_raw = true;
    return o;
  }
  // n control ticks: RigConfig's default queues one raw sample per tick, whatever the devices do.
  void ticks(int n) {
    for (int i = 0; i < n; ++i) {
      out_.clear();
      core_.tick(t_us_, out_);
      t_us_ += 1000;
    }
  }
  // One pass of the link (one drain of the raw queue), then delivery of what it published.
  void drain() {
    link_.service(0);
    while (link_.lcm().handleTimeout(0) > 0) {
    }
  }

  RigCore core_;
  LcmLink link_;
  RawSink sink_;
  FrameOutbox out_;
  std::int64_t t_us_ = 1'000'000;
};

TEST_F(LcmLinkRawTest, PublishesTheTicksSamplesInOrderInBatchesOfSixteenAPartialOneEndingEachDrain) {
  const int drains[] = {37, 1000, 16, 1};
  std::size_t expected_batches = 0;
  int samples = 0;
  for (const int n : drains) {
    ticks(n);
    const std::size_t before = sink_.batches.size();
    drain();
    const std::size_t got = sink_.batches.size() - before;
    ASSERT_EQ(got, static_cast<std::size_t>((n + kRawSamplesPerBatch - 1) / kRawSamplesPerBatch)) << n << " samples";
    for (std::size_t i = before; i < sink_.batches.size(); ++i) {
      const bool last = i + 1 == sink_.batches.size();
      const int want = last ? n - kRawSamplesPerBatch * static_cast<int>(got - 1) : kRawSamplesPerBatch;
      EXPECT_EQ(sink_.batches[i].n, want) << "batch " << i << ": only a drain's last batch is partial";
    }
    expected_batches += got;
    samples += n;
    EXPECT_EQ(core_.raw_waiting(), 0u);
  }
  std::vector<heave::raw_sample_t> all;
  for (std::size_t i = 0; i < sink_.batches.size(); ++i) {
    const heave::raw_batch_t& b = sink_.batches[i];
    ASSERT_EQ(b.samples.size(), static_cast<std::size_t>(b.n));
    EXPECT_GT(b.utime, 0) << "stamped when published";
    EXPECT_EQ(sink_.sizes[i], static_cast<std::size_t>(b.getEncodedSize())) << "no padding on the wire";
    all.insert(all.end(), b.samples.begin(), b.samples.end());
  }
  ASSERT_EQ(all.size(), static_cast<std::size_t>(samples)) << "none lost, none doubled";
  for (std::size_t i = 1; i < all.size(); ++i) {
    ASSERT_EQ(all[i].tick, all[i - 1].tick + 1) << "sample " << i << " out of tick order";
    ASSERT_EQ(all[i].utime, all[i - 1].utime + 1000) << i;
  }
  const auto c = link_.counters();
  EXPECT_EQ(c.raw_published, static_cast<std::uint64_t>(samples)) << "raw_published counts samples";
  EXPECT_EQ(c.raw_batches_published, expected_batches);
  drain();
  EXPECT_EQ(link_.counters().raw_batches_published, expected_batches) << "an empty drain sends no batch";
}

TEST(LcmLinkRaw, WithoutPublishRawTheQueueIsDrainedAndNothingIsSent) {
  RigCore core{RigConfig{}};
  LcmLinkOptions o;
  o.url = "memq://";
  LcmLink link(core, o);
  RawSink sink;
  heave::lcm_subscribe<&RawSink::on>(link.lcm(), "HEAVE_RAW", &sink);
  FrameOutbox out;
  for (int i = 0; i < 100; ++i) {
    out.clear();
    core.tick(1'000'000 + 1000 * i, out);
  }
  link.service(0);
  while (link.lcm().handleTimeout(0) > 0) {
  }
  EXPECT_EQ(core.raw_waiting(), 0u) << "drained, so the tick's queue never fills";
  EXPECT_TRUE(sink.batches.empty());
  EXPECT_EQ(link.counters().raw_published, 0u);
  EXPECT_EQ(link.counters().raw_batches_published, 0u);
}

// kRawSamplesPerBatch's reason, from the encoder's own sizes: a full batch on the default channel
// fits one 1,500-byte Ethernet frame (IPv4 MTU) and one more sample would not.
TEST(LcmLinkRaw, AFullBatchFitsOneEthernetFrame) {
  constexpr int kMtu_B = 1500;        // Ethernet payload: the IPv4 packet
  constexpr int kIpv4Udp_B = 20 + 8;  // IPv4 header without options, UDP header
  const std::string channel = LcmLinkOptions{}.raw_channel;
  const int lcm_header_B = 8 + static_cast<int>(channel.size()) + 1;  // "LC02" magic, seqno, channel, NUL
  EXPECT_EQ(heave::raw_sample_t{}.getEncodedSize() - 8, 89) << "a sample inside a batch has no fingerprint";
  heave::raw_batch_t b{};
  b.n = kRawSamplesPerBatch;
  b.samples.resize(static_cast<std::size_t>(b.n));
  EXPECT_EQ(b.getEncodedSize(), 8 + 8 + 2 + 16 * 89);  // fingerprint, utime, n, samples
  EXPECT_LE(kIpv4Udp_B + lcm_header_B + b.getEncodedSize(), kMtu_B);
  b.n = kRawSamplesPerBatch + 1;
  b.samples.resize(static_cast<std::size_t>(b.n));
  EXPECT_GT(kIpv4Udp_B + lcm_header_B + b.getEncodedSize(), kMtu_B) << "16 is the most that fit";
}

TEST(LcmLinkOptionsCheck, BadUrlAndRateAreNamed) {
  RigCore core{RigConfig{}};
  LcmLinkOptions o;
  o.url = "nosuchprovider://x";
  try {
    LcmLink link(core, o);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("nosuchprovider://x"), std::string::npos) << e.what();
  }
  o.url = "memq://";
  o.status_rate_hz = 0.0;
  EXPECT_THROW(LcmLink(core, o), std::invalid_argument);
}

}  // namespace
}  // namespace heave::rig::io
