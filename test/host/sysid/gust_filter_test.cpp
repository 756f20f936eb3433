// GustFilter (gust_filter.hpp): fed the force residual of a gust it has not yet applied, it tracks
// an Ornstein-Uhlenbeck gust of the plant file's rms and correlation time, its error as large as
// its variance says; with no slope (the plate
// at rest) it forgets toward 0; it stays within its bound, ignores non-finite input, and is off
// for a plant without turbulence.
#include "heave/sysid/gust_filter.hpp"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "heave/common/rig_spec.hpp"
#include "heave/sim/plant_file.hpp"

namespace heave::sysid {
namespace {

constexpr double kDt = rig_spec::kTick_s;
constexpr double kHeavingMass_kg = 1.8;  // the rigid plate with its added mass, about
constexpr double kSlope_N = -3.0;        // d(force)/dg: a pressure force of 3 N
constexpr int kTicks = 60000;

sim::PlantConfig turbulent() { return sim::shipped_plant(sim::Wing::Rigid); }

TEST(GustFilter, TracksAnOrnsteinUhlenbeckGustAsWellAsItSays) {
  const sim::PlantConfig c = turbulent();
  ASSERT_GT(c.turbulence_rel, 0.0);
  GustFilter f(c, kHeavingMass_kg, kDt);
  ASSERT_TRUE(f.on());
  // White noise per tick whose block mean has the variance the filter assumes.
  const double noise_N = std::sqrt(f.observation_variance() * GustFilter::kBlockTicks);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> normal;
  const double a = std::exp(-kDt / c.turbulence_corr_s), sigma = c.turbulence_rel;
  double truth = 0.0, applied = 0.0, err2 = 0.0, p_sum = 0.0, cov = 0.0, var_t = 0.0, var_e = 0.0;
  for (int i = 0; i < kTicks; ++i) {
    truth = a * truth + sigma * std::sqrt(1.0 - a * a) * normal(rng);
    // The model predicted this tick's force with the gust it applied: the residual is the rest.
    const double residual = kSlope_N * (truth - applied) + noise_N * normal(rng);
    applied = f.update(residual, kSlope_N);
    if (i < kTicks / 10) continue;  // the start: the estimate settles
    err2 += (applied - truth) * (applied - truth);
    p_sum += f.variance();
    cov += applied * truth;
    var_t += truth * truth;
    var_e += applied * applied;
  }
  const double n = 0.9 * kTicks;
  const double rms_error = std::sqrt(err2 / n), claimed = std::sqrt(p_sum / n);
  const double correlation = cov / std::sqrt(var_t * var_e);
  std::printf("gust rms %.4f, estimate's error rms %.4f (it claims %.4f), correlation %.3f\n", std::sqrt(var_t / n),
              rms_error, claimed, correlation);
  EXPECT_GT(correlation, 0.9);
  EXPECT_LT(rms_error, 0.5 * sigma);
  EXPECT_NEAR(rms_error / claimed, 1.0, 0.25) << "its variance is the error it makes";
}

TEST(GustFilter, ForgetsTowardZeroWhenTheForceSaysNothing) {
  const sim::PlantConfig c = turbulent();
  GustFilter f(c, kHeavingMass_kg, kDt);
  double g = 0.0;
  for (int i = 0; i < 1000; ++i) g = f.update(0.2, kSlope_N);  // a steady push: the gust is negative
  EXPECT_LT(g, -0.5 * c.turbulence_rel);
  const double pushed = g;
  const int ticks = static_cast<int>(c.turbulence_corr_s / kDt);
  for (int i = 0; i < ticks; ++i) g = f.update(0.0, 0.0);  // the plate at rest: no slope
  EXPECT_NEAR(g, pushed * std::exp(-1.0), 0.01 * std::abs(pushed)) << "one correlation time: 1/e of it left";
  for (int i = 0; i < 20 * ticks; ++i) g = f.update(0.0, 0.0);
  EXPECT_NEAR(f.variance(), c.turbulence_rel * c.turbulence_rel, 1e-6) << "back to the prior";
}

TEST(GustFilter, StaysWithinItsBoundAndIgnoresNonFiniteInput) {
  const sim::PlantConfig c = turbulent();
  GustFilter f(c, kHeavingMass_kg, kDt);
  double g = 0.0;
  for (int i = 0; i < 10000; ++i) g = f.update(-1e3, kSlope_N);  // a model far off: it would want a huge gust
  EXPECT_DOUBLE_EQ(g, GustFilter::kMaxSigmas * c.turbulence_rel);
  for (int i = 0; i < 100; ++i) g = f.update(std::nan(""), kSlope_N);
  EXPECT_TRUE(std::isfinite(g));
  for (int i = 0; i < 100; ++i) g = f.update(0.1, INFINITY);
  EXPECT_TRUE(std::isfinite(g));
}

TEST(GustFilter, NeverReversesTheLoadsOfAStormyPlant) {
  sim::PlantConfig c = turbulent();
  c.turbulence_rel = 0.5;  // 5 sigma would be a factor of -1.5
  GustFilter f(c, kHeavingMass_kg, kDt);
  double g = 0.0;
  for (int i = 0; i < 10000; ++i) g = f.update(1e3, kSlope_N);
  EXPECT_DOUBLE_EQ(1.0 + g, GustFilter::kMinFactor);
}

TEST(GustFilter, IsOffForAPlantWithoutTurbulence) {
  sim::PlantConfig c = turbulent();
  c.turbulence_rel = 0.0;
  GustFilter f(c, kHeavingMass_kg, kDt);
  EXPECT_FALSE(f.on());
  for (int i = 0; i < 100; ++i) EXPECT_EQ(f.update(1.0, kSlope_N), 0.0);
}

}  // namespace
}  // namespace heave::sysid
