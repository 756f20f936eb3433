// predict_reward (reward_prediction.hpp): the fitted plant's reward, its standard error the
// reward's gradient through the fit's covariance (checked against a wider difference of
// steady_reward), no variance from a parameter kept at START, and a covariance of the wrong size
// refused as NaN rather than read out of bounds.
#include "heave/sysid/reward_prediction.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "heave/common/rig_spec.hpp"
#include "heave/sim/plant_file.hpp"
#include "heave/sim/prescribed_run.hpp"

namespace heave::sysid {
namespace {

constexpr double kLiftSe = 0.02;  // a standard error of the separated lift coefficient [-]

// A fit of the shipped plant (its separated lift times lift_factor) whose only identified parameter
// is the separated lift.
FitResult lift_only_fit(double se, double lift_factor = 1.0) {
  FitResult r;
  r.fitted = sim::shipped_plant(sim::Wing::Rigid);
  r.fitted.separated_lift_coeff *= lift_factor;
  for (const ParamInfo& p : param_table()) {
    Estimate e;
    e.param = p.id;
    e.start = e.value = get(r.fitted, p.id);
    e.identifiable = p.id == Param::SeparatedLift;
    e.se = e.identifiable ? se : std::nan("");
    r.estimates.push_back(e);
  }
  const auto n = static_cast<Eigen::Index>(r.estimates.size());
  r.covariance = Eigen::MatrixXd::Zero(n, n);
  const auto lift = static_cast<Eigen::Index>(Param::SeparatedLift);
  r.covariance(lift, lift) = se * se;
  return r;
}

Waveform sine() {
  return Waveform::from_preset(Preset::Sine, rig_spec::kNominalPeriod_s, rig_spec::kNominalAmplitude_m);
}

TEST(PredictReward, IsTheGradientThroughTheCovariance) {
  const FitResult fit = lift_only_fit(kLiftSe);
  const RewardPrediction p = predict_reward(fit, sine());
  EXPECT_DOUBLE_EQ(p.reward, sim::steady_reward(fit.fitted, sine()));
  // An independent, wider central difference of the reward in the lift.
  const double lift = fit.fitted.separated_lift_coeff, h = 0.015 * lift;
  sim::PlantConfig up = fit.fitted, down = fit.fitted;
  up.separated_lift_coeff = lift + h;
  down.separated_lift_coeff = lift - h;
  const double slope = (sim::steady_reward(up, sine()) - sim::steady_reward(down, sine())) / (2.0 * h);
  ASSERT_GT(std::abs(slope), 0.0) << "the sine's reward feels the lift";
  EXPECT_NEAR(p.se, std::abs(slope) * kLiftSe, 0.05 * std::abs(slope) * kLiftSe);
  const auto i = static_cast<std::size_t>(Param::SeparatedLift);
  EXPECT_NEAR(p.elasticity[i], slope * lift / p.reward, 0.05 * std::abs(slope * lift / p.reward));
  for (std::size_t k = 0; k < p.elasticity.size(); ++k) {
    if (k != i) {
      EXPECT_EQ(p.elasticity[k], 0.0) << "a parameter kept at START carries no variance";
    }
  }
  EXPECT_NEAR(predict_reward(lift_only_fit(2.0 * kLiftSe), sine()).se, 2.0 * p.se, 1e-9);
  EXPECT_EQ(predict_reward(lift_only_fit(0.0), sine()).se, 0.0);
  EXPECT_TRUE(p.smooth);
}

// The sine's reward on the shipped plant jumps where the separated lift is a few per cent lower (the
// wing's steady state changes; docs/sysid.md §3): found by a scan, a fit placed 1.5 % of the lift
// above the jump has its 2 % steps straddle it and its 1 % steps not, and is flagged not smooth.
TEST(PredictReward, FlagsARewardThatJumpsWithinTwoStepsOfTheEstimate) {
  const sim::PlantConfig shipped = sim::shipped_plant(sim::Wing::Rigid);
  double jump = 0.0, at = 0.0, previous = 0.0;
  for (int k = -40; k <= 0; ++k) {
    sim::PlantConfig c = shipped;
    const double f = 1.0 + 0.0025 * k;
    c.separated_lift_coeff *= f;
    const double r = sim::steady_reward(c, sine());
    if (k > -40 && std::abs(r - previous) > jump) {
      jump = std::abs(r - previous);
      at = f - 0.00125;
    }
    previous = r;
  }
  ASSERT_GT(jump, 0.05 * previous) << "the shipped plant's sine reward jumps within 10 % below its lift";
  const RewardPrediction p = predict_reward(lift_only_fit(kLiftSe, at + 0.015), sine());
  EXPECT_FALSE(p.smooth) << "the jump lies 1.5 % of the lift below the estimate";
}

TEST(PredictReward, ACovarianceOfTheWrongSizeGivesNoStandardError) {
  FitResult fit = lift_only_fit(kLiftSe);
  fit.covariance = Eigen::MatrixXd::Zero(2, 2);
  const RewardPrediction p = predict_reward(fit, sine());
  EXPECT_TRUE(std::isnan(p.se));
  EXPECT_DOUBLE_EQ(p.reward, sim::steady_reward(fit.fitted, sine()));
}

}  // namespace
}  // namespace heave::sysid
