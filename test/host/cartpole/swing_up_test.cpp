// The swing-up cost (swing_up.hpp): doing nothing costs the hanging cost; a force changes it; the
// input is checked.
#include "heave/cartpole/swing_up.hpp"

#include <stdexcept>

#include <gtest/gtest.h>

namespace heave::cartpole {
namespace {

TEST(SwingUp, NoForceCostsTheHangingCost) {
  const SwingUp task;
  EXPECT_EQ(task.parameters(), 9u * 7u);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(task.parameters()));
  EXPECT_NEAR(task.cost(zero), task.hanging_cost(), 1e-9 * task.hanging_cost()) << "it hangs still all along";
  // A constant push accelerates the cart; the pole swings back, so it is nearer upright on average
  // and the cost falls below hanging's even with its actuation.
  const Eigen::VectorXd push = Eigen::VectorXd::Constant(static_cast<Eigen::Index>(task.parameters()), 10.0);
  EXPECT_LT(task.cost(push), task.hanging_cost());
  EXPECT_THROW(task.cost(Eigen::VectorXd::Zero(3)), std::invalid_argument);
  SwingUpOptions bad;
  bad.dt_s = 0.0;
  EXPECT_THROW(SwingUp{bad}, std::invalid_argument);
}

}  // namespace
}  // namespace heave::cartpole
