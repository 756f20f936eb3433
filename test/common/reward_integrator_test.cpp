#include "heave/common/reward_integrator.hpp"

#include <cmath>
#include <limits>
#include <numbers>

#include <gtest/gtest.h>

namespace heave {
namespace {

constexpr double g = RewardIntegrator::kGravity_mps2;

TEST(RewardIntegrator, PiecewiseLinearSignalsIntegrateExactly) {
  // x-dot ramps linearly, z-dot = +-0.2 (a triangle stroke), F_z linear in t crossing zero
  // mid-step: trapezoid plus the exact zero-crossing split give the closed forms.
  RewardIntegrator ri(2.0);
  const double dt = 0.001;
  const int n = 1000;  // T = 1 s
  for (int k = 0; k <= n; ++k) {
    const double t = k * dt;
    const bool first_half = k <= 500;  // by index: t = 0.5 belongs to the first half
    const double xdot = 0.1 + 0.05 * t;
    const double zdot = first_half ? 0.2 : -0.2;
    const double f = first_half ? 3.0 * (t - 0.2503) : -4.0;  // crosses zero inside a step
    ri.add(dt, xdot, f, zdot);
  }
  const auto r = ri.result();
  // ∫ x-dot = 0.1 + 0.025; ∫|F z-dot| over [0,0.5]: 0.6|t-0.2503|, over (0.5,1]: 0.8 per second.
  // The step from t = 0.5 to 0.501 switches sign of z-dot: power goes linearly in the trapezoid from
  // 0.2*3*(0.5-0.2503) to 0.8, both positive, so the rule integrates that step as a trapezoid.
  const double a = 0.2503, b = 0.5 - 0.2503;
  const double p_half = 0.2 * 3.0 * (0.5 - 0.2503);
  const double work = 0.6 * (a * a + b * b) / 2.0 + 0.5 * (p_half + 0.8) * dt + 0.8 * (0.5 - dt);
  EXPECT_NEAR(r.distance_m, 0.125, 1e-9 * 0.125);
  EXPECT_NEAR(r.work_J, work, 1e-9 * work);
  EXPECT_NEAR(r.reward, 2.0 * g * 0.125 / work, 1e-9 * r.reward);
  EXPECT_EQ(r.num_samples, n + 1);
  EXPECT_NEAR(r.duration_s, 1.0, 1e-12);
  EXPECT_TRUE(r.valid());
}

TEST(RewardIntegrator, SmoothSignalsConvergeToClosedForm) {
  // z = A sin(wt), F = k z-dot (linear damper): ∫|F z-dot| = k A^2 w^2 T / 2; x-dot = U constant.
  const double A = 0.03, w = 2 * std::numbers::pi, k = 5.0, U = 0.3;
  const int n = 200000;
  const double dt = 1.0 / n;
  RewardIntegrator ri(1.0);
  for (int i = 0; i <= n; ++i) {
    const double zdot = A * w * std::cos(w * i * dt);
    ri.add(dt, U, k * zdot, zdot);
  }
  const double work = k * A * A * w * w / 2.0;
  const auto r = ri.result();
  EXPECT_NEAR(r.work_J, work, 1e-9 * work);
  EXPECT_NEAR(r.distance_m, U, 1e-9 * U);
  EXPECT_NEAR(r.reward, g * U / work, 1e-9 * r.reward);
}

TEST(RewardIntegrator, ZeroEnergyPeriodIsFlaggedNotInfinite) {
  RewardIntegrator ri(1.0);
  for (int i = 0; i < 1000; ++i) ri.add(0.001, 0.2, 0.0, 0.1);
  const auto r = ri.result();
  EXPECT_TRUE(r.flags & RewardResult::kNoEnergy);
  EXPECT_EQ(r.reward, 0.0);
  EXPECT_TRUE(std::isfinite(r.reward));
  EXPECT_FALSE(r.valid());
}

TEST(RewardIntegrator, NonFiniteSamplesAreSkippedAndFlagged) {
  RewardIntegrator ri(1.0);
  ri.add(0.001, 0.1, 1.0, 1.0);
  ri.add(0.001, std::numeric_limits<double>::quiet_NaN(), 1.0, 1.0);
  ri.add(0.001, 0.1, 1.0, 1.0);
  const auto r = ri.result();
  EXPECT_TRUE(r.flags & RewardResult::kNonFinite);
  EXPECT_TRUE(std::isfinite(r.work_J));
  EXPECT_TRUE(std::isfinite(r.distance_m));
}

TEST(RewardIntegrator, ResetStartsANewPeriod) {
  RewardIntegrator ri(1.0);
  for (int i = 0; i < 10; ++i) ri.add(0.001, 1.0, 1.0, 1.0);
  ri.reset();
  EXPECT_EQ(ri.result().num_samples, 0);
  EXPECT_TRUE(ri.result().flags & RewardResult::kTooFewSamples);
  ri.add(0.001, 1.0, 2.0, 1.0);
  ri.add(0.001, 1.0, 2.0, 1.0);
  EXPECT_NEAR(ri.result().work_J, 0.002, 1e-15);
}

}  // namespace
}  // namespace heave
