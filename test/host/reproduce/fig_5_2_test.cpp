// Fig. 5-2 on the quick data (200 flaps a run): the rigid wing's shape moves toward the triangle.
// Whether it gets close enough, and whether the pitching wing's differs enough, is the verdict's.
#include "quick_figure.hpp"

namespace heave::reproduce::test {
namespace {

TEST(Fig52, RigidShapeMovesTowardTheTriangle) {
  const FigureResult r = run_quick("5-2");
  EXPECT_LT(num(r, "rigid_final_distance"), num(r, "rigid_start_distance"));
  const bool closer = num(r, "rigid_final_distance") < 0.5 * num(r, "rigid_start_distance");
  const bool different = num(r, "pitching_final_distance") > 2.0 * num(r, "rigid_final_distance");
  EXPECT_EQ(r.verdict, closer && different   ? Verdict::Reproduced
                       : closer || different ? Verdict::Partly
                                             : Verdict::NotReproduced);
}

}  // namespace
}  // namespace heave::reproduce::test
