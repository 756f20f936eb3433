#include "heave/rig/control_law.hpp"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

namespace heave::rig {
namespace {

ControlConfig pure_p() {
  ControlConfig c;
  c.kp_Nm_per_m = 100.0;
  c.kd_Nms_per_m = 0.0;
  c.ff_Nm_per_mps = 0.0;
  c.ff_Nm_per_mps2 = 0.0;
  c.torque_limit_Nm = 1.0;
  c.torque_rate_limit_Nm_per_s = 1e6;
  return c;
}

TEST(ControlLaw, ProportionalTorque) {
  ControlLaw law(pure_p());
  const ControlOutput u = law.update(0.01, 0, 0, 0.004, 0);
  EXPECT_NEAR(u.torque_Nm, 100.0 * 0.006, 1e-12);
  EXPECT_FALSE(u.saturated);
  EXPECT_FALSE(u.non_finite);
}

TEST(ControlLaw, DerivativeOnFilteredVelocityAndFeedForward) {
  ControlConfig c = pure_p();
  c.kd_Nms_per_m = 2.0;
  c.kd_filter_hz = 1e9;  // no filtering: alpha -> 1
  c.ff_Nm_per_mps = 0.5;
  c.ff_Nm_per_mps2 = 0.1;
  ControlLaw law(c);
  const ControlOutput u = law.update(0.0, 0.2, 3.0, 0.0, 0.05);
  EXPECT_NEAR(u.torque_Nm, 2.0 * (0.2 - 0.05) + 0.5 * 0.2 + 0.1 * 3.0, 1e-6);  // alpha = 1 - 1.6e-7
  // With a 10 Hz filter, a velocity step reaches the filtered value only gradually.
  c.kd_filter_hz = 10.0;
  ControlLaw slow(c);
  const double first = slow.update(0, 0, 0, 0, 1.0).torque_Nm;
  EXPECT_LT(std::abs(first), 2.0 * 0.1) << "one tick moves the filter by alpha ~ 0.06";
  for (int i = 0; i < 1000; ++i) slow.update(0, 0, 0, 0, 1.0);
  EXPECT_NEAR(slow.filtered_velocity_mps(), 1.0, 1e-6);
}

TEST(ControlLaw, SaturatesAndFlags) {
  ControlLaw law(pure_p());
  const ControlOutput u = law.update(1.0, 0, 0, 0.0, 0);
  EXPECT_DOUBLE_EQ(u.torque_Nm, 1.0);
  EXPECT_TRUE(u.saturated);
  EXPECT_DOUBLE_EQ(law.update(-1.0, 0, 0, 0.0, 0).torque_Nm, -1.0);
}

TEST(ControlLaw, RateLimitsTheCommand) {
  ControlConfig c = pure_p();
  c.torque_rate_limit_Nm_per_s = 100.0;  // 0.1 N m per 1 ms tick
  ControlLaw law(c);
  EXPECT_NEAR(law.update(1.0, 0, 0, 0, 0).torque_Nm, 0.1, 1e-12);
  EXPECT_NEAR(law.update(1.0, 0, 0, 0, 0).torque_Nm, 0.2, 1e-12);
  EXPECT_NEAR(law.update(-1.0, 0, 0, 0, 0).torque_Nm, 0.1, 1e-12);
}

TEST(ControlLaw, NonFiniteGivesZeroAndFlags) {
  ControlLaw law(pure_p());
  law.update(0.005, 0, 0, 0, 0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (auto u : {law.update(nan, 0, 0, 0, 0), law.update(0, 0, 0, nan, 0), law.update(0, 0, 0, 0, inf),
                 law.update(0, inf, 0, 0, 0), law.open_loop(nan)}) {
    EXPECT_TRUE(u.non_finite);
    EXPECT_EQ(u.torque_Nm, 0.0);
  }
  const ControlOutput ok = law.update(0.001, 0, 0, 0, 0);
  EXPECT_FALSE(ok.non_finite) << "recovers once inputs are finite";
  EXPECT_TRUE(std::isfinite(ok.torque_Nm));
}

}  // namespace
}  // namespace heave::rig
