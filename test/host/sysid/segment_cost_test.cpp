// SegmentCost (segment_cost.hpp): the Huber loss as a residual (its square is Huber's ρ, continuous
// at ±delta, the sign kept), and a Jacobian that is the same to the last bit whether its columns
// are differenced on one thread or on two.
#include "heave/sysid/segment_cost.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "heave/common/rig_spec.hpp"
#include "heave/sim/plant_file.hpp"

namespace heave::sysid {
namespace {

constexpr double kDelta = 2.0;

TEST(Robust, IsTheResidualInsideDeltaAndHubersRhoBeyond) {
  for (double r : {-1.5, 0.0, 0.3, 2.0}) EXPECT_EQ(robust(r, kDelta), r);
  for (double r : {2.5, 7.0, 100.0, -3.0, -50.0}) {
    const double rho = 2.0 * kDelta * std::abs(r) - kDelta * kDelta;
    EXPECT_NEAR(robust(r, kDelta) * robust(r, kDelta), rho, 1e-12 * rho) << r;
    EXPECT_EQ(std::signbit(robust(r, kDelta)), std::signbit(r)) << r;
    EXPECT_LT(std::abs(robust(r, kDelta)), std::abs(r)) << "a large residual pulls less than its square";
  }
  EXPECT_NEAR(robust(kDelta + 1e-9, kDelta), kDelta, 1e-8) << "continuous at delta";
}

// 12 s of a 40 mm sine with the wing turning at 1 rad/s: a segment the model can run.
Segment sine_segment() {
  Segment seg;
  for (int i = 0; i < 12000; ++i) {
    heave::raw_sample_t s{};
    s.tick = i;
    const double t = i * rig_spec::kTick_s;
    s.z_m = std::round(0.04 * std::sin(2.0 * std::numbers::pi * t) * 1e6) * 1e-6;
    s.angle_rad = std::round(t * 5000.0 / (2.0 * std::numbers::pi)) * 2.0 * std::numbers::pi / 5000.0;
    s.force_N = 2.0 * std::sin(2.0 * std::numbers::pi * t + 0.3);
    seg.samples.push_back(s);
  }
  return seg;
}

std::vector<double> jacobian(const SegmentModel& model, int threads, std::vector<double>& residuals) {
  Scales scales{0.3, 0.1, 0.01};
  Setup setup;
  setup.start = sim::shipped_plant(sim::Wing::Rigid);
  for (int k = 0; k < kNumParams; ++k)
    setup.scale[static_cast<std::size_t>(k)] = get(setup.start, static_cast<Param>(k));
  setup.scales = &scales;
  setup.step = 1e-2;
  setup.huber_delta = kDelta;
  setup.threads = threads;
  const SegmentCost cost(model, setup);
  const auto n = static_cast<std::size_t>(cost.num_residuals());
  std::vector<double> x(kNumParams, 1.0), jac(n * kNumParams);
  std::vector<const double*> xp;
  std::vector<double*> jp;
  for (int k = 0; k < kNumParams; ++k) {
    xp.push_back(&x[static_cast<std::size_t>(k)]);
    jp.push_back(&jac[static_cast<std::size_t>(k) * n]);
  }
  residuals.assign(n, 0.0);
  EXPECT_TRUE(cost.Evaluate(xp.data(), residuals.data(), jp.data()));
  return jac;
}

TEST(SegmentCost, DifferencesTheSameJacobianOnOneThreadAndOnTwo) {
  const Segment seg = sine_segment();
  const SegmentModel model(seg);
  std::vector<double> r1, r2;
  const std::vector<double> one = jacobian(model, 1, r1), two = jacobian(model, 2, r2);
  ASSERT_FALSE(one.empty());
  EXPECT_EQ(one, two);
  EXPECT_EQ(r1, r2);
  EXPECT_TRUE(std::any_of(one.begin(), one.end(), [](double v) { return v != 0.0; }))
      << "the residuals feel the parameters";
  EXPECT_TRUE(std::all_of(r1.begin(), r1.end(), [](double v) { return std::isfinite(v); }));
}

}  // namespace
}  // namespace heave::sysid
