// Authentication of host -> rig messages (HEAVE_POLICY, HEAVE_COMMAND; docs/hardening.md).
// The tag is HMAC-SHA256 (libsodium's crypto_auth_hmacsha256, never hand-written) over the LCM
// encoding of the message with tag_length = 0 and tag empty; the tag is the last field of both
// messages, so signer and verifier encode the same bytes. Comparison is constant-time.
//
// Keys live in a file of hex digits (e.g. `openssl rand -hex 32 > rig.key; chmod 600 rig.key`).
// load_key_file() refuses a file that group or others may read or write, and no message, log line or
// exception ever contains key bytes: only fingerprint() (a hash prefix) may be shown to people.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "heave/common/error.hpp"

namespace heave::auth {

inline constexpr std::size_t kTagBytes = 32;     // HMAC-SHA256 output
inline constexpr std::size_t kMinKeyBytes = 16;  // 128 bits; 32 recommended
inline constexpr std::size_t kMaxKeyBytes = 64;  // one SHA-256 block
using Tag = std::array<std::uint8_t, kTagBytes>;

class AuthError : public heave::Error {
 public:
  using heave::Error::Error;
};

// A secret key. Its bytes are wiped on destruction; it has no stream operator on purpose.
class Key {
 public:
  // Throws AuthError when the length is outside [kMinKeyBytes, kMaxKeyBytes].
  explicit Key(std::vector<std::uint8_t> bytes);
  Key(const Key& other);
  Key& operator=(const Key& other);
  ~Key();

  const std::uint8_t* data() const noexcept { return bytes_.data(); }
  std::size_t size() const noexcept { return bytes_.size(); }
  // First 8 hex digits of SHA-256("heave-key-id" || key): tells keys apart in logs, reveals nothing.
  std::string fingerprint() const;

 private:
  std::vector<std::uint8_t> bytes_;
};

// Parses hex text (whitespace around it allowed, nothing else). Throws AuthError naming the problem
// (never echoing the text).
Key parse_key_hex(const std::string& text);
// Reads a key file: must be a regular file, not readable/writable by group or others (mode & 077 == 0).
Key load_key_file(const std::string& path);

// A fresh key of `bytes` random bytes (libsodium's randombytes_buf; 32 recommended).
Key generate_key(std::size_t bytes = 32);
// Writes key as hex and a newline to a new file of mode 600 (O_EXCL: never over an existing file,
// whose name the AuthError gives) and fsyncs it. `heave keygen`, docs/hardening.md.
void write_key_file(const std::string& path, const Key& key);

Tag hmac_sha256(const Key& key, const std::uint8_t* data, std::size_t size) noexcept;
// Constant-time check of `tag` (any length; only kTagBytes can match) against the HMAC of data.
bool verify_hmac(const Key& key, const std::uint8_t* data, std::size_t size, const std::uint8_t* tag,
                 std::size_t tag_size) noexcept;

// The bytes the tag covers: msg encoded with tag_length = 0 and tag empty.
template <class Msg>
std::vector<std::uint8_t> signed_bytes(Msg msg) {
  msg.tag_length = 0;
  msg.tag.clear();
  std::vector<std::uint8_t> b(static_cast<std::size_t>(msg.getEncodedSize()));
  msg.encode(b.data(), 0, static_cast<int>(b.size()));
  return b;
}

// Sets msg.tag / msg.tag_length to the HMAC over signed_bytes(msg). Sign after every other field.
template <class Msg>
void sign(Msg& msg, const Key& key) {
  const std::vector<std::uint8_t> b = signed_bytes(msg);
  const Tag t = hmac_sha256(key, b.data(), b.size());
  msg.tag.assign(t.begin(), t.end());
  msg.tag_length = static_cast<std::int32_t>(t.size());
}

// Empty when msg carries a valid tag under key; otherwise why not (missing, wrong length, mismatch).
template <class Msg>
heave::Rejection check_tag(const Msg& msg, const Key& key) {
  if (msg.tag_length == 0)
    return "unsigned (tag_length 0): this rig has a key configured and accepts only HMAC-SHA256-signed messages";
  if (msg.tag_length != static_cast<std::int32_t>(kTagBytes) || msg.tag.size() != kTagBytes)
    return "tag_length " + std::to_string(msg.tag_length) + " is not the " + std::to_string(kTagBytes) +
           " bytes of an HMAC-SHA256 tag";
  const std::vector<std::uint8_t> b = signed_bytes(msg);
  if (!verify_hmac(key, b.data(), b.size(), msg.tag.data(), msg.tag.size()))
    return "tag does not match (signed with another key, or the message was altered)";
  return std::nullopt;
}

}  // namespace heave::auth
