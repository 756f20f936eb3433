#include "heave/common/waveform.hpp"

#include <cmath>
#include <limits>
#include <numbers>

#include <gtest/gtest.h>

namespace heave {
namespace {

double mean_abs_speed(const Waveform& w, int n = 200000) {
  double s = 0;
  for (int k = 0; k < n; ++k) s += std::abs(w.at((k + 0.5) * w.period_s() / n).zdot_mps);
  return s / n;
}
double integral_abs_speed_cubed(const Waveform& w, int n = 200000) {
  double s = 0;
  const double dt = w.period_s() / n;
  for (int k = 0; k < n; ++k) s += std::pow(std::abs(w.at((k + 0.5) * dt).zdot_mps), 3) * dt;
  return s;
}

TEST(Waveform, PassesThroughItsKnotsWithHalfPeriodAntisymmetry) {
  const Waveform w({0.2, 0.7, 1.0, 0.4, 0.1}, 1.0, 0.03);
  ASSERT_TRUE(w.well_formed());
  const auto k = w.knots_m();
  EXPECT_EQ(k[0], 0.0);
  EXPECT_NEAR(k[6], 0.0, 1e-15);
  EXPECT_EQ(k[12], 0.0);
  for (int i = 1; i <= 5; ++i) EXPECT_NEAR(k[i + 6], -k[i], 1e-15);
  for (int i = 0; i <= 12; ++i) EXPECT_NEAR(w.z(i / 12.0), k[i], 1e-15) << i;
  // Knot ratios follow the parameters (only the shape matters).
  EXPECT_NEAR(k[2] / k[3], 0.7, 1e-12);
  for (double t = 0.0; t < 1.0; t += 0.0137) EXPECT_NEAR(w.z(t + 0.5), -w.z(t), 1e-15);
}

TEST(Waveform, IsC2AcrossEveryKnotAndTheWrap) {
  const Waveform w({0.3, 1.0, -0.2, 0.8, 0.5}, 2.0, 0.04);
  // One-sided limits at each knot, extrapolated to second order from t -+ eps, so the only
  // mismatch left is a real jump in the spline's value, slope or curvature.
  const double eps = 1e-7;
  const double z_scale = w.amplitude_m(), v_scale = w.peak_speed_mps(), a_scale = w.peak_accel_mps2();
  for (int i = 0; i <= 12; ++i) {
    const double t = i * 2.0 / 12.0;
    const auto lo = w.at(t - eps), hi = w.at(t + eps);
    EXPECT_NEAR(lo.z_m + eps * lo.zdot_mps + 0.5 * eps * eps * lo.zddot_mps2,
                hi.z_m - eps * hi.zdot_mps + 0.5 * eps * eps * hi.zddot_mps2, 1e-9 * z_scale)
        << "knot " << i;
    EXPECT_NEAR(lo.zdot_mps + eps * lo.zddot_mps2, hi.zdot_mps - eps * hi.zddot_mps2, 1e-9 * v_scale) << "knot " << i;
    // z-ddot is linear on each segment: its jump is measured against the jerk bound times eps.
    EXPECT_NEAR(lo.zddot_mps2, hi.zddot_mps2, 1e-4 * a_scale) << "knot " << i;
  }
  // The wrap is the same point as t = 0 and t = T: periodic, not clamped (a clamped end would
  // force zero slope there).
  EXPECT_NEAR(w.at(-eps).zdot_mps + eps * w.at(-eps).zddot_mps2, w.at(eps).zdot_mps - eps * w.at(eps).zddot_mps2,
              1e-9 * v_scale);
  EXPECT_GT(std::abs(w.at(0.0).zdot_mps), 0.1 * v_scale);
}

TEST(Waveform, PeakEqualsAmplitudeForEveryShape) {
  for (auto p : {Preset::Sine, Preset::Square, Preset::Triangle}) {
    const auto w = Waveform::from_preset(p, 1.0, 0.025);
    double peak = 0;
    for (int k = 0; k < 100000; ++k) peak = std::max(peak, std::abs(w.z(k / 100000.0)));
    EXPECT_NEAR(peak, 0.025, 1e-9) << preset_name(p);
  }
  const Waveform odd({1.0, -3.0, 0.5, 2.0, -1.0}, 1.0, 0.01);
  double peak = 0;
  for (int k = 0; k < 200000; ++k) peak = std::max(peak, std::abs(odd.z(k / 200000.0)));
  EXPECT_NEAR(peak, 0.01, 1e-9);
}

TEST(Waveform, PresetsHaveMeanSpeedFourAT) {
  // With A = T = 1 and no extra extrema, z travels 4A per period: mean |z-dot| = 4 exactly.
  for (auto p : {Preset::Sine, Preset::Square, Preset::Triangle}) {
    EXPECT_NEAR(mean_abs_speed(Waveform::from_preset(p, 1.0, 1.0)), 4.0, 1e-6) << preset_name(p);
  }
}

TEST(Waveform, CubedSpeedIntegralsMatchTheirIdealShapes) {
  // Ideal sine: (2π)^3 · 4/(3π) = 105.27; ideal triangle: 4^3 = 64. The spline sine sits within
  // 0.1 % of the ideal (12 knots per period resolve a sine well). The spline triangle passes
  // through the triangle's knots but must turn round at the peak with continuous curvature, which
  // takes about one knot interval either side; to cover the same 4A per period it runs faster
  // elsewhere, so its integral is above 64 (measured 73.8, +15 %). What matters downstream (thesis
  // §5.2) still holds: its cubed-speed and squared-speed integrals are well below the sine's.
  const auto sine_w = Waveform::from_preset(Preset::Sine, 1, 1);
  const auto tri_w = Waveform::from_preset(Preset::Triangle, 1, 1);
  const double sine = integral_abs_speed_cubed(sine_w);
  const double tri = integral_abs_speed_cubed(tri_w);
  EXPECT_NEAR(sine, 32.0 * std::numbers::pi * std::numbers::pi / 3.0, 0.001 * 105.3);
  EXPECT_GT(tri, 64.0);
  EXPECT_LT(tri, 64.0 * 1.20);
  EXPECT_LT(tri, 0.75 * sine);
  // Mean squared speed: ideal sine 2π², ideal triangle 16; the spline triangle stays below the sine.
  double v2_sine = 0, v2_tri = 0;
  for (int k = 0; k < 100000; ++k) {
    const double t = (k + 0.5) / 100000;
    v2_sine += std::pow(sine_w.at(t).zdot_mps, 2) / 100000;
    v2_tri += std::pow(tri_w.at(t).zdot_mps, 2) / 100000;
  }
  EXPECT_NEAR(v2_sine, 2 * std::numbers::pi * std::numbers::pi, 0.001 * v2_sine);
  EXPECT_LT(v2_tri, 0.92 * v2_sine);
}

TEST(Waveform, EvaluationOfBadInputIsZeroNeverNaN) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const Waveform& w : {Waveform({nan, 1, 1, 1, 1}, 1.0, 0.03), Waveform({0, 0, 0, 0, 0}, 1.0, 0.03),
                            Waveform({1, 1, 1, 1, 1}, 0.0, 0.03), Waveform({1, 1, 1, 1, 1}, 1.0, nan),
                            Waveform({1e308, -1e308, 1e308, 1, 1}, 1.0, 0.03)}) {
    for (double t : {0.0, 0.1, 0.37, nan}) {
      const auto s = w.at(t);
      EXPECT_TRUE(std::isfinite(s.z_m) && std::isfinite(s.zdot_mps) && std::isfinite(s.zddot_mps2));
    }
  }
  EXPECT_FALSE(Waveform({0, 0, 0, 0, 0}, 1.0, 0.03).well_formed());
  EXPECT_FALSE(Waveform().well_formed());
  EXPECT_EQ(Waveform().z(0.3), 0.0);
}

