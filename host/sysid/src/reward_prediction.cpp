// The fitted model's reward and its standard error (reward_prediction.hpp, docs/sysid.md §3).
#include "heave/sysid/reward_prediction.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Core>

#include "heave/sim/prescribed_run.hpp"

namespace heave::sysid {
namespace {

// The reward's central difference in one parameter, over ±h.
double slope(const sim::PlantConfig& at, Param param, double h, const Waveform& waveform) {
  sim::PlantConfig up = at, down = at;
  set(up, param, get(at, param) + h);
  set(down, param, get(at, param) - h);
  return (sim::steady_reward(up, waveform) - sim::steady_reward(down, waveform)) / (2.0 * h);
}

}  // namespace

RewardPrediction predict_reward(const FitResult& fit, const Waveform& waveform, double relative_step) {
  RewardPrediction p;
  p.reward = sim::steady_reward(fit.fitted, waveform);
  const auto n = static_cast<Eigen::Index>(fit.estimates.size());
  Eigen::VectorXd gradient = Eigen::VectorXd::Zero(n), wide = gradient;  // d reward / d parameter [1/unit]
  p.elasticity.assign(fit.estimates.size(), 0.0);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Estimate& e = fit.estimates[static_cast<std::size_t>(i)];
    if (!e.identifiable) continue;
    const double h = relative_step * std::abs(e.value);
    gradient(i) = slope(fit.fitted, e.param, h, waveform);
    wide(i) = slope(fit.fitted, e.param, 2.0 * h, waveform);
    if (p.reward != 0.0) p.elasticity[static_cast<std::size_t>(i)] = gradient(i) * e.value / p.reward;
  }
  if (fit.covariance.rows() != n || fit.covariance.cols() != n) {
    p.se = std::nan("");
    return p;
  }
  const auto se = [&fit](const Eigen::VectorXd& g) { return std::sqrt(std::max(g.dot(fit.covariance * g), 0.0)); };
  p.se = se(gradient);
  const double se_wide = se(wide);
  p.smooth = std::abs(p.se - se_wide) <= kRoughSlopeShare * std::max(p.se, se_wide);
  return p;
}

}  // namespace heave::sysid
