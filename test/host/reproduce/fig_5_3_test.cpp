// Fig. 5-3 on the quick data, the firmware core in the loop: after a change of policy the rig's
// reward moves the right way at once.
#include "quick_figure.hpp"

namespace heave::reproduce::test {
namespace {

TEST(Fig53, FirstFlapAfterAChangeMovesTheRightWayAndSettlesInTwo) {
  const FigureResult r = run_quick("5-3");
  EXPECT_NE(num(r, "step"), 0.0) << "the two policies must earn different rewards";
  EXPECT_EQ(num(r, "direction_right"), 1.0);
  EXPECT_LE(num(r, "second_flap_fraction_a"), 0.25);
  EXPECT_LE(num(r, "second_flap_fraction_b"), 0.25);
  EXPECT_EQ(r.verdict, Verdict::Reproduced);
}

}  // namespace
}  // namespace heave::reproduce::test
