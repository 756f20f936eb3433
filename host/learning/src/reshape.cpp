#include "heave/learning/reshape.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlopt.hpp>

#include "heave/learning/snr.hpp"

namespace heave::learning {
namespace {

// The problem in normalised units: a_i = g_i² / max g², v_i = σ_i² / C. Eq. 4.16 is
// SNR = 1 / (D − 1), D = G (2 S₂ + S₁ V) / (3 S₁²) ≥ 1, so maximising the SNR is minimising D,
// which has no pole and is better conditioned for SQP.
struct Problem {
  std::vector<double> a_free;  // a_i of the optimised axes
  double a_total = 0.0;        // G over all axes
  double s1_fixed = 0.0;       // Σ a_i v_i over the axes held at the floor
  double s2_fixed = 0.0;       // Σ a_i v_i²
  double v_fixed = 0.0;        // Σ v_i
  double free_total = 0.0;     // Σ v_i over the optimised axes
  int evaluations = 0;
};

double objective(const std::vector<double>& v, std::vector<double>& grad, void* data) {
  auto& p = *static_cast<Problem*>(data);
  ++p.evaluations;
  double s1 = p.s1_fixed, s2 = p.s2_fixed, vt = p.v_fixed;
  for (std::size_t i = 0; i < v.size(); ++i) {
    s1 += p.a_free[i] * v[i];
    s2 += p.a_free[i] * v[i] * v[i];
    vt += v[i];
  }
  if (s1 <= 0.0) {  // all variance on axes with no gradient: no signal at all
    std::fill(grad.begin(), grad.end(), 0.0);
    return HUGE_VAL;
  }
  const double num = 2.0 * s2 + s1 * vt;
  const double scale = p.a_total / 3.0;
  if (!grad.empty()) {
    for (std::size_t k = 0; k < v.size(); ++k) {
      const double a = p.a_free[k];
      grad[k] = scale * ((4.0 * a * v[k] + a * vt + s1) / (s1 * s1) - 2.0 * a * num / (s1 * s1 * s1));
    }
  }
  return scale * num / (s1 * s1);
}

double sum_constraint(const std::vector<double>& v, std::vector<double>& grad, void* data) {
  const auto& p = *static_cast<const Problem*>(data);
  std::fill(grad.begin(), grad.end(), 1.0);
  return std::accumulate(v.begin(), v.end(), 0.0) - p.free_total;
}

// Back onto {Σ v = total, v ≥ floor} after SLSQP's small constraint violations.
void repair(std::vector<double>& v, double floor, double total) {
  double excess = 0.0;
  for (double& x : v) {
    x = std::max(x, floor);
    excess += x - floor;
  }
  const double want = total - floor * static_cast<double>(v.size());
  if (excess <= 0.0) {
    for (double& x : v) x = total / static_cast<double>(v.size());
    return;
  }
  for (double& x : v) x = floor + (x - floor) * (want / excess);
}

void validate(const Eigen::VectorXd& g, const ReshapeOptions& o) {
  if (g.size() == 0) throw std::invalid_argument("reshape: gradient is empty (need one component per parameter)");
  if (!g.allFinite()) throw std::invalid_argument("reshape: gradient has a non-finite component");
  if (!(o.total_variance > 0.0) || !std::isfinite(o.total_variance))
    throw std::invalid_argument("reshape: total variance C = " + std::to_string(o.total_variance) +
                                " must be finite and > 0");
  if (!(o.floor_variance >= 0.0))
    throw std::invalid_argument("reshape: floor = " + std::to_string(o.floor_variance) + " must be ≥ 0");
  if (o.floor_variance * static_cast<double>(g.size()) > o.total_variance * (1.0 + 1e-12))
    throw std::invalid_argument(
        "reshape: N·floor = " + std::to_string(o.floor_variance * static_cast<double>(g.size())) +
        " exceeds the total variance C = " + std::to_string(o.total_variance) + " (need floor ≤ C/N)");
  if (o.max_dims == 0) throw std::invalid_argument("reshape: max_dims (k) must be ≥ 1");
}

double solve_from(Problem& p, std::vector<double> start, double floor, const ReshapeOptions& o,
                  std::vector<double>& best, double best_value) {
  const std::size_t k = start.size();
  nlopt::opt opt(nlopt::LD_SLSQP, static_cast<unsigned>(k));
  opt.set_min_objective(objective, &p);
  opt.add_equality_constraint(sum_constraint, &p, 1e-14);
  opt.set_lower_bounds(floor);
  opt.set_upper_bounds(p.free_total);
  opt.set_ftol_rel(o.tolerance);
  opt.set_xtol_rel(o.tolerance);
  opt.set_maxeval(o.max_evaluations);
  double value = HUGE_VAL;
  try {
    opt.optimize(start, value);
  } catch (const nlopt::roundoff_limited&) {
    // SLSQP stopped at the precision limit; the point it holds is still the best it found.
  } catch (const std::runtime_error&) {
    // NLopt's generic failure leaves `start` at its last iterate; the repaired value decides.
  }
  repair(start, floor, p.free_total);
  std::vector<double> unused;
  value = objective(start, unused, &p);
  if (value < best_value) best = start;
  return std::min(value, best_value);
}

// Indices of `g`, the k largest |g_i| first.
std::vector<std::size_t> largest_first(const Eigen::VectorXd& g, std::size_t k) {
  std::vector<std::size_t> order(static_cast<std::size_t>(g.size()));
  std::iota(order.begin(), order.end(), 0);
  std::partial_sort(order.begin(), order.begin() + static_cast<long>(k), order.end(),
                    [&](std::size_t i, std::size_t j) {
                      return std::abs(g[static_cast<Eigen::Index>(i)]) > std::abs(g[static_cast<Eigen::Index>(j)]);
                    });
  return order;
}

}  // namespace

ReshapeResult reshape_variances(const Eigen::VectorXd& gradient, const ReshapeOptions& o) {
  validate(gradient, o);
  const auto n = static_cast<std::size_t>(gradient.size());
  const double c = o.total_variance;
  ReshapeResult result;
  result.variances = Eigen::VectorXd::Constant(gradient.size(), c / static_cast<double>(n));
  const double gmax = gradient.cwiseAbs().maxCoeff();
  const double floor = o.floor_variance / c;
  if (gmax == 0.0 || n == 1 || floor * static_cast<double>(n) >= 1.0 - 1e-12) {
    result.snr_before = result.snr_after = gmax == 0.0 ? 0.0 : snr::anisotropic(result.variances.cwiseSqrt(), gradient);
    return result;
  }
  result.snr_before = snr::anisotropic(result.variances.cwiseSqrt(), gradient);

  // The k largest |g_i| are optimised; the rest stay at the floor.
  const std::size_t k = std::min(o.max_dims, n);
  const std::vector<std::size_t> order = largest_first(gradient, k);
  Problem p;
  for (std::size_t i = 0; i < n; ++i) {
    const double gi = gradient[static_cast<Eigen::Index>(i)] / gmax;
    p.a_total += gi * gi;
  }
  for (std::size_t r = 0; r < n; ++r) {
    const double gi = gradient[static_cast<Eigen::Index>(order[r])] / gmax;
    if (r < k) {
      p.a_free.push_back(gi * gi);
    } else {
      p.s1_fixed += gi * gi * floor;
      p.s2_fixed += gi * gi * floor * floor;
      p.v_fixed += floor;
    }
  }
  p.free_total = 1.0 - floor * static_cast<double>(n - k);

  // Two starts (eq. 4.16 is not convex in v): the isotropic split and a split ∝ |g_i|.
  std::vector<double> best;
  double best_value = HUGE_VAL;
  std::vector<double> iso(k, p.free_total / static_cast<double>(k));
  best_value = solve_from(p, iso, floor, o, best, best_value);
  std::vector<double> prop(k);
  for (std::size_t i = 0; i < k; ++i) prop[i] = std::sqrt(p.a_free[i]);
  repair(prop, floor, p.free_total);
  best_value = solve_from(p, prop, floor, o, best, best_value);

  Eigen::VectorXd v = Eigen::VectorXd::Constant(gradient.size(), o.floor_variance);
  for (std::size_t r = 0; r < k; ++r) v[static_cast<Eigen::Index>(order[r])] = best[r] * c;
  result.evaluations = p.evaluations;
  const double after = snr::anisotropic(v.cwiseSqrt(), gradient);
  // With N > k the isotropic split is outside the restricted search; never return worse than it.
  if (after < result.snr_before) {
    result.snr_after = result.snr_before;
    return result;
  }
  result.variances = v;
  result.snr_after = after;
  result.optimised = true;
  return result;
}

}  // namespace heave::learning
