// Seeded random numbers whose output is the same bits on every platform.
//
// std::mt19937_64's output sequence is fixed by the C++ standard, but std::normal_distribution
// and std::uniform_real_distribution are implementation-defined. So the conversions are written
// here: a uniform double from the top 53 bits, and normals by Marsaglia's polar method (one normal
// per accepted pair; the spare is discarded so the generator's state is the whole state). The
// polar method uses only sqrt (correctly rounded by IEEE 754) and log (glibc's log is correctly
// rounded; another libm could differ in the last bit).
#pragma once

#include <cstdint>
#include <iosfwd>
#include <random>
#include <string>

#include <Eigen/Core>

namespace heave::learning {

class Rng {
 public:
  explicit Rng(std::uint64_t seed = 1) : engine_(seed) {}

  double uniform01() noexcept { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }  // [0, 1)
  double normal() noexcept;                                                                 // N(0, 1)
  void fill_normal(Eigen::Ref<Eigen::VectorXd> out) noexcept;

  // Exact text round trip of the engine state (the standard's stream format).
  std::string save() const;
  static Rng restore(const std::string& text);

 private:
  std::mt19937_64 engine_;
};

// Exact text form of a double (hexadecimal floating point; parsed back bit-exactly by strtod).
std::string hex_double(double value);
double parse_hex_double(const std::string& token, const std::string& what);

}  // namespace heave::learning
