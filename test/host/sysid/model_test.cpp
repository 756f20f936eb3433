// SegmentModel (model.hpp): driven with the measured z of a noise-free excitation of the same
// plant, the model reproduces the logged load-cell force and wing speed closely, and a plant with
// another added mass or drag does not: the residuals are what a fit can work on. With the gust
// filter it follows a turbulent plant closer than without.
#include "heave/sysid/model.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "heave/common/rig_spec.hpp"
#include "heave/sim/plant_file.hpp"
#include "heave/sysid/excite.hpp"
#include "heave/sysid/gust_filter.hpp"

namespace heave::sysid {
namespace {

namespace fs = std::filesystem;
constexpr double kForceFloor = 0.015;  // of the force's rms
// A difference of two angles each rounded to 1/5000 rev: rms q / sqrt(6) over kRateWindowTicks.
const double kRateQuantisation_radps =
    2.0 * std::numbers::pi / rig_spec::kRotaryCountsPerRev / std::sqrt(6.0) / (kRateWindowTicks * rig_spec::kTick_s);
constexpr double kQuantisationMargin = 1.15;
constexpr double kGustFilterGain = 0.8;  // the filter takes at least a fifth off each signal's misfit

LogData excitation_log(const sim::PlantConfig& plant, int flaps, double noise_level) {
  const fs::path dir = fs::temp_directory_path() / ("heave_sysid_model_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  ExciteOptions eo;
  eo.flaps = flaps;
  eo.spin_down_s = 10.0;
  const ExciteResult r = excite_in_process(plant, dir, eo, noise_level);
  EXPECT_TRUE(r.ok) << r.outcome;
  LogData d = load_runs({dir});
  fs::remove_all(dir);
  return d;
}

LogData noise_free_log(const sim::PlantConfig& plant, int flaps) { return excitation_log(plant, flaps, 0.0); }

double rms(const std::vector<double>& v, std::size_t from, std::size_t to) {
  double s = 0.0;
  for (std::size_t i = from; i < to; ++i) s += v[i] * v[i];
  return std::sqrt(s / static_cast<double>(to - from));
}

struct Misfit {
  double force_N, rate_radps, force_signal_N, rate_signal_radps;
};

Misfit misfit(const SegmentModel& m, const sim::PlantConfig& plant, bool gust_filter = false) {
  std::vector<double> r(static_cast<std::size_t>(m.force_residuals() + m.rate_residuals()));
  m.residuals(plant, r.data(), gust_filter);
  const auto nf = static_cast<std::size_t>(m.force_residuals());
  const Prediction p = m.predict(plant, gust_filter);
  std::vector<double> rate, force;
  for (double v : p.measured_rate_radps)
    if (!std::isnan(v)) rate.push_back(v);
  for (double v : p.measured_force_N)
    if (!std::isnan(v)) force.push_back(v);
  return {rms(r, 0, nf), rms(r, nf, r.size()), rms(force, 0, force.size()), rms(rate, 0, rate.size())};
}

// The variance of the 10-tick block mean of the force residual, over the blocks the plate moves
// in, and the lag-1 correlation of neighbouring blocks.
struct BlockNoise {
  double variance_N2, lag1;
};
BlockNoise block_noise(const Prediction& p) {
  constexpr std::size_t kFrom = 3000, kBlock = GustFilter::kBlockTicks;
  double s = 0.0, s2 = 0.0, lag = 0.0, prev = 0.0;
  int n = 0, pairs = 0;
  bool have_prev = false;
  for (std::size_t b = kFrom; b + kBlock < p.raw_force_N.size(); b += kBlock) {
    double sum = 0.0;
    bool moving = false;
    for (std::size_t i = b; i < b + kBlock; ++i) {
      sum += p.raw_measured_force_N[i] - p.raw_force_N[i];
      moving = moving || std::abs(p.zdot_mps[i]) > kRestSpeed_mps;
    }
    if (!moving) {
      have_prev = false;
      continue;
    }
    const double mean = sum / kBlock;
    s += mean;
    s2 += mean * mean;
    ++n;
    if (have_prev) {
      lag += prev * mean;
      ++pairs;
    }
    prev = mean;
    have_prev = true;
  }
  const double var = s2 / n - (s / n) * (s / n);
  return {var, lag / pairs / (s2 / n)};
}

TEST(SegmentModel, ReproducesANoiseFreeLogOfTheSamePlant) {
  const sim::PlantConfig plant = sim::shipped_plant(sim::Wing::Rigid);
  const LogData d = noise_free_log(plant, 12);
  ASSERT_EQ(d.segments.size(), 1u) << "one stretch from the end of centring to the end of the spin-down";
  const SegmentModel m(d.segments.front());
  EXPECT_GT(m.duration_s(), 30.0);
  EXPECT_GT(m.rest_ticks().size(), 5000u) << "the spin-down holds the plate still";
  const Misfit f = misfit(m, plant);
  std::printf("force rms %.4g of %.4g N, rate rms %.4g of %.4g rad/s\n", f.force_N, f.force_signal_N, f.rate_radps,
              f.rate_signal_radps);
  EXPECT_GT(f.force_signal_N, 0.3);
  EXPECT_GT(f.rate_signal_radps, 0.5);
  // The floor (docs/sysid.md §1): z-ddot timed like the rig's drive leaves 1.1 % of the force
  // (2.6 % when it was centred on the sample); the wing speed's is the rotary encoder's own
  // quantisation, which the model's exact angle does not share.
  EXPECT_LT(f.force_N, kForceFloor * f.force_signal_N);
  EXPECT_LT(f.rate_radps, kQuantisationMargin * kRateQuantisation_radps);
  // The gust filter's observation noise is this floor (gust_filter.hpp, calibrated on this log).
  const BlockNoise b = block_noise(m.predict(plant));
  const sim::Plant p(plant);
  const GustFilter gust(plant, p.heaving_mass_kg(), rig_spec::kTick_s);
  std::printf("10 ms block mean: %.4g N rms (lag-1 correlation %.2f); the filter assumes %.4g N rms\n",
              std::sqrt(b.variance_N2), b.lag1, std::sqrt(gust.observation_variance()));
  EXPECT_NEAR(gust.observation_variance() / b.variance_N2, 1.0, 0.1);
  // Another plant misfits by much more: the residuals feel the parameters.
  sim::PlantConfig other = plant;
  set(other, Param::AddedMass, 1.3 * get(plant, Param::AddedMass));
  set(other, Param::BaseDrag, 1.3 * get(plant, Param::BaseDrag));
  const Misfit g = misfit(m, other);
  EXPECT_GT(g.force_N, 3.0 * f.force_N);
  EXPECT_GT(g.rate_radps, 3.0 * f.rate_radps);
}

// At noise level 1 the plant's turbulence scales its pressure loads by a few per cent for a quarter
// second at a time (docs/sim.md §3.4). The gust filter (gust_filter.hpp) estimates it from the
// force, so the true plant's model misfits both signals less with it than without; with no
// turbulence in the plant file the filter is off and changes nothing.
TEST(SegmentModel, TheGustFilterFollowsThePlantsTurbulence) {
  const sim::PlantConfig plant = sim::shipped_plant(sim::Wing::Rigid);
  const LogData d = excitation_log(plant, 12, 1.0);
  ASSERT_FALSE(d.segments.empty());
  const SegmentModel m(d.segments.front());
  const Misfit off = misfit(m, plant), on = misfit(m, plant, true);
  std::printf("force rms %.4g -> %.4g N, wing speed rms %.4g -> %.4g rad/s with the gust filter\n", off.force_N,
              on.force_N, off.rate_radps, on.rate_radps);
  EXPECT_LT(on.force_N, kGustFilterGain * off.force_N);
  EXPECT_LT(on.rate_radps, kGustFilterGain * off.rate_radps);
  sim::PlantConfig calm = plant;
  calm.turbulence_rel = 0.0;
  std::vector<double> a(static_cast<std::size_t>(m.force_residuals() + m.rate_residuals())), b(a.size());
  m.residuals(calm, a.data(), false);
  m.residuals(calm, b.data(), true);
  EXPECT_EQ(a, b) << "no turbulence in the plant file: the filter is off";
}

// A hand-made segment: 8 s of a 30 mm sine, then 8 s with the plate still while the wing turns on.
// Only the wing-speed residuals whose whole window lies in the still part are the coasting wing's
// (docs/sysid.md §1: they get a noise scale of their own).
TEST(SegmentModel, MarksTheWingSpeedResidualsOfThePlateAtRest) {
  constexpr int kMovingTicks = 8000, kStillTicks = 8000;
  Segment seg;
  for (int i = 0; i < kMovingTicks + kStillTicks; ++i) {
    heave::raw_sample_t s{};
    s.tick = i;
    const double t = std::min(i, kMovingTicks) * rig_spec::kTick_s;  // z stops at 0 at the end of the sine
    s.z_m = std::round(0.03 * std::sin(2.0 * std::numbers::pi * t) * 1e6) * 1e-6;
    s.angle_rad = 1.0 * i * rig_spec::kTick_s;
    seg.samples.push_back(s);
  }
  const SegmentModel m(seg);
  ASSERT_EQ(m.rate_at_rest().size(), static_cast<std::size_t>(m.rate_residuals()));
  int still = 0, moving = 0;
  const int first = static_cast<int>(kWarmup_s / rig_spec::kTick_s);
  for (std::size_t k = 0; k < m.rate_at_rest().size(); ++k) {
    const int tick = first + static_cast<int>(k) * kRateEveryTicks;
    const bool window_still = tick - kRateWindowTicks / 2 > kMovingTicks + 1;
    const bool window_moving = tick + kRateWindowTicks / 2 < kMovingTicks - 1;
    if (window_still) {
      EXPECT_EQ(m.rate_at_rest()[k], 1) << "tick " << tick;
    }
    if (window_moving) {
      EXPECT_EQ(m.rate_at_rest()[k], 0) << "tick " << tick;
    }
    (m.rate_at_rest()[k] ? still : moving) += 1;
  }
  EXPECT_NEAR(still, kStillTicks / double(kRateEveryTicks), 3.0);
  EXPECT_NEAR(moving, (kMovingTicks - first) / double(kRateEveryTicks), 3.0);
  std::vector<double> r(static_cast<std::size_t>(m.force_residuals() + m.rate_residuals()));
  EXPECT_TRUE(m.residuals(sim::shipped_plant(sim::Wing::Rigid), r.data())) << "the shipped plant does not diverge";
  for (double v : r) ASSERT_TRUE(std::isfinite(v));
}

TEST(SegmentModel, ParametersRoundTripThroughThePlantConfigWithinTheirBounds) {
  sim::PlantConfig c = sim::shipped_plant(sim::Wing::Rigid);
  for (const ParamInfo& p : param_table()) {
    EXPECT_LT(p.lo, get(c, p.id)) << p.key << ": the shipped value lies inside the bounds";
    EXPECT_GT(p.hi, get(c, p.id)) << p.key;
    set(c, p.id, 0.5 * (p.lo + p.hi));
    EXPECT_EQ(get(c, p.id), 0.5 * (p.lo + p.hi)) << p.key;
    EXPECT_EQ(&info(p.id), &p);
  }
}

}  // namespace
}  // namespace heave::sysid
