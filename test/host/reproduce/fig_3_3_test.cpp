// Fig. 3-3 on the quick data: fluid losses dominate bearing losses, by the thesis' factor.
#include "quick_figure.hpp"

namespace heave::reproduce::test {
namespace {

TEST(Fig33, WaterSlowsThePlateOverSixTimesFasterThanAir) {
  const FigureResult r = run_quick("3-3");
  EXPECT_GT(num(r, "start_radps"), 1.0) << "spun up to a learning speed first";
  EXPECT_GT(num(r, "decel_air"), 0.0) << "the bearings and slip ring still slow it in air";
  EXPECT_GT(num(r, "ratio"), 6.0);
  EXPECT_EQ(r.verdict, Verdict::Reproduced);
}

}  // namespace
}  // namespace heave::reproduce::test
