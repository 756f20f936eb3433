// SplitMix64 (Steele, Lea and Flood 2014): the project's one small, seedable generator, for seeding
// larger generators and for cheap draws where a stream's statistics matter little (fault
// injection, benchmark noise). Header-only and noexcept, so the plant may use it in its step.
#pragma once

#include <cstdint>

namespace heave {

inline constexpr std::uint64_t kSplitMixGamma = 0x9E3779B97F4A7C15ull;

// The output function: a bijective mix of one 64-bit word.
constexpr std::uint64_t splitmix64_mix(std::uint64_t z) noexcept {
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// The generator: advances state by the golden gamma and returns the mixed state.
constexpr std::uint64_t splitmix64(std::uint64_t& state) noexcept { return splitmix64_mix(state += kSplitMixGamma); }

// A hash of x (one generator step from x, state not kept): for chained draws x <- hash(x).
constexpr std::uint64_t splitmix64_hash(std::uint64_t x) noexcept { return splitmix64_mix(x + kSplitMixGamma); }

// The top 53 bits as a double in [0, 1), and shifted by half a step into (0, 1).
constexpr double unit_interval(std::uint64_t u) noexcept { return static_cast<double>(u >> 11) * 0x1.0p-53; }
constexpr double open_unit_interval(std::uint64_t u) noexcept {
  return (static_cast<double>(u >> 11) + 0.5) * 0x1.0p-53;
}

}  // namespace heave
