// MomentumEstimate (gradient_estimate.hpp, thesis §4.3.1.2): the first informative update seeds m,
// then m <- beta m + (1 - beta) u exactly; updates without information are ignored; the text state
// is exact (counter included); bad decays, sizes and texts are refused; clones are independent.
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "heave/learning/gradient_estimate.hpp"

namespace heave::learning {
namespace {

const Eigen::VectorXd kZ = Eigen::VectorXd::Zero(3);  // z and r are not used by the momentum

Eigen::VectorXd v3(double a, double b, double c) {
  Eigen::VectorXd v(3);
  v << a, b, c;
  return v;
}

bool same_bits(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  if (a.size() != b.size()) return false;
  for (Eigen::Index i = 0; i < a.size(); ++i)
    if (std::bit_cast<std::uint64_t>(a[i]) != std::bit_cast<std::uint64_t>(b[i])) return false;
  return true;
}

std::string refusal(MomentumEstimate& m, const std::string& text) {
  try {
    m.restore_state(text);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(MomentumEstimateTest, TheRecursionIsExactAfterTheSeedingUpdate) {
  const double beta = 0.9;  // not a dyadic fraction: every product rounds, and must round the same
  MomentumEstimate m(3, beta);
  const Eigen::VectorXd u[] = {v3(0.3, -1.7, 2.2), v3(-0.1, 0.4, 1e-3), v3(5.0, 0.0, -2.5), v3(0.7, 0.7, 0.7)};
  m.observe(kZ, 0.0, u[0]);
  EXPECT_TRUE(same_bits(m.gradient(), u[0])) << "the first update seeds m (no bias towards 0)";
  double e[3] = {u[0][0], u[0][1], u[0][2]};
  for (int k = 1; k < 4; ++k) {
    m.observe(kZ, 0.0, u[k]);
    for (int i = 0; i < 3; ++i) {
      e[i] = beta * e[i] + (1.0 - beta) * u[k][i];
      EXPECT_EQ(std::bit_cast<std::uint64_t>(m.gradient()[i]), std::bit_cast<std::uint64_t>(e[i])) << k << "," << i;
    }
  }
  // And with a dyadic beta the value is known without the formula.
  MomentumEstimate d(3, 0.75);
  d.observe(kZ, 0.0, v3(4.0, -8.0, 0.0));
  d.observe(kZ, 0.0, v3(0.0, 8.0, 16.0));
  EXPECT_EQ(d.gradient(), v3(3.0, -4.0, 4.0));
}

TEST(MomentumEstimateTest, NotReadyUntilAnUpdateCarriesInformation) {
  MomentumEstimate m(3, 0.5);
  EXPECT_FALSE(m.ready());
  EXPECT_EQ(m.gradient(), Eigen::VectorXd::Zero(3));
  m.observe(kZ, 1.0, Eigen::VectorXd::Zero(3));
  m.observe(kZ, 1.0, v3(1.0, std::numeric_limits<double>::quiet_NaN(), 0.0));
  m.observe(kZ, 1.0, v3(std::numeric_limits<double>::infinity(), 0.0, 0.0));
  EXPECT_FALSE(m.ready()) << "zero and non-finite updates say nothing about the gradient";
  m.observe(kZ, 1.0, v3(0.0, 0.0, 2.0));
  EXPECT_TRUE(m.ready());
  EXPECT_EQ(m.gradient(), v3(0.0, 0.0, 2.0)) << "seeded by the first informative update, not averaged with 0";
  m.observe(kZ, 1.0, Eigen::VectorXd::Zero(3));
  EXPECT_EQ(m.gradient(), v3(0.0, 0.0, 2.0)) << "a trial that moved nothing does not decay m";
}

TEST(MomentumEstimateTest, DecayOutsideZeroToOneAndBadSizesAreRefused) {
  for (double bad : {-0.01, 1.0, 1.5, std::numeric_limits<double>::quiet_NaN()}) {
    try {
      MomentumEstimate m(3, bad);
      ADD_FAILURE() << "decay " << bad << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("decay"), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(MomentumEstimate(0, 0.5), std::invalid_argument);
  MomentumEstimate zero(3, 0.0);  // beta = 0 is allowed: m is the last update
  zero.observe(kZ, 0.0, v3(1.0, 2.0, 3.0));
  zero.observe(kZ, 0.0, v3(-1.0, 0.5, 0.25));
  EXPECT_EQ(zero.gradient(), v3(-1.0, 0.5, 0.25));
  try {
    zero.observe(kZ, 0.0, Eigen::VectorXd::Ones(2));
    ADD_FAILURE() << "a 2-component update accepted by a 3-component estimate";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("expected 3"), std::string::npos) << e.what();
  }
}

TEST(MomentumEstimateTest, SaveRestoreIsExactAndKeepsTheCounter) {
  MomentumEstimate m(3, 0.9);
  m.observe(kZ, 0.0, v3(0.1, 0.2, 0.3));
  m.observe(kZ, 0.0, v3(-0.7, 1.0 / 3.0, 2.0 / 7.0));
  MomentumEstimate back(3, 0.9);
  back.restore_state(m.save_state());
  EXPECT_TRUE(back.ready());
  EXPECT_TRUE(same_bits(back.gradient(), m.gradient()));
  EXPECT_EQ(back.save_state(), m.save_state());
  // Had the counter been lost, the next update would seed instead of average.
  const Eigen::VectorXd u = v3(3.0, -3.0, 1e-9);
  m.observe(kZ, 0.0, u);
  back.observe(kZ, 0.0, u);
  EXPECT_TRUE(same_bits(back.gradient(), m.gradient()));
  EXPECT_FALSE(same_bits(back.gradient(), u));
  // A fresh estimate's state makes a used one not ready again.
  back.restore_state(MomentumEstimate(3, 0.9).save_state());
  EXPECT_FALSE(back.ready());
  EXPECT_EQ(back.gradient(), Eigen::VectorXd::Zero(3));
}

TEST(MomentumEstimateTest, AStateOfAnotherSizeOrCutShortIsRefused) {
  MomentumEstimate two(2, 0.5), m(3, 0.5);
  two.observe(Eigen::VectorXd::Zero(2), 0.0, Eigen::Vector2d(1.0, 2.0));
  EXPECT_NE(refusal(m, two.save_state()).find("expected 3 components"), std::string::npos);
  m.observe(kZ, 0.0, v3(1.0, 2.0, 3.0));
  const std::string s = m.save_state();
  EXPECT_NE(refusal(m, s.substr(0, s.rfind(' '))).find("component 2"), std::string::npos) << "last value cut off";
  EXPECT_NE(refusal(m, "1 3 0x1p+0 zz 0x1p+0").find("'zz' is not a number"), std::string::npos);
  EXPECT_NE(refusal(m, "").find("expected 3 components"), std::string::npos);
}

TEST(MomentumEstimateTest, ACloneIsIndependentOfItsOriginal) {
  MomentumEstimate m(3, 0.5);
  m.observe(kZ, 0.0, v3(2.0, 0.0, -2.0));
  const std::unique_ptr<GradientEstimate> c = m.clone();
  ASSERT_NE(dynamic_cast<MomentumEstimate*>(c.get()), nullptr);
  EXPECT_EQ(c->save_state(), m.save_state());
  m.observe(kZ, 0.0, v3(0.0, 4.0, 0.0));
  EXPECT_EQ(c->gradient(), v3(2.0, 0.0, -2.0)) << "the clone moved with its original";
  c->observe(kZ, 0.0, v3(-2.0, 0.0, 2.0));
  EXPECT_EQ(c->gradient(), v3(0.0, 0.0, 0.0));
  EXPECT_EQ(m.gradient(), v3(1.0, 2.0, -1.0)) << "the original moved with its clone";
}

}  // namespace
}  // namespace heave::learning
