// The task the peer-optimiser tests share: a noise-free quadratic in five parameters with the
// budget a 5-parameter run gets, and a unit box.
#pragma once

#include <Eigen/Core>

#include "heave/learning/peers/optimizer.hpp"

namespace heave::learning::peers::testing {

// r(x) = 1 − ‖x − c‖² / ‖x0 − c‖², x0 = 0: 0 at the start, 1 at the optimum.
inline const Eigen::VectorXd kCentre = (Eigen::VectorXd(5) << 0.3, -0.2, 0.25, -0.3, 0.2).finished();
inline double reward(const Eigen::VectorXd& x) { return 1.0 - (x - kCentre).squaredNorm() / kCentre.squaredNorm(); }

inline Box unit_box() { return {Eigen::VectorXd::Constant(5, -1.0), Eigen::VectorXd::Constant(5, 1.0)}; }

inline double climb(AskTellOptimizer& opt, int flaps) {
  for (int i = 0; i < flaps; ++i) {
    const Eigen::VectorXd x = opt.ask();
    opt.tell(x, reward(x));
  }
  return reward(opt.mean());
}

}  // namespace heave::learning::peers::testing
