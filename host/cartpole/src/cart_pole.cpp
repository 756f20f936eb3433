// The cart-pole's dynamics (cart_pole.hpp).
#include "heave/cartpole/cart_pole.hpp"

#include <cmath>
#include <numbers>

namespace heave::cartpole {

std::array<double, 2> CartPole::accelerations(const CartPoleState& s, double force_N) const noexcept {
  const double m = p_.pole_mass_kg, l = p_.pole_length_m, c = std::cos(s.theta_rad), sn = std::sin(s.theta_rad);
  // The 2x2 mass matrix of the header's equations, solved by Cramer's rule (det > 0 always).
  const double a11 = p_.cart_mass_kg + m, a12 = m * l * c, a22 = m * l * l;
  const double b1 = force_N - p_.cart_friction_Nspm * s.xdot_mps + m * l * sn * s.thetadot_radps * s.thetadot_radps;
  const double b2 = m * p_.gravity_mps2 * l * sn - p_.pole_friction_Nmsprad * s.thetadot_radps;
  const double det = a11 * a22 - a12 * a12;
  return {(b1 * a22 - a12 * b2) / det, (a11 * b2 - a12 * b1) / det};
}

CartPoleState CartPole::step(const CartPoleState& s, double force_N, double dt_s) const noexcept {
  using D = std::array<double, 4>;
  const auto deriv = [&](const D& y) {
    const auto a = accelerations({y[0], y[1], y[2], y[3]}, force_N);
    return D{y[1], a[0], y[3], a[1]};
  };
  const auto add = [](const D& y, const D& k, double h) {
    return D{y[0] + h * k[0], y[1] + h * k[1], y[2] + h * k[2], y[3] + h * k[3]};
  };
  const D y{s.x_m, s.xdot_mps, s.theta_rad, s.thetadot_radps};
  const D k1 = deriv(y), k2 = deriv(add(y, k1, dt_s / 2)), k3 = deriv(add(y, k2, dt_s / 2)),
          k4 = deriv(add(y, k3, dt_s));
  D out{};
  for (std::size_t i = 0; i < 4; ++i) out[i] = y[i] + dt_s / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
  return {out[0], out[1], out[2], out[3]};
}

double CartPole::energy_J(const CartPoleState& s) const noexcept {
  const double m = p_.pole_mass_kg, l = p_.pole_length_m, c = std::cos(s.theta_rad);
  return 0.5 * (p_.cart_mass_kg + m) * s.xdot_mps * s.xdot_mps + m * l * c * s.xdot_mps * s.thetadot_radps +
         0.5 * m * l * l * s.thetadot_radps * s.thetadot_radps + m * p_.gravity_mps2 * l * c;
}

double wrap_angle(double theta_rad) noexcept {
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  double t = std::fmod(theta_rad + std::numbers::pi, kTwoPi);
  if (t < 0.0) t += kTwoPi;
  return t - std::numbers::pi;
}

}  // namespace heave::cartpole
