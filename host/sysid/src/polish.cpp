// The fit's derivative-free polish (polish.hpp).
#include "heave/sysid/polish.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <nlopt.hpp>

namespace heave::sysid {
namespace {

constexpr double kRelativeTolerance = 1e-4;  // in log units: 0.01 % of each parameter

struct Objective {
  const std::function<double(const std::vector<double>&)>* cost;
  std::vector<double> x;  // scratch: the parameters at a log point
  std::vector<double> best_x;
  double best = std::numeric_limits<double>::infinity();
  int evaluations = 0;
};

double evaluate(unsigned n, const double* y, double* /*grad: BOBYQA asks none*/, void* data) {
  auto* o = static_cast<Objective*>(data);
  for (unsigned j = 0; j < n; ++j) o->x[j] = std::exp(y[j]);
  const double c = (*o->cost)(o->x);
  ++o->evaluations;
  if (c < o->best) {
    o->best = c;
    o->best_x = o->x;
  }
  // A diverged model is a very high cost, not a NaN that would stop BOBYQA.
  return std::isfinite(c) ? c : std::numeric_limits<double>::max();
}

}  // namespace

PolishResult polish(const std::function<double(const std::vector<double>&)>& cost, std::vector<double>& x,
                    const std::vector<double>& lo, const std::vector<double>& hi, int max_evaluations,
                    double initial_step) {
  const auto n = static_cast<unsigned>(x.size());
  PolishResult out;
  out.cost_before = cost(x);
  out.cost_after = out.cost_before;
  if (n == 0 || max_evaluations <= 0) return out;
  std::vector<double> ylo(n), yhi(n), y(n);
  for (unsigned j = 0; j < n; ++j) {
    ylo[j] = std::log(lo[j]);
    yhi[j] = std::log(hi[j]);
    y[j] = std::clamp(std::log(x[j]), ylo[j], yhi[j]);
  }
  nlopt::opt opt(nlopt::LN_BOBYQA, n);
  opt.set_lower_bounds(ylo);
  opt.set_upper_bounds(yhi);
  opt.set_maxeval(max_evaluations);
  opt.set_xtol_rel(kRelativeTolerance);
  std::vector<double> step(n);
  for (unsigned j = 0; j < n; ++j) step[j] = std::min(initial_step, 0.5 * (yhi[j] - ylo[j]));
  opt.set_initial_step(step);
  Objective o{&cost, x, x, out.cost_before, 0};
  opt.set_min_objective(evaluate, &o);
  double best = 0.0;
  try {
    opt.optimize(y, best);
  } catch (const std::runtime_error&) {  // NLopt's roundoff-limited stop: the best point so far stands
  }
  x = o.best_x;  // never worse than the start
  out.cost_after = o.best;
  out.evaluations = o.evaluations;
  return out;
}

}  // namespace heave::sysid
