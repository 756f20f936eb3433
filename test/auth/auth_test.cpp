// heave::auth: HMAC-SHA256 against RFC 4231's vectors, key parsing and key-file permissions, and
// sign/check_tag on the real LCM messages (every way a tag can be wrong is named).
#include "heave/auth/auth.hpp"

#include <sys/stat.h>

#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "heave/command_t.hpp"
#include "heave/policy_t.hpp"

namespace heave::auth {
namespace {

std::vector<std::uint8_t> bytes(const std::string& s) { return {s.begin(), s.end()}; }

std::string hex(const Tag& t) {
  static const char* d = "0123456789abcdef";
  std::string s;
  for (std::uint8_t b : t) s += std::string{d[b >> 4], d[b & 15]};
  return s;
}

const std::string kHexKey = "000102030405060708090a0b0c0d0e0f101112131415161718191a1b1c1d1e1f";

std::string write_key(const std::string& name, const std::string& text, mode_t mode) {
  const std::string path = ::testing::TempDir() + name;
  ::unlink(path.c_str());
  std::ofstream(path) << text;
  ::chmod(path.c_str(), mode);
  return path;
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const AuthError& e) {
    return e.what();
  }
  return "";
}

TEST(Hmac, MatchesRfc4231TestCase4) {
  // RFC 4231 §4.5: the one vector whose key length (25 bytes) is inside [kMinKeyBytes, kMaxKeyBytes].
  std::vector<std::uint8_t> k;
  for (int i = 1; i <= 25; ++i) k.push_back(static_cast<std::uint8_t>(i));
  const Key key(k);
  const std::vector<std::uint8_t> data(50, 0xcd);
  EXPECT_EQ(hex(hmac_sha256(key, data.data(), data.size())),
            "82558a389a443c0ea4cc819899f2083a85f0faa3e578f8077a2e3ff46729665b");
}

TEST(Hmac, VerifyIsExactAboutTagAndLength) {
  const Key key = parse_key_hex(kHexKey);
  const auto data = bytes("heave");
  Tag t = hmac_sha256(key, data.data(), data.size());
  EXPECT_TRUE(verify_hmac(key, data.data(), data.size(), t.data(), t.size()));
  EXPECT_FALSE(verify_hmac(key, data.data(), data.size(), t.data(), t.size() - 1));
  EXPECT_FALSE(verify_hmac(key, data.data(), data.size(), nullptr, t.size()));
  t[31] ^= 1;
  EXPECT_FALSE(verify_hmac(key, data.data(), data.size(), t.data(), t.size()));
}

TEST(KeyParse, AcceptsHexWithSurroundingWhitespaceOnly) {
  EXPECT_EQ(parse_key_hex("  " + kHexKey + "\n").size(), 32u);
  EXPECT_NE(error_of([] { parse_key_hex("zz" + kHexKey.substr(2)); }).find("not hex"), std::string::npos);
  EXPECT_NE(error_of([] { parse_key_hex(kHexKey.substr(1)); }).find("odd number"), std::string::npos);
  EXPECT_NE(error_of([] { parse_key_hex("0011"); }).find("2 bytes"), std::string::npos);
  EXPECT_NE(error_of([] { parse_key_hex(std::string(130, 'a')); }).find("65 bytes"), std::string::npos);
  EXPECT_NE(error_of([] { parse_key_hex(" \n"); }).find("key is empty"), std::string::npos);
}

TEST(KeyParse, ErrorsNeverEchoTheKey) {
  const std::string secret = "deadbeefdeadbeefdeadbeefdeadbeefdeadbeefdeadbeefdeadbeefdeadbeeX";
  const std::string why = error_of([&] { parse_key_hex(secret); });
  ASSERT_FALSE(why.empty());
  EXPECT_EQ(why.find("deadbeef"), std::string::npos) << why;
}

TEST(KeyFile, LoadsAPrivateFileAndShowsOnlyAFingerprint) {
  const std::string path = write_key("heave_ok.key", kHexKey + "\n", 0600);
  const Key key = load_key_file(path);
  EXPECT_EQ(key.size(), 32u);
  EXPECT_EQ(key.fingerprint().size(), 8u);
  EXPECT_EQ(kHexKey.find(key.fingerprint()), std::string::npos) << "the fingerprint is not a piece of the key";
  EXPECT_NE(parse_key_hex(std::string(64, 'a')).fingerprint(), key.fingerprint());
}

TEST(KeyFile, RefusesAFileOthersOrTheGroupMayRead) {
  for (mode_t mode : {0644, 0640, 0604, 0660, 0602}) {
    const std::string path = write_key("heave_open.key", kHexKey, mode);
    const std::string why = error_of([&] { load_key_file(path); });
    EXPECT_NE(why.find("chmod 600"), std::string::npos) << std::oct << mode << ": " << why;
    EXPECT_EQ(why.find(kHexKey.substr(0, 8)), std::string::npos) << why;
  }
}

TEST(KeyFile, MissingDirectoryAndBadContentAreNamed) {
  EXPECT_NE(error_of([] { load_key_file("/nonexistent/heave.key"); }).find("No such file"), std::string::npos);
  EXPECT_NE(error_of([] { load_key_file(::testing::TempDir()); }).find("not a regular file"), std::string::npos);
  const std::string path = write_key("heave_bad.key", "not a key", 0600);
  const std::string why = error_of([&] { load_key_file(path); });
  EXPECT_NE(why.find(path), std::string::npos) << why;
  EXPECT_NE(why.find("not hex"), std::string::npos) << why;
}

heave::policy_t policy() {
  heave::policy_t p{};
  p.utime = 12;
  p.run_id = 3;
  p.seq = 4;
  p.period_s = 1.0;
  p.amplitude_m = 0.03;
  p.num_params = 5;
  p.params = {0.5, 0.866, 1.0, 0.866, 0.5};
  return p;
}

TEST(SignedMessage, SignedPolicyAndCommandCheckOut) {
  const Key key = parse_key_hex(kHexKey);
  heave::policy_t p = policy();
  sign(p, key);
  EXPECT_EQ(p.tag_length, 32);
  EXPECT_EQ(check_tag(p, key), std::nullopt);
  heave::command_t c{};
  c.seq = 9;
  c.command = heave::command_t::START;
  sign(c, key);
  EXPECT_EQ(check_tag(c, key), std::nullopt);
  sign(c, key);  // re-signing covers the message without the old tag: same tag
  EXPECT_EQ(check_tag(c, key), std::nullopt);
}

TEST(SignedMessage, EveryWrongTagIsNamed) {
  const Key key = parse_key_hex(kHexKey);
  const Key other = parse_key_hex(std::string(64, '7'));
  heave::policy_t p = policy();
  EXPECT_NE(check_tag(p, key).value_or("").find("unsigned"), std::string::npos);
  sign(p, other);
  EXPECT_NE(check_tag(p, key).value_or("").find("does not match"), std::string::npos);
  sign(p, key);
  heave::policy_t altered = p;
  altered.params[2] = 0.9;  // any field changed after signing
  EXPECT_NE(check_tag(altered, key).value_or("").find("does not match"), std::string::npos);
  altered = p;
  altered.seq += 1;
  EXPECT_NE(check_tag(altered, key).value_or("").find("does not match"), std::string::npos);
  altered = p;
  altered.tag.resize(16);
  altered.tag_length = 16;
  EXPECT_NE(check_tag(altered, key).value_or("").find("tag_length 16"), std::string::npos);
}

}  // namespace
}  // namespace heave::auth