bool has(const std::vector<Violation>& v, const std::string& limit) {
  for (const auto& x : v)
    if (x.limit == limit) return !x.message.empty();
  return false;
}

TEST(Waveform, ValidationNamesEachViolatedLimit) {
  WaveformLimits lim;
  lim.max_amplitude_m = 0.05;
  lim.max_speed_mps = 0.5;
  lim.max_accel_mps2 = 10;
  lim.min_period_s = 0.5;
  lim.max_period_s = 4;
  EXPECT_TRUE(Waveform::from_preset(Preset::Sine, 1.0, 0.03).validate(lim).empty());
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(has(Waveform({1, inf, 1, 1, 1}, 1.0, 0.03).validate(lim), "non_finite"));
  EXPECT_TRUE(has(Waveform({0, 0, 0, 0, 0}, 1.0, 0.03).validate(lim), "zero_shape"));
  EXPECT_TRUE(has(Waveform::from_preset(Preset::Sine, 0.2, 0.001).validate(lim), "period_s"));
  EXPECT_TRUE(has(Waveform::from_preset(Preset::Sine, 1.0, 0.08).validate(lim), "amplitude_m"));
  const auto fast = Waveform::from_preset(Preset::Square, 0.6, 0.05).validate(lim);
  EXPECT_TRUE(has(fast, "speed_mps"));
  EXPECT_TRUE(has(fast, "accel_mps2"));
  for (const auto& v : fast) EXPECT_GT(v.value, v.bound) << v.message;
}

TEST(Waveform, PeakSpeedAndAccelMatchSampling) {
  const Waveform w({0.5, 0.9, 1.0, 0.6, 0.2}, 1.3, 0.02);
  double vs = 0, as = 0;
  for (int k = 0; k < 400000; ++k) {
    const auto s = w.at(k * 1.3 / 400000);
    vs = std::max(vs, std::abs(s.zdot_mps));
    as = std::max(as, std::abs(s.zddot_mps2));
  }
  EXPECT_NEAR(w.peak_speed_mps(), vs, 1e-6 * vs);
  EXPECT_NEAR(w.peak_accel_mps2(), as, 1e-4 * as);
}

TEST(Waveform, ShapeDistanceIsScaleFree) {
  const auto a = Waveform::from_preset(Preset::Sine, 1.0, 0.03);
  const auto b = Waveform(Waveform::preset_params(Preset::Sine), 1.0, 0.01);
  EXPECT_NEAR(shape_distance(a, b), 0.0, 1e-12);
  EXPECT_GT(shape_distance(a, Waveform::from_preset(Preset::Triangle, 1.0, 0.03)), 0.01);
  EXPECT_EQ(parse_preset("triangle"), Preset::Triangle);
  EXPECT_FALSE(parse_preset("sawtooth"));
}

}  // namespace
}  // namespace heave
