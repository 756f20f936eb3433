// How far a fitted model's reward can be trusted (docs/sysid.md §3): the fitted plant's noise-free
// reward of a waveform (sim::steady_reward) with its standard error by the delta method, the
// reward's gradient in the identified parameters (central differences) through the fit's covariance.
// The parameters kept at START carry no variance in it: their error is not counted, and a waveform
// that leans on one of them can miss by more than its standard error says. The covariance is the
// output-error fit's, which knows the sensors' noise but not the plant's turbulence (docs/sysid.md §5).
#pragma once

#include <vector>

#include "heave/common/waveform.hpp"
#include "heave/sysid/fit.hpp"

namespace heave::sysid {

struct RewardPrediction {
  double reward = 0.0;  // the fitted plant's noise-free reward, c of eq. 3.3 [-]
  double se = 0.0;      // its standard error [-]
  // d ln(reward) / d ln(parameter) at the estimate, indexed as FitResult::estimates (0 for a
  // parameter kept at START): how strongly the waveform's reward leans on each parameter.
  std::vector<double> elasticity;
  // False when the standard error from slopes over steps of twice relative_step differs from `se` by
  // more than kRoughSlopeShare of the larger: the reward is not smooth within the steps (the wing's
  // steady state can jump, docs/sysid.md §3), and its standard error means little.
  bool smooth = true;
};

inline constexpr double kRewardRelativeStep = 1e-2;  // as the fit's derivatives (fit.hpp)
inline constexpr double kRoughSlopeShare = 0.25;

RewardPrediction predict_reward(const FitResult& fit, const Waveform& waveform,
                                double relative_step = kRewardRelativeStep);

}  // namespace heave::sysid
