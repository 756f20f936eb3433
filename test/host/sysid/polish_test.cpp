// polish (polish.hpp): BOBYQA over the parameters' logarithms finds a minimum inside its box,
// stops on the box's edge when the minimum lies beyond it, spends no more than it is given, and
// never returns a point worse than the start (a diverged model's NaN cost included); one
// parameter, a start outside the box and an empty box.
#include "heave/sysid/polish.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

namespace heave::sysid {
namespace {

// A valley in log space with its floor at `target`, the parameters coupled (as a fit's are).
double valley(const std::vector<double>& x, const std::vector<double>& target) {
  const double a = std::log(x[0] / target[0]), b = std::log(x[1] / target[1]), c = std::log(x[2] / target[2]);
  return (a + b) * (a + b) + 10.0 * (a - b) * (a - b) + c * c + 1.0;
}

TEST(Polish, FindsTheMinimumInsideItsBox) {
  const std::vector<double> target = {1.3, 0.7, 2.1};
  std::vector<double> x = {1.0, 1.0, 1.0};
  const auto cost = [&](const std::vector<double>& v) { return valley(v, target); };
  const PolishResult r = polish(cost, x, {0.125, 0.125, 0.125}, {8.0, 8.0, 8.0}, 400, 0.1);
  for (std::size_t j = 0; j < x.size(); ++j) EXPECT_NEAR(x[j], target[j], 1e-3 * target[j]) << j;
  EXPECT_NEAR(r.cost_after, 1.0, 1e-6);
  EXPECT_GT(r.cost_before, r.cost_after);
  EXPECT_LE(r.evaluations, 400);
  EXPECT_GT(r.evaluations, 0);
}

TEST(Polish, StopsOnTheBoxWhenTheMinimumLiesBeyond) {
  const std::vector<double> target = {5.0, 1.0, 1.0};
  std::vector<double> x = {1.0, 1.0, 1.0};
  const auto cost = [&](const std::vector<double>& v) { return valley(v, target); };
  polish(cost, x, {0.5, 0.5, 0.5}, {2.0, 2.0, 2.0}, 400, 0.1);
  EXPECT_NEAR(x[0], 2.0, 1e-6);
  for (double v : x) {
    EXPECT_GE(v, 0.5);
    EXPECT_LE(v, 2.0);
  }
}

TEST(Polish, SpendsAtMostItsBudgetAndNeverReturnsAWorsePoint) {
  const std::vector<double> target = {1.3, 0.7, 2.1};
  std::vector<double> x = {1.0, 1.0, 1.0};
  int calls = 0;
  // NaN (a diverged model) wherever the first parameter exceeds 1.1: the minimum is cut off.
  const auto cost = [&](const std::vector<double>& v) {
    ++calls;
    return v[0] > 1.1 ? std::numeric_limits<double>::quiet_NaN() : valley(v, target);
  };
  const PolishResult r = polish(cost, x, {0.125, 0.125, 0.125}, {8.0, 8.0, 8.0}, 30, 0.1);
  EXPECT_LE(r.evaluations, 30);
  EXPECT_EQ(calls, r.evaluations + 1) << "one more: the start's cost";
  EXPECT_LT(r.cost_after, r.cost_before) << "downhill, past the NaN region's edge";
  EXPECT_LE(x[0], 1.1);
  EXPECT_TRUE(std::isfinite(r.cost_after));
  std::vector<double> y = {1.0, 1.0, 1.0};
  const PolishResult none = polish(cost, y, {0.5, 0.5, 0.5}, {2.0, 2.0, 2.0}, 0, 0.1);
  EXPECT_EQ(none.evaluations, 0);
  EXPECT_EQ(y, (std::vector<double>{1.0, 1.0, 1.0}));
}

TEST(Polish, MovesOneParameterAndAStartOutsideTheBox) {
  std::vector<double> x = {1.0};  // BOBYQA needs two: one goes to COBYLA
  const auto one = [](const std::vector<double>& v) { return std::pow(std::log(v[0] / 1.7), 2); };
  const PolishResult r = polish(one, x, {0.125}, {8.0}, 200, 0.1);
  EXPECT_NEAR(x[0], 1.7, 1e-3);
  EXPECT_EQ(r.stop, "converged");
  const std::vector<double> target = {1.3, 0.7, 2.1};
  std::vector<double> y = {20.0, 1.0, 1.0};  // its first parameter beyond the box: it starts on the edge
  const auto cost = [&](const std::vector<double>& v) { return valley(v, target); };
  polish(cost, y, {0.125, 0.125, 0.125}, {8.0, 8.0, 8.0}, 400, 0.1);
  for (std::size_t j = 0; j < y.size(); ++j) EXPECT_NEAR(y[j], target[j], 1e-3 * target[j]) << j;
  std::vector<double> z = {1.0, 1.0, 1.0};
  int asked = 0;
  const auto counted = [&](const std::vector<double>& v) {
    ++asked;
    return valley(v, target);
  };
  EXPECT_THROW(polish(counted, z, {1.0, 0.5, 0.5}, {1.0, 2.0, 2.0}, 10, 0.1), std::invalid_argument) << "an empty box";
  EXPECT_THROW(polish(counted, z, {0.5, 0.5}, {2.0, 2.0}, 10, 0.1), std::invalid_argument) << "a box of two";
  EXPECT_EQ(asked, 0) << "refused before the cost is asked anything";
}

}  // namespace
}  // namespace heave::sysid
