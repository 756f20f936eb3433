// The cart-pole model (cart_pole.hpp): the physics checks its equations must pass.
#include "heave/cartpole/cart_pole.hpp"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

namespace heave::cartpole {
namespace {

CartPoleParams frictionless() {
  CartPoleParams p;
  p.cart_friction_Nspm = 0.0;
  p.pole_friction_Nmsprad = 0.0;
  return p;
}

TEST(CartPole, EnergyIsConservedWithoutForceAndFriction) {
  const CartPole cp(frictionless());
  CartPoleState s{0.0, 0.3, 2.0, 1.5};  // a large swing with the cart moving
  const double e0 = cp.energy_J(s);
  double worst = 0.0;
  for (int k = 0; k < 20000; ++k) {  // 20 s at 1 ms
    s = cp.step(s, 0.0, 1e-3);
    worst = std::max(worst, std::abs(cp.energy_J(s) - e0));
  }
  EXPECT_LT(worst, 1e-7 * std::abs(e0) + 1e-9) << "RK4 at 1 ms over 20 s";
  // The horizontal momentum is conserved too: no force on the cart-pole system.
  const CartPoleParams p = frictionless();
  const auto momentum = [&](const CartPoleState& q) {
    return (p.cart_mass_kg + p.pole_mass_kg) * q.xdot_mps +
           p.pole_mass_kg * p.pole_length_m * std::cos(q.theta_rad) * q.thetadot_radps;
  };
  EXPECT_NEAR(momentum(s), momentum({0.0, 0.3, 2.0, 1.5}), 1e-8);
}

TEST(CartPole, FrictionAndForceDoWork) {
  const CartPole cp;  // with friction
  CartPoleState s{0.0, 0.5, 2.0, 1.0};
  const double e0 = cp.energy_J(s);
  for (int k = 0; k < 2000; ++k) s = cp.step(s, 0.0, 1e-3);
  EXPECT_LT(cp.energy_J(s), e0) << "friction only takes energy out";
  const CartPole free(frictionless());
  CartPoleState a;  // hanging at rest: a push forward moves the cart forward
  a.theta_rad = std::numbers::pi;
  for (int k = 0; k < 100; ++k) a = free.step(a, 1.0, 1e-3);
  EXPECT_GT(a.xdot_mps, 0.0);
}

TEST(CartPole, SmallSwingHasTheFreeCartPendulumPeriod) {
  const CartPoleParams p = frictionless();
  const CartPole cp(p);
  // About hanging with the cart free: ω² = g (M + m) / (M l).
  const double omega =
      std::sqrt(p.gravity_mps2 * (p.cart_mass_kg + p.pole_mass_kg) / (p.cart_mass_kg * p.pole_length_m));
  const double expected_s = 2.0 * std::numbers::pi / omega;
  CartPoleState s;
  s.theta_rad = std::numbers::pi + 0.01;
  const double dt = 1e-4;
  double t = 0.0, first = -1.0, last = -1.0;
  int crossings = 0;
  double prev = wrap_angle(s.theta_rad) - 0.0;
  for (int k = 0; k < 300000 && crossings < 11; ++k) {  // hanging: wrap(θ) near ±π, use θ − π
    s = cp.step(s, 0.0, dt);
    t += dt;
    const double phi = s.theta_rad - std::numbers::pi;
    if (prev > 0.0 && phi <= 0.0) {  // downward crossings, one per period
      const double tc = t - dt * phi / (phi - prev);
      if (first < 0.0) first = tc;
      last = tc;
      ++crossings;
    }
    prev = phi;
  }
  ASSERT_GE(crossings, 11);
  EXPECT_NEAR((last - first) / (crossings - 1), expected_s, 1e-4 * expected_s);
  // And not the fixed-pivot pendulum's 2π sqrt(l/g): the cart's recoil shortens it.
  EXPECT_LT(expected_s, 2.0 * std::numbers::pi * std::sqrt(p.pole_length_m / p.gravity_mps2) * 0.99);
}

TEST(CartPole, WrapAngleIsTheSignedDistanceFromUpright) {
  EXPECT_NEAR(wrap_angle(0.1), 0.1, 1e-15);
  EXPECT_NEAR(wrap_angle(2.0 * std::numbers::pi - 0.1), -0.1, 1e-12);
  EXPECT_NEAR(wrap_angle(-2.0 * std::numbers::pi + 0.1), 0.1, 1e-12);
  EXPECT_NEAR(std::abs(wrap_angle(std::numbers::pi)), std::numbers::pi, 1e-12);
}

}  // namespace
}  // namespace heave::cartpole
