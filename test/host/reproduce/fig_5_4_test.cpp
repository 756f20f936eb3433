// Fig. 5-4 on the quick data: forward speed grows linearly with flapping frequency.
#include "quick_figure.hpp"

namespace heave::reproduce::test {
namespace {

TEST(Fig54, ForwardSpeedIsLinearInFrequencyAboveOnset) {
  const FigureResult r = run_quick("5-4");
  EXPECT_GE(num(r, "points_above_onset"), 3.0);
  EXPECT_GT(num(r, "slope"), 0.0);
  EXPECT_GE(num(r, "r2"), 0.98);
  EXPECT_EQ(r.verdict, Verdict::Reproduced);
}

}  // namespace
}  // namespace heave::reproduce::test
