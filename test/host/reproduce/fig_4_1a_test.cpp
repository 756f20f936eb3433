// Fig. 4-1a on the quick data. The quick run's random matrices are too few for every step
// N -> N+1 to fall (the full run's verdict decides that); the claim checked here is what the
// quick counts resolve: on A = I every step falls, and N = 10 learns less than N = 2 in both.
#include "quick_figure.hpp"

namespace heave::reproduce::test {
namespace {

TEST(Fig41a, CostReductionFallsWithTheNumberOfParameters) {
  const FigureResult r = run_quick("4-1a");
  EXPECT_EQ(num(r, "identity_monotone"), 1.0);
  for (const char* family : {"identity", "random"}) {
    const std::string f(family);
    const double gap = num(r, f + "_n2") - num(r, f + "_n10");
    EXPECT_GT(gap, 3.0 * std::hypot(num(r, f + "_n2_se"), num(r, f + "_n10_se"))) << f;
  }
  // Gradient descent on A = I takes WP's expected step, whatever N: 200 log10(1/0.96) decades.
  EXPECT_NEAR(num(r, "gd"), 200.0 * std::log10(1.0 / 0.96), 1e-9);
  const bool monotone = num(r, "monotone") == 1.0;
  EXPECT_EQ(r.verdict, monotone ? Verdict::Reproduced : Verdict::Partly);
}

}  // namespace
}  // namespace heave::reproduce::test
