#include <vector>

#include <gtest/gtest.h>

#include "heave/command_t.hpp"
#include "heave/policy_t.hpp"
#include "heave/raw_batch_t.hpp"
#include "heave/raw_sample_t.hpp"
#include "heave/status_t.hpp"
#include "heave/trial_t.hpp"

namespace {

template <class T>
std::vector<char> encode(const T& m) {
  std::vector<char> buf(m.getEncodedSize());
  EXPECT_EQ(m.encode(buf.data(), 0, buf.size()), static_cast<int>(buf.size()));
  return buf;
}

template <class T>
void expect_rejects_corruption(const T& m) {
  auto buf = encode(m);
  T out;
  // Truncated buffers are rejected (decode returns < 0).
  for (std::size_t n : {std::size_t{0}, std::size_t{7}, buf.size() / 2, buf.size() - 1}) {
    EXPECT_LT(out.decode(buf.data(), 0, static_cast<int>(n)), 0) << "truncated to " << n;
  }
  // A wrong fingerprint (first 8 bytes) is rejected.
  buf[3] ^= 0x5a;
  EXPECT_LT(out.decode(buf.data(), 0, static_cast<int>(buf.size())), 0);
}

TEST(LcmTypes, PolicyRoundTrip) {
  heave::policy_t p;
  p.utime = 123456789;
  p.run_id = 7;
  p.seq = 42;
  p.period_s = 1.0;
  p.amplitude_m = 0.03;
  p.params = {0.1, 0.2, 0.3, 0.4, 0.5};
  p.num_params = 5;
  p.tag = {1, 2, 3};
  p.tag_length = 3;
  auto buf = encode(p);
  heave::policy_t q;
  ASSERT_EQ(q.decode(buf.data(), 0, buf.size()), static_cast<int>(buf.size()));
  EXPECT_EQ(q.seq, 42);
  EXPECT_EQ(q.params, p.params);
  EXPECT_EQ(q.tag, p.tag);
  expect_rejects_corruption(p);
}

TEST(LcmTypes, CommandTrialStatusRawRoundTrip) {
  heave::command_t c;
  c.utime = 1;
  c.run_id = 2;
  c.seq = 3;
  c.command = heave::command_t::ESTOP;
  c.tag_length = 0;
  auto cb = encode(c);
  heave::command_t c2;
  ASSERT_GT(c2.decode(cb.data(), 0, cb.size()), 0);
  EXPECT_EQ(c2.command, int8_t{heave::command_t::ESTOP});
  expect_rejects_corruption(c);

  heave::trial_t t{};
  t.utime = 5;
  t.trial_index = 9;
  t.policy_seq = 11;
  t.reward = 1.5;
  t.distance_m = 0.3;
  t.work_J = 0.02;
  t.flags = int32_t{heave::trial_t::POLICY_CHANGED} | int32_t{heave::trial_t::SATURATED};
  auto tb = encode(t);
  heave::trial_t t2;
  ASSERT_GT(t2.decode(tb.data(), 0, tb.size()), 0);
  EXPECT_EQ(t2.flags, t.flags);
  EXPECT_DOUBLE_EQ(t2.reward, 1.5);
  expect_rejects_corruption(t);

  heave::status_t s{};
  s.state = heave::status_t::RUNNING;
  s.fault_message = "none";
  s.rejection = "bad knot";
  s.version = "0.1.0";
  auto sb = encode(s);
  heave::status_t s2;
  ASSERT_GT(s2.decode(sb.data(), 0, sb.size()), 0);
  EXPECT_EQ(s2.rejection, "bad knot");
  expect_rejects_corruption(s);

  heave::raw_sample_t r{};
  r.tick = 1000;
  r.z_m = 0.01;
  auto rb = encode(r);
  heave::raw_sample_t r2;
  ASSERT_GT(r2.decode(rb.data(), 0, rb.size()), 0);
  EXPECT_EQ(r2.tick, 1000);
  expect_rejects_corruption(r);
}

// HEAVE_RAW's type: n samples, in order, and nothing of samples beyond n on the wire (the rig
// keeps a batch of 16 slots and sends only the n it filled).
TEST(LcmTypes, RawBatchRoundTripAndEncodesOnlyItsNSamples) {
  heave::raw_batch_t b{};
  b.utime = 1700000000000003;
  b.samples.resize(heave::raw_batch_t::MAX_SAMPLES);
  for (std::size_t i = 0; i < b.samples.size(); ++i) b.samples[i].tick = 100 + static_cast<std::int64_t>(i);
  b.n = 3;
  const auto buf = encode(b);
  EXPECT_EQ(buf.size(), 8u + 8u + 2u + 3u * 89u);
  heave::raw_batch_t out;
  ASSERT_EQ(out.decode(buf.data(), 0, static_cast<int>(buf.size())), static_cast<int>(buf.size()));
  EXPECT_EQ(out.utime, b.utime);
  ASSERT_EQ(out.n, 3);
  ASSERT_EQ(out.samples.size(), 3u);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(out.samples[static_cast<std::size_t>(i)].tick, 100 + i);
  b.samples.resize(3);
  expect_rejects_corruption(b);
}

TEST(LcmTypes, FingerprintsDifferPerType) {
  EXPECT_NE(heave::policy_t::getHash(), heave::command_t::getHash());
  EXPECT_NE(heave::trial_t::getHash(), heave::status_t::getHash());
  EXPECT_NE(heave::raw_batch_t::getHash(), heave::raw_sample_t::getHash()) << "a lone sample is not a batch";
}

}  // namespace
