// Portable seeded random numbers.
#include "heave/learning/random.hpp"

#include <cmath>

#include <gtest/gtest.h>

namespace heave::learning {
namespace {

TEST(RngTest, SameSeedSameBitsAndRestoreContinues) {
  Rng a(42), b(42);
  for (int i = 0; i < 1000; ++i) ASSERT_EQ(a.normal(), b.normal());
  Rng c = Rng::restore(a.save());
  for (int i = 0; i < 1000; ++i) ASSERT_EQ(a.normal(), c.normal());
  EXPECT_THROW(Rng::restore("garbage"), std::invalid_argument);
}

TEST(RngTest, FirstValuesArePinned) {
  // mt19937_64's 10000th output is fixed by the standard; our uniform is its top 53 bits.
  std::mt19937_64 ref(5489u);
  ref.discard(9999);
  EXPECT_EQ(ref(), 9981545732273789042ULL);
  Rng r(5489u);
  EXPECT_EQ(r.uniform01(), static_cast<double>(14514284786278117030ULL >> 11) * 0x1.0p-53);
}

TEST(RngTest, NormalHasUnitMoments) {
  Rng r(3);
  const int m = 400000;
  double s1 = 0, s2 = 0, s4 = 0;
  for (int i = 0; i < m; ++i) {
    const double x = r.normal();
    s1 += x;
    s2 += x * x;
    s4 += x * x * x * x;
  }
  EXPECT_NEAR(s1 / m, 0.0, 5.0 / std::sqrt(m));
  EXPECT_NEAR(s2 / m, 1.0, 5.0 * std::sqrt(2.0 / m));
  EXPECT_NEAR(s4 / m, 3.0, 5.0 * std::sqrt(96.0 / m));
}

TEST(HexDoubleTest, RoundTripsExactly) {
  for (double v : {0.1, -1e-300, 3.0, 1.0 / 3.0, 6.02214076e23}) EXPECT_EQ(parse_hex_double(hex_double(v), "v"), v);
  EXPECT_THROW(parse_hex_double("1.0x", "v"), std::invalid_argument);
}

}  // namespace
}  // namespace heave::learning
