// Shared by the libFuzzer targets (docs/hardening.md): a failed invariant aborts with a message
// naming it, so libFuzzer records the input as a crash. Never compiled out (unlike assert).
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace heave::fuzz {

[[noreturn]] inline void invariant_failed(const char* what, const char* file, int line) {
  std::fprintf(stderr, "%s:%d: fuzz invariant violated: %s\n", file, line, what);
  std::abort();
}

#define HEAVE_FUZZ_CHECK(cond)                                               \
  do {                                                                       \
    if (!(cond)) ::heave::fuzz::invariant_failed(#cond, __FILE__, __LINE__); \
  } while (0)

// Consumes bytes from the fuzzer's input; past the end everything reads as zero.
class Bytes {
 public:
  Bytes(const std::uint8_t* data, std::size_t size) : p_(data), n_(size) {}
  std::size_t left() const { return n_ - i_; }
  std::uint8_t u8() { return i_ < n_ ? p_[i_++] : 0; }
  std::uint16_t u16() { return static_cast<std::uint16_t>(u8() | (u8() << 8)); }
  std::uint32_t u32() { return u16() | (static_cast<std::uint32_t>(u16()) << 16); }
  // Any bit pattern, NaN and infinities included.
  double f64() {
    std::uint64_t v = u32() | (static_cast<std::uint64_t>(u32()) << 32);
    double d;
    std::memcpy(&d, &v, sizeof d);
    return d;
  }
  // A value in [lo, hi] from 16 bits.
  double in(double lo, double hi) { return lo + (hi - lo) * (u16() / 65535.0); }
  const std::uint8_t* take(std::size_t k, std::size_t& got) {
    got = k < left() ? k : left();
    const std::uint8_t* at = p_ + i_;
    i_ += got;
    return at;
  }

 private:
  const std::uint8_t* p_;
  std::size_t n_, i_ = 0;
};

}  // namespace heave::fuzz
