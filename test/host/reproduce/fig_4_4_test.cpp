// Fig. 4-4 on the quick data (3 runs of 8 updates of 6-flap trials). The full run does not
// reproduce the thesis' "shell better" on our plant (docs/reproduce.md), so the quick data's
// ordering is not asserted: the test checks the numbers are fractions of the optimum and the
// verdict is the criterion applied to the numbers.
#include "quick_figure.hpp"

namespace heave::reproduce::test {
namespace {

TEST(Fig44, VerdictFollowsTheShellAgainstGaussianNumbers) {
  const FigureResult r = run_quick("4-4");
  for (const char* k : {"final_gaussian", "final_shell"}) {
    EXPECT_GT(num(r, k), 0.0) << k;
    EXPECT_LE(num(r, k), 1.0 + 1e-9) << k << ": a fraction of the optimum";
  }
  EXPECT_GT(num(r, "late_gaussian"), 0.0);
  EXPECT_GT(num(r, "late_shell"), 0.0);
  const int wins =
      int(num(r, "final_shell") > num(r, "final_gaussian")) + int(num(r, "late_shell") > num(r, "late_gaussian"));
  EXPECT_EQ(num(r, "wins"), wins);
  EXPECT_EQ(r.verdict, wins == 2 ? Verdict::Reproduced : wins == 1 ? Verdict::Partly : Verdict::NotReproduced);
}

}  // namespace
}  // namespace heave::reproduce::test
