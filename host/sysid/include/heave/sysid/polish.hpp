// A derivative-free polish of a fit (docs/sysid.md §3): NLopt's BOBYQA over the logarithms of the
// free parameters. With the gust filter on, Ceres' Levenberg-Marquardt on central-difference
// Jacobians stops on slopes of the cost that a scan along one parameter shows plainly (§6).
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace heave::sysid {

struct PolishResult {
  double cost_before = 0.0, cost_after = 0.0;
  int evaluations = 0;
  std::string stop = "not run";  // why it stopped: "converged", "budget spent", or NLopt's failure
};

// x (positive, each parameter over its scale) moves to the lowest cost found within [lo, hi]
// (positive, lo < hi; std::invalid_argument otherwise) in at most max_evaluations besides the
// start's; initial_step: BOBYQA's first trust radius in log units. A non-finite cost (a diverged
// model) counts as 10 x the start's.
PolishResult polish(const std::function<double(const std::vector<double>&)>& cost, std::vector<double>& x,
                    const std::vector<double>& lo, const std::vector<double>& hi, int max_evaluations,
                    double initial_step);

}  // namespace heave::sysid
