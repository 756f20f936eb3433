// The fit's derivative-free polish (polish.hpp).
#include "heave/sysid/polish.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <nlopt.hpp>

namespace heave::sysid {
namespace {

constexpr double kLogTolerance = 1e-4;    // absolute, in log units: 0.01 % of each parameter
constexpr double kDivergedFactor = 10.0;  // a diverged model's cost: this many times the start's

struct Objective {
  const std::function<double(const std::vector<double>&)>* cost;
  double penalty;         // what a non-finite cost becomes
  std::vector<double> x;  // scratch: the parameters at a log point
  std::vector<double> best_x;
  double best = std::numeric_limits<double>::infinity();
  int evaluations = 0;
};

double evaluate(unsigned n, const double* y, double* /*grad: the methods here ask none*/, void* data) {
  auto* o = static_cast<Objective*>(data);
  for (unsigned j = 0; j < n; ++j) o->x[j] = std::exp(y[j]);
  const double c = (*o->cost)(o->x);
  ++o->evaluations;
  if (c < o->best) {
    o->best = c;
    o->best_x = o->x;
  }
  // A diverged model is a high but finite cost: an infinity would break BOBYQA's quadratic model.
  return std::isfinite(c) ? c : o->penalty;
}

std::string stop_reason(nlopt::result r) {
  switch (r) {
    case nlopt::XTOL_REACHED:
    case nlopt::FTOL_REACHED:
    case nlopt::SUCCESS:
      return "converged";
    case nlopt::MAXEVAL_REACHED:
      return "budget spent";
    default:
      return "stopped (NLopt result " + std::to_string(static_cast<int>(r)) + ")";
  }
}

}  // namespace

PolishResult polish(const std::function<double(const std::vector<double>&)>& cost, std::vector<double>& x,
                    const std::vector<double>& lo, const std::vector<double>& hi, int max_evaluations,
                    double initial_step) {
  const auto n = static_cast<unsigned>(x.size());
  if (lo.size() != n || hi.size() != n) throw std::invalid_argument("polish: x, lo and hi differ in size");
  std::vector<double> ylo(n), yhi(n), y(n), step(n);
  for (unsigned j = 0; j < n; ++j) {  // the box is checked before the cost is asked anything
    ylo[j] = std::log(lo[j]);
    yhi[j] = std::log(hi[j]);
    if (!(yhi[j] > ylo[j])) throw std::invalid_argument("polish: an empty box (lo >= hi) for a parameter");
    y[j] = std::clamp(std::log(x[j]), ylo[j], yhi[j]);
    step[j] = std::min(initial_step, 0.25 * (yhi[j] - ylo[j]));
  }
  PolishResult out;
  out.cost_before = cost(x);
  out.cost_after = out.cost_before;
  if (n == 0 || max_evaluations <= 0) return out;
  // BOBYQA (Powell) needs two or more variables; one is polished by COBYLA.
  nlopt::opt opt(n >= 2 ? nlopt::LN_BOBYQA : nlopt::LN_COBYLA, n);
  opt.set_lower_bounds(ylo);
  opt.set_upper_bounds(yhi);
  opt.set_maxeval(max_evaluations);
  opt.set_xtol_abs(kLogTolerance);
  opt.set_initial_step(step);
  const double penalty = std::isfinite(out.cost_before) ? kDivergedFactor * std::abs(out.cost_before) + 1.0
                                                        : std::numeric_limits<double>::max() / 16.0;
  Objective o{&cost, penalty, x, x, out.cost_before, 0};
  opt.set_min_objective(evaluate, &o);
  double best = 0.0;
  try {
    out.stop = stop_reason(opt.optimize(y, best));
  } catch (const nlopt::roundoff_limited&) {
    out.stop = "roundoff-limited";  // the best point so far stands
  } catch (const std::runtime_error& e) {
    out.stop = std::string("failed: ") + e.what();  // reported; the best point so far still stands
  }
  x = o.best_x;  // never worse than the start
  out.cost_after = o.best;
  out.evaluations = o.evaluations;
  return out;
}

}  // namespace heave::sysid
