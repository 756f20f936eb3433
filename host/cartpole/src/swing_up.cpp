// The swing-up episode and its cost (swing_up.hpp).
#include "heave/cartpole/swing_up.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace heave::cartpole {

namespace {
constexpr int kSubsteps = 2;  // RK4 steps per control period
}

SwingUp::SwingUp(const SwingUpOptions& options)
    : o_(options),
      plant_(options.plant),
      grid_({GridAxis{-std::numbers::pi, std::numbers::pi, options.angle_nodes, true},
             GridAxis{-options.max_rate_radps, options.max_rate_radps, options.rate_nodes, false}}) {
  if (!(o_.horizon_s > 0.0 && o_.dt_s > 0.0 && o_.dt_s <= o_.horizon_s))
    throw std::invalid_argument("swing-up: expected 0 < dt_s <= horizon_s");
  if (!(o_.max_force_N > 0.0)) throw std::invalid_argument("swing-up: max_force_N must be > 0");
}

double SwingUp::cost(const Eigen::VectorXd& forces) const {
  if (static_cast<std::size_t>(forces.size()) != grid_.size())
    throw std::invalid_argument("swing-up: " + std::to_string(forces.size()) + " forces, expected " +
                                std::to_string(grid_.size()) + " (one per grid node)");
  CartPoleState s;
  s.theta_rad = std::numbers::pi;  // hanging, at rest
  const int steps = static_cast<int>(std::lround(o_.horizon_s / o_.dt_s));
  double j = 0.0;
  for (int k = 0; k < steps; ++k) {
    const double point[2] = {wrap_angle(s.theta_rad), s.thetadot_radps};
    const double f = std::clamp(grid_.value(forces, point), -o_.max_force_N, o_.max_force_N);
    for (int i = 0; i < kSubsteps; ++i) s = plant_.step(s, f, o_.dt_s / kSubsteps);
    const double e = wrap_angle(s.theta_rad);
    j += o_.dt_s * (o_.angle_weight * e * e + o_.force_weight * f * f);
  }
  return j;
}

double SwingUp::hanging_cost() const noexcept {
  const int steps = static_cast<int>(std::lround(o_.horizon_s / o_.dt_s));
  return o_.angle_weight * std::numbers::pi * std::numbers::pi * o_.dt_s * steps;
}

}  // namespace heave::cartpole
