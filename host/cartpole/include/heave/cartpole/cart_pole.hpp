// The cart-pole of thesis §4.3.1.2 (Fig. 4-2): a cart on a frictional track pushed by a horizontal
// force f, a pole (point mass m at length l on a massless rod) hinged on it with a frictional pivot.
// θ is the pole's angle from upright (π hangs down), x the cart's position. Equations of motion
// (Lagrange, point-mass pole):
//   (M + m) ẍ + m l cos θ θ̈ − m l sin θ θ̇² = f − b_x ẋ
//   m l cos θ ẍ + m l² θ̈ − m g l sin θ = −b_θ θ̇
// integrated with fixed-step RK4. Energy (no force, no friction, conserved):
//   E = ½ (M + m) ẋ² + m l cos θ ẋ θ̇ + ½ m l² θ̇² + m g l cos θ.
#pragma once

#include <array>

namespace heave::cartpole {

struct CartPoleParams {
  double cart_mass_kg = 1.0;
  double pole_mass_kg = 0.1;
  double pole_length_m = 0.5;
  double gravity_mps2 = 9.81;
  double cart_friction_Nspm = 0.1;      // b_x: viscous, on the track
  double pole_friction_Nmsprad = 0.01;  // b_θ: viscous, at the pivot
};

struct CartPoleState {
  double x_m = 0.0, xdot_mps = 0.0;
  double theta_rad = 0.0, thetadot_radps = 0.0;  // from upright
};

class CartPole {
 public:
  explicit CartPole(const CartPoleParams& params = {}) noexcept : p_(params) {}

  // (ẍ, θ̈) at a state under force f.
  std::array<double, 2> accelerations(const CartPoleState& s, double force_N) const noexcept;
  // One RK4 step of dt with f held.
  CartPoleState step(const CartPoleState& s, double force_N, double dt_s) const noexcept;
  double energy_J(const CartPoleState& s) const noexcept;
  const CartPoleParams& params() const noexcept { return p_; }

 private:
  CartPoleParams p_;
};

// θ wrapped into [−π, π): the signed distance from upright.
double wrap_angle(double theta_rad) noexcept;

}  // namespace heave::cartpole
