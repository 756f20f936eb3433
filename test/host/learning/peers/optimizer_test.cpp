// The ask/tell contract every peer shares (heave/learning/peers/optimizer.hpp): misuse is refused
// with a reason, and asks stay inside the box.
#include <cmath>
#include <memory>
#include <string>

#include <gtest/gtest.h>

#include "heave/learning/peers/ars.hpp"
#include "heave/learning/peers/pgpe.hpp"
#include "heave/learning/peers/spsa.hpp"

#include "peer_task.hpp"

namespace heave::learning::peers {
namespace {

using testing::climb;
using testing::kCentre;
using testing::reward;
using testing::unit_box;

TEST(AskTell, MisuseIsRefusedWithAReason) {
  Spsa opt(Eigen::VectorXd::Zero(5), {}, SpsaConfig{});
  const Eigen::VectorXd x = opt.ask();
  EXPECT_THROW(opt.ask(), std::logic_error);
  EXPECT_THROW(opt.tell(x, std::nan("")), std::invalid_argument);
  EXPECT_THROW(opt.tell(x + Eigen::VectorXd::Ones(5), 1.0), std::invalid_argument);
  opt.tell(x, 1.0);
  EXPECT_THROW(opt.tell(x, 1.0), std::logic_error);
  Box bad{Eigen::VectorXd::Ones(5), Eigen::VectorXd::Zero(5)};
  EXPECT_THROW(Ars(Eigen::VectorXd::Zero(5), bad, ArsConfig{}), std::invalid_argument);
  ArsConfig top;
  top.top = 9;
  EXPECT_THROW(Ars(Eigen::VectorXd::Zero(5), {}, top), std::invalid_argument);
}

TEST(AskTell, AsksStayInsideTheBox) {
  Box tight{Eigen::VectorXd::Constant(5, -0.01), Eigen::VectorXd::Constant(5, 0.01)};
  PgpeConfig c;
  c.sigma0 = 0.3;
  Pgpe opt(Eigen::VectorXd::Zero(5), tight, c);
  for (int i = 0; i < 50; ++i) {
    const Eigen::VectorXd x = opt.ask();
    EXPECT_LE(x.cwiseAbs().maxCoeff(), 0.01 + 1e-15);
    opt.tell(x, reward(x));
  }
  EXPECT_LE(opt.mean().cwiseAbs().maxCoeff(), 0.01 + 1e-15);
}

}  // namespace
}  // namespace heave::learning::peers
