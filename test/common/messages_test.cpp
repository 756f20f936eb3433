// The host -> rig message builders (docs/design.md §3.3): every field filled, unsigned (the signer
// adds the tag over exactly these fields), and the bytes survive LCM's encode/decode.
#include "heave/common/messages.hpp"

#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "heave/common/waveform.hpp"

namespace heave {
namespace {

template <class T>
T round_trip(const T& m) {
  std::vector<char> buf(static_cast<std::size_t>(m.getEncodedSize()));
  EXPECT_EQ(m.encode(buf.data(), 0, static_cast<int>(buf.size())), static_cast<int>(buf.size()));
  T out;
  EXPECT_EQ(out.decode(buf.data(), 0, static_cast<int>(buf.size())), static_cast<int>(buf.size()));
  return out;
}

void expect_same_policy(const policy_t& a, const policy_t& b) {
  EXPECT_EQ(a.utime, b.utime);
  EXPECT_EQ(a.run_id, b.run_id);
  EXPECT_EQ(a.seq, b.seq);
  EXPECT_EQ(a.period_s, b.period_s);
  EXPECT_EQ(a.amplitude_m, b.amplitude_m);
  EXPECT_EQ(a.num_params, b.num_params);
  EXPECT_EQ(a.params, b.params);
  EXPECT_EQ(a.tag_length, b.tag_length);
  EXPECT_EQ(a.tag, b.tag);
}

TEST(Messages, MakePolicyFillsEveryFieldUnsigned) {
  const std::array<double, 5> p{0.1, -0.25, 1.0, 0.5, 0.125};
  const policy_t m = make_policy(7, 42, p, 1.5, 0.03, 1'700'000'000'123'456);
  EXPECT_EQ(m.utime, 1'700'000'000'123'456);
  EXPECT_EQ(m.run_id, 7);
  EXPECT_EQ(m.seq, 42);
  EXPECT_EQ(m.period_s, 1.5);
  EXPECT_EQ(m.amplitude_m, 0.03);
  EXPECT_EQ(m.num_params, 5);
  EXPECT_EQ(m.params, std::vector<double>(p.begin(), p.end()));
  EXPECT_EQ(m.tag_length, 0);
  EXPECT_TRUE(m.tag.empty());
}

TEST(Messages, MakePolicyDefaultsUtimeToZeroAndKeepsAnyParamCount) {
  // The builder does not judge the shape: the rig's admission reports a wrong count (docs/design.md §3.3).
  const std::vector<double> three{1.0, 2.0, 3.0};
  const policy_t m = make_policy(1, 2, three, 1.0, 0.05);
  EXPECT_EQ(m.utime, 0);
  EXPECT_EQ(m.num_params, 3);
  EXPECT_EQ(m.params, three);
  const policy_t none = make_policy(1, 3, std::span<const double>{}, 1.0, 0.05);
  EXPECT_EQ(none.num_params, 0);
  EXPECT_TRUE(none.params.empty());
}

TEST(Messages, WaveformOverloadEqualsTheSpanOverloadWithItsParams) {
  const Waveform w({0.2, 0.7, 1.0, 0.4, 0.1}, 2.0, 0.04);
  const policy_t from_w = make_policy(3, 9, w, 555);
  const policy_t from_span = make_policy(3, 9, w.params(), w.period_s(), w.amplitude_m(), 555);
  expect_same_policy(from_w, from_span);
  // The raw shape is sent, not the normalised one: the rig rescales it itself.
  EXPECT_EQ(from_w.params, std::vector<double>(w.params().begin(), w.params().end()));
  EXPECT_EQ(from_w.period_s, 2.0);
  EXPECT_EQ(from_w.amplitude_m, 0.04);
  EXPECT_EQ(from_w.utime, 555);
}

TEST(Messages, PolicySurvivesEncodeAndDecode) {
  const Waveform w = Waveform::from_preset(Preset::Triangle, 1.0, 0.05);
  const policy_t m = make_policy(11, 12, w, 98765);
  expect_same_policy(round_trip(m), m);
}

TEST(Messages, MakeCommandFillsEveryFieldUnsigned) {
  const command_t c = make_command(5, 77, command_t::START, 123);
  EXPECT_EQ(c.utime, 123);
  EXPECT_EQ(c.run_id, 5);
  EXPECT_EQ(c.seq, 77);
  EXPECT_EQ(c.command, std::int8_t{command_t::START});
  EXPECT_EQ(c.tag_length, 0);
  EXPECT_TRUE(c.tag.empty());
  EXPECT_EQ(make_command(5, 78, command_t::HEARTBEAT).utime, 0);
}

TEST(Messages, CommandSurvivesEncodeAndDecode) {
  const command_t c = make_command(-2, 1'000'000'000'000, command_t::CLEAR_FAULT, 42);
  const command_t d = round_trip(c);
  EXPECT_EQ(d.utime, c.utime);
  EXPECT_EQ(d.run_id, c.run_id);
  EXPECT_EQ(d.seq, c.seq);
  EXPECT_EQ(d.command, c.command);
  EXPECT_EQ(d.tag_length, 0);
  EXPECT_TRUE(d.tag.empty());
}

TEST(Messages, ToParamsTakesExactlyFiveValues) {
  const std::vector<double> five{0.5, 0.4, 0.3, 0.2, 0.1};
  const Waveform::Params p = Waveform::to_params(five);
  for (std::size_t i = 0; i < five.size(); ++i) EXPECT_EQ(p[i], five[i]) << i;
  // A decoded message's params feed straight back into a Waveform with the same shape.
  const Waveform w({0.2, 0.7, 1.0, 0.4, 0.1}, 1.0, 0.03);
  EXPECT_EQ(Waveform::to_params(make_policy(1, 1, w).params), w.params());
}

TEST(Messages, ToParamsRejectsAnyOtherCountNamingIt) {
  for (std::size_t n : {std::size_t{0}, std::size_t{4}, std::size_t{6}, std::size_t{13}}) {
    const std::vector<double> values(n, 0.5);
    try {
      (void)Waveform::to_params(values);
      ADD_FAILURE() << n << " values were accepted";
    } catch (const std::invalid_argument& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("not " + std::to_string(n)), std::string::npos) << what;
      EXPECT_NE(what.find('5'), std::string::npos) << "names the required count: " << what;
    }
  }
}

}  // namespace
}  // namespace heave
