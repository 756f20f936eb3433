// Fig. 4-2 on the quick data: both samplers learn the swing-up (the cost falls well below
// hanging's), and the verdict is the criterion applied to the numbers.
#include <cstdio>

#include "quick_figure.hpp"

namespace heave::reproduce::test {
namespace {

TEST(Fig42, BothSamplersLearnAndTheVerdictFollowsTheNumbers) {
  const FigureResult r = run_quick("4-2");
  std::printf("%s\n", r.ours.c_str());
  EXPECT_NEAR(num(r, "start_cost"), num(r, "hanging"), 1e-9 * num(r, "hanging")) << "both start from f = 0";
  EXPECT_LT(num(r, "gaussian_final"), 0.8 * num(r, "start_cost"));
  EXPECT_LT(num(r, "reshaped_final"), 0.8 * num(r, "start_cost"));
  const bool end_better =
      num(r, "reshaped_final") <
      num(r, "gaussian_final") - 2.0 * std::hypot(num(r, "reshaped_final_se"), num(r, "gaussian_final_se"));
  EXPECT_NE(r.verdict, end_better ? Verdict::NotReproduced : Verdict::Reproduced);
}

}  // namespace
}  // namespace heave::reproduce::test
