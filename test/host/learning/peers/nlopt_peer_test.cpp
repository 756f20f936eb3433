// NLopt's optimisers as peers (heave/learning/peers/nlopt_peer.hpp): each spends exactly its flap
// budget and climbs; BOBYQA without bounds is refused.
#include "heave/learning/peers/nlopt_peer.hpp"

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

class NloptPeers : public ::testing::TestWithParam<NloptPeer> {};

TEST_P(NloptPeers, SpendExactlyTheBudgetAndClimb) {
  NloptPeerConfig c;
  c.algorithm = GetParam();
  c.initial_step = 0.1;
  c.budget = 300;
  long flaps = 0, observed = 0;
  const NloptPeerResult r = run_nlopt_peer(
      Eigen::VectorXd::Zero(5), unit_box(), c,
      [&flaps](const Eigen::VectorXd& x) {
        ++flaps;
        return reward(x);
      },
      [&observed](long f, const Eigen::VectorXd&) { observed = f; });
  EXPECT_EQ(r.flaps, 300);
  EXPECT_EQ(flaps, 300) << "restarts must not exceed the budget";
  EXPECT_EQ(observed, 300);
  EXPECT_GT(reward(r.incumbent), 0.99);
  EXPECT_DOUBLE_EQ(r.incumbent_reward, reward(r.incumbent));
}

INSTANTIATE_TEST_SUITE_P(All, NloptPeers, ::testing::Values(NloptPeer::Bobyqa, NloptPeer::Sbplx, NloptPeer::Cobyla),
                         [](const auto& info) { return std::string(to_string(info.param)); });

TEST(NloptPeer, BobyqaWithoutBoundsIsRefused) {
  NloptPeerConfig c;
  EXPECT_THROW(run_nlopt_peer(Eigen::VectorXd::Zero(5), {}, c, reward, {}), std::invalid_argument);
}

}  // namespace
}  // namespace heave::learning::peers
