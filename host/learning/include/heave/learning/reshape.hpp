// Reshaping the Gaussian (thesis §4.3.1): choose per-axis variances v_i = σ_i² that maximise the
// SNR of eq. 4.16 for a gradient estimate g, subject to Σ v_i = C and v_i ≥ floor. Solved with
// NLopt's LD_SLSQP on an analytic gradient. Only the k largest |g_i| (default 20) are optimised
// when N > k; the others get the floor (the SNR is dominated by the largest directions, §4.3.1.2).
#pragma once

#include <cstddef>

#include <Eigen/Core>

namespace heave::learning {

struct ReshapeOptions {
  double total_variance = 0.0;  // C = Σ σ_i² (required, > 0)
  double floor_variance = 0.0;  // lower bound on every σ_i² (≥ 0, N·floor ≤ C); keeps the
                                // distribution from collapsing onto one axis
  std::size_t max_dims = 20;    // k: optimise only the k largest |g_i|
  double tolerance = 1e-10;     // relative tolerance on the objective and on v
  int max_evaluations = 400;    // per SLSQP start
};

struct ReshapeResult {
  Eigen::VectorXd variances;  // σ_i², Σ = C, each ≥ floor
  double snr_before = 0.0;    // eq. 4.16 at the isotropic split C/N
  double snr_after = 0.0;     // eq. 4.16 at `variances`
  int evaluations = 0;        // objective evaluations over all starts
  bool optimised = false;     // false when there was nothing to optimise (g = 0, N = 1, or floor fixes all)
};

// Throws std::invalid_argument naming the bad input (size, non-finite g, C ≤ 0, floor < 0,
// N·floor > C, k = 0).
ReshapeResult reshape_variances(const Eigen::VectorXd& gradient, const ReshapeOptions& options);

}  // namespace heave::learning
