// SPSA (heave/learning/peers/spsa.hpp) climbs the quadratic and follows Spall's published step.
#include "heave/learning/peers/spsa.hpp"

#include <cmath>
#include <memory>
#include <string>

#include <gtest/gtest.h>

#include "peer_task.hpp"

namespace heave::learning::peers {
namespace {

using testing::climb;
using testing::kCentre;
using testing::reward;
using testing::unit_box;

TEST(Spsa, ClimbsAQuadraticAndFollowsSpallsGains) {
  SpsaConfig c;
  c.a = 0.5, c.c = 0.05, c.A = 10;
  Spsa opt(Eigen::VectorXd::Zero(5), unit_box(), c);
  EXPECT_NEAR(opt.step_gain(), 0.5 / std::pow(11.0, 0.602), 1e-12);
  EXPECT_NEAR(opt.perturbation_gain(), 0.05, 1e-12);
  EXPECT_GT(climb(opt, 400), 0.95);
  EXPECT_EQ(opt.iterations(), 200u);  // two flaps per iteration
  EXPECT_NEAR(opt.perturbation_gain(), 0.05 / std::pow(201.0, 0.101), 1e-12);
}

TEST(Spsa, OneIterationIsTheSimultaneousPerturbationStep) {
  SpsaConfig c;
  c.a = 0.3, c.c = 0.1, c.A = 0;
  Spsa opt(Eigen::VectorXd::Zero(5), {}, c);
  const Eigen::VectorXd xp = opt.ask();
  opt.tell(xp, reward(xp));
  const Eigen::VectorXd xm = opt.ask();
  opt.tell(xm, reward(xm));
  const Eigen::VectorXd delta = (xp - xm) / (2.0 * 0.1);  // ±1 per parameter
  EXPECT_TRUE(delta.cwiseAbs().isApprox(Eigen::VectorXd::Ones(5)));
  const Eigen::VectorXd expected = 0.3 * (reward(xp) - reward(xm)) / (2.0 * 0.1) * delta;
  EXPECT_TRUE(opt.mean().isApprox(expected, 1e-12));
}

}  // namespace
}  // namespace heave::learning::peers
