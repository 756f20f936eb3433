// Fig. 4-3 on the quick data: the shell's best radius grows and its best SNR falls with noise.
#include "quick_figure.hpp"

namespace heave::reproduce::test {
namespace {

TEST(Fig43, ShellSnrPeakMovesOutAndDownWithNoise) {
  const FigureResult r = run_quick("4-3");
  EXPECT_NEAR(num(r, "snr_small_noise_free"), 3.0, 0.15);
  EXPECT_NEAR(num(r, "snr_small_noisy"), 1.0, 0.1);
  EXPECT_GT(num(r, "peak_radius_high_noise"), num(r, "peak_radius_low_noise"));
  EXPECT_LT(num(r, "peak_snr_high_noise"), num(r, "peak_snr_low_noise"));
  EXPECT_EQ(num(r, "checks_passed"), 5.0);
  EXPECT_EQ(r.verdict, Verdict::Reproduced);
}

}  // namespace
}  // namespace heave::reproduce::test
