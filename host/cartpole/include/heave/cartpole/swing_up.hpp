// The swing-up task of thesis Fig. 4-2: from hanging at rest, a feedback policy f = π(θ, θ̇)
// (barycentric interpolation of force values on a grid over the pole's angle and rate; the cart's
// position and speed are not fed back, as the cost does not weigh them) runs for a fixed horizon;
// the cost is a weighted sum of the actuation and the squared distance from upright:
//   J = Σ_k dt (q · wrap(θ_k)² + r · f_k²),  f clamped to ±max_force.
#pragma once

#include <Eigen/Core>

#include "heave/cartpole/barycentric.hpp"
#include "heave/cartpole/cart_pole.hpp"

namespace heave::cartpole {

struct SwingUpOptions {
  CartPoleParams plant{};
  double horizon_s = 4.0;
  double dt_s = 0.02;  // control period: f held over it (RK4, two substeps)
  double max_force_N = 10.0;
  double angle_weight = 1.0;    // q [1/rad²/s]
  double force_weight = 0.002;  // r [1/N²/s]
  int angle_nodes = 9;          // θ over [−π, π), periodic
  int rate_nodes = 7;           // θ̇ over [−max_rate, max_rate], clamped
  double max_rate_radps = 10.0;
};

class SwingUp {
 public:
  explicit SwingUp(const SwingUpOptions& options = {});
  std::size_t parameters() const noexcept { return grid_.size(); }
  // The cost of one episode of the policy with these node forces (size parameters()).
  double cost(const Eigen::VectorXd& forces) const;
  // The cost of doing nothing: hanging for the whole horizon (q π² T).
  double hanging_cost() const noexcept;
  const SwingUpOptions& options() const noexcept { return o_; }

 private:
  SwingUpOptions o_;
  CartPole plant_;
  BarycentricGrid grid_;
};

}  // namespace heave::cartpole
