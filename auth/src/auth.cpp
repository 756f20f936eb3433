#include "heave/auth/auth.hpp"

#include <fcntl.h>
#include <sodium.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>

namespace heave::auth {
namespace {

void ensure_sodium() {
  // Idempotent and thread-safe; -1 only when the library cannot get entropy (not needed for HMAC).
  if (sodium_init() < 0) throw AuthError("libsodium failed to initialise");
}

std::string octal(unsigned mode) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "%04o", mode & 07777u);
  return buf;
}

// Wipes a buffer that held key material whatever way the function leaves.
struct Wipe {
  std::string& s;
  ~Wipe() {
    if (!s.empty()) sodium_memzero(s.data(), s.size());
  }
};

}  // namespace

Key::Key(std::vector<std::uint8_t> bytes) : bytes_(std::move(bytes)) {
  ensure_sodium();
  if (bytes_.size() < kMinKeyBytes || bytes_.size() > kMaxKeyBytes) {
    const std::size_t n = bytes_.size();
    sodium_memzero(bytes_.data(), bytes_.size());
    throw AuthError("key of " + std::to_string(n) + " bytes: a key must have " + std::to_string(kMinKeyBytes) + " to " +
                    std::to_string(kMaxKeyBytes) + " bytes (32 recommended: openssl rand -hex 32)");
  }
}

Key::Key(const Key& other) = default;

Key& Key::operator=(const Key& other) {
  if (this != &other) {
    sodium_memzero(bytes_.data(), bytes_.size());
    bytes_ = other.bytes_;
  }
  return *this;
}

Key::~Key() { sodium_memzero(bytes_.data(), bytes_.size()); }

std::string Key::fingerprint() const {
  static constexpr char kDomain[] = "heave-key-id";
  crypto_hash_sha256_state st;
  unsigned char h[crypto_hash_sha256_BYTES];
  crypto_hash_sha256_init(&st);
  crypto_hash_sha256_update(&st, reinterpret_cast<const unsigned char*>(kDomain), sizeof kDomain - 1);
  crypto_hash_sha256_update(&st, bytes_.data(), bytes_.size());
  crypto_hash_sha256_final(&st, h);
  char hex[9];
  sodium_bin2hex(hex, sizeof hex, h, 4);
  return hex;
}

Key parse_key_hex(const std::string& text) {
  std::size_t b = 0, e = text.size();
  while (b < e && std::isspace(static_cast<unsigned char>(text[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(text[e - 1]))) --e;
  const std::size_t digits = e - b;
  for (std::size_t i = b; i < e; ++i)
    if (!std::isxdigit(static_cast<unsigned char>(text[i])))
      throw AuthError("key is not hex: character " + std::to_string(i - b + 1) +
                      " is not 0-9/a-f (write the key as hex digits, e.g. openssl rand -hex 32)");
  // An empty answer (e.g. ssh printed nothing) is no key; say so before decoding zero bytes.
  if (digits == 0) throw AuthError("key is empty (write it as hex digits: heave keygen, or openssl rand -hex 32)");
  if (digits % 2 != 0) throw AuthError("key has an odd number of hex digits (" + std::to_string(digits) + ")");
  std::vector<std::uint8_t> bytes(digits / 2);
  std::size_t n = 0;
  if (sodium_hex2bin(bytes.data(), bytes.size(), text.data() + b, digits, nullptr, &n, nullptr) != 0 ||
      n != bytes.size()) {
    sodium_memzero(bytes.data(), bytes.size());
    throw AuthError("key hex could not be decoded");
  }
  return Key(std::move(bytes));
}

Key load_key_file(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) throw AuthError("key file " + path + ": " + std::strerror(errno));
  if (!S_ISREG(st.st_mode)) throw AuthError("key file " + path + " is not a regular file");
  if ((st.st_mode & 077u) != 0)
    throw AuthError("key file " + path + " has mode " + octal(st.st_mode) +
                    ": group/others may access it; refusing it (chmod 600 " + path + ")");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw AuthError("key file " + path + " cannot be opened for reading");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  Wipe wipe{text};
  try {
    return parse_key_hex(text);
  } catch (const AuthError& e) {
    throw AuthError("key file " + path + ": " + e.what());
  }
}

Key generate_key(std::size_t bytes) {
  ensure_sodium();
  std::vector<std::uint8_t> b(bytes);
  randombytes_buf(b.data(), b.size());
  return Key(std::move(b));  // checks the length
}

void write_key_file(const std::string& path, const Key& key) {
  std::string hex(key.size() * 2 + 1, '\0');
  sodium_bin2hex(hex.data(), hex.size(), key.data(), key.size());
  hex.back() = '\n';
  Wipe wipe{hex};
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
  if (fd < 0)
    throw AuthError("key file " + path + ": " + std::strerror(errno) +
                    (errno == EEXIST ? " (a key is never overwritten: remove it first to replace it)" : ""));
  const bool ok = ::write(fd, hex.data(), hex.size()) == static_cast<ssize_t>(hex.size()) && ::fsync(fd) == 0;
  const int err = errno;
  ::close(fd);
  if (!ok) {
    ::unlink(path.c_str());
    throw AuthError("key file " + path + ": cannot write: " + std::strerror(err));
  }
}

Tag hmac_sha256(const Key& key, const std::uint8_t* data, std::size_t size) noexcept {
  crypto_auth_hmacsha256_state st;
  Tag tag{};
  crypto_auth_hmacsha256_init(&st, key.data(), key.size());
  crypto_auth_hmacsha256_update(&st, data, size);
  crypto_auth_hmacsha256_final(&st, tag.data());
  sodium_memzero(&st, sizeof st);
  return tag;
}

bool verify_hmac(const Key& key, const std::uint8_t* data, std::size_t size, const std::uint8_t* tag,
                 std::size_t tag_size) noexcept {
  if (tag == nullptr || tag_size != kTagBytes) return false;
  const Tag want = hmac_sha256(key, data, size);
  return sodium_memcmp(want.data(), tag, kTagBytes) == 0;
}

}  // namespace heave::auth
