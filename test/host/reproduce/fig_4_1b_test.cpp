// Fig. 4-1b on the quick data: splits with a higher SNR give a better first update.
#include "quick_figure.hpp"

namespace heave::reproduce::test {
namespace {

TEST(Fig41b, HigherSnrSplitsImproveTheFirstUpdateMore) {
  const FigureResult r = run_quick("4-1b");
  EXPECT_GE(num(r, "concordance"), 0.95);
  EXPECT_NEAR(num(r, "best_gain_sigma1_sq"), num(r, "slsqp_sigma1_sq"), 0.1 / 20 + 1e-12);
  EXPECT_GT(num(r, "best_gain"), 1.5 * num(r, "isotropic_gain")) << "a real gain over the isotropic split";
  EXPECT_EQ(r.verdict, Verdict::Reproduced);
}

}  // namespace
}  // namespace heave::reproduce::test
