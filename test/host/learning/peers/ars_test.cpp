// ARS (heave/learning/peers/ars.hpp) climbs the quadratic with antithetic pairs.
#include "heave/learning/peers/ars.hpp"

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

TEST(Ars, ClimbsAQuadraticWithAntitheticPairs) {
  ArsConfig c;
  // A fixed step: ARS keeps jittering by about α√N around the optimum, so α is sized for 0.95.
  c.step = 0.01, c.noise = 0.05, c.directions = 4, c.top = 2;
  Ars opt(Eigen::VectorXd::Zero(5), unit_box(), c);
  const Eigen::VectorXd a = opt.ask();
  opt.tell(a, reward(a));
  const Eigen::VectorXd b = opt.ask();
  EXPECT_TRUE((a + b).isZero(1e-12)) << "the second flap of a pair is the mirror of the first";
  opt.tell(b, reward(b));
  EXPECT_GT(climb(opt, 798), 0.95);
  EXPECT_EQ(opt.iterations(), 100u);  // 8 flaps per iteration
}

}  // namespace
}  // namespace heave::learning::peers
