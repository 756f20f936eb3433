// Fig. 5-1 on the quick data (2 runs of 200 flaps per start). 200 flaps are a fifth of the
// thesis' budget: the runs have not converged, and the verdict says so from the numbers; what is
// checked is that learning from the square (the poorer start) improves, and that the verdict is
// the criterion applied to the numbers.
#include "quick_figure.hpp"

namespace heave::reproduce::test {
namespace {

TEST(Fig51, SquareStartImprovesAndTheVerdictFollowsTheNumbers) {
  const FigureResult r = run_quick("5-1");
  EXPECT_GE(num(r, "trials"), 150.0) << "one flap per trial, 200 flaps";
  EXPECT_GT(num(r, "square_final"), 1.05 * num(r, "square_start"));
  const bool improved =
      num(r, "sine_final") > 1.05 * num(r, "sine_start") && num(r, "square_final") > 1.05 * num(r, "square_start");
  const Verdict expected = improved && num(r, "gap") <= 0.03 ? Verdict::Reproduced
                           : improved                        ? Verdict::Partly
                                                             : Verdict::NotReproduced;
  EXPECT_EQ(r.verdict, expected);
}

}  // namespace
}  // namespace heave::reproduce::test
