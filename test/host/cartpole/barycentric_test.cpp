// Barycentric grid interpolation (barycentric.hpp): exact at nodes, weights a partition of unity
// on d + 1 corners, linear functions reproduced exactly, periodic axes wrap.
#include "heave/cartpole/barycentric.hpp"

#include <numeric>
#include <stdexcept>

#include <gtest/gtest.h>

namespace heave::cartpole {
namespace {

TEST(Barycentric, ExactAtNodesAndLinearFunctionsReproduced) {
  const BarycentricGrid g({{0.0, 1.0, 3, false}, {-2.0, 2.0, 5, false}, {0.0, 10.0, 2, false}});
  ASSERT_EQ(g.size(), 3u * 5u * 2u);
  // values of the linear function f = 1 + 2 x − y + 0.5 z at the nodes
  Eigen::VectorXd v(static_cast<Eigen::Index>(g.size()));
  const auto f = [](double x, double y, double z) { return 1.0 + 2.0 * x - y + 0.5 * z; };
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 5; ++j)
      for (int i = 0; i < 3; ++i) v[i + 3 * j + 15 * k] = f(0.5 * i, -2.0 + j, 10.0 * k);
  const double node[3] = {0.5, 1.0, 10.0};
  EXPECT_NEAR(g.value(v, node), f(0.5, 1.0, 10.0), 1e-12);
  for (double x : {0.0, 0.13, 0.77, 1.0})
    for (double y : {-2.0, -0.3, 1.9})
      for (double z : {0.0, 3.3, 9.9}) {
        const double p[3] = {x, y, z};
        EXPECT_NEAR(g.value(v, p), f(x, y, z), 1e-12) << x << " " << y << " " << z;
        std::vector<std::size_t> nodes;
        std::vector<double> w;
        g.weights(p, nodes, w);
        ASSERT_EQ(nodes.size(), 4u) << "d + 1 corners";
        EXPECT_NEAR(std::accumulate(w.begin(), w.end(), 0.0), 1.0, 1e-12);
        for (double wi : w) EXPECT_GE(wi, -1e-15);
      }
  const double outside[3] = {5.0, -9.0, 0.0};  // clamped to the edge
  EXPECT_NEAR(g.value(v, outside), f(1.0, -2.0, 0.0), 1e-12);
}

TEST(Barycentric, PeriodicAxisWraps) {
  const BarycentricGrid g({{0.0, 4.0, 4, true}});
  Eigen::VectorXd v(4);
  v << 0.0, 1.0, 2.0, 3.0;
  const double mid[1] = {3.5}, wrapped[1] = {7.5}, below[1] = {-0.5};
  EXPECT_NEAR(g.value(v, mid), 1.5, 1e-12) << "between node 3 and node 0 (= 4)";
  EXPECT_NEAR(g.value(v, wrapped), 1.5, 1e-12);
  EXPECT_NEAR(g.value(v, below), 1.5, 1e-12);
}

TEST(Barycentric, BadAxesAreRefused) {
  EXPECT_THROW(BarycentricGrid({}), std::invalid_argument);
  EXPECT_THROW(BarycentricGrid({{0.0, 1.0, 1, false}}), std::invalid_argument);
  EXPECT_THROW(BarycentricGrid({{1.0, 1.0, 3, false}}), std::invalid_argument);
}

}  // namespace
}  // namespace heave::cartpole
