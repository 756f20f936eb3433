// PGPE (heave/learning/peers/pgpe.hpp) climbs the quadratic and adapts its sigma.
#include "heave/learning/peers/pgpe.hpp"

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

TEST(Pgpe, ClimbsAQuadraticAndAdaptsSigma) {
  PgpeConfig c;
  c.sigma0 = 0.05, c.mean_rate = 0.2, c.sigma_rate = 0.1;
  Pgpe opt(Eigen::VectorXd::Zero(5), unit_box(), c);
  EXPECT_GT(climb(opt, 1000), 0.95);
  EXPECT_FALSE(opt.sigma().isApprox(Eigen::VectorXd::Constant(5, 0.05))) << "sigma must adapt";
  EXPECT_TRUE((opt.sigma().array() >= c.sigma_min).all() && (opt.sigma().array() <= c.sigma_max).all());
}

}  // namespace
}  // namespace heave::learning::peers
