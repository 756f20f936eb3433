// The signal-to-noise ratio of a policy-gradient update (thesis §4.2, eqs. 4.4/4.5):
// SNR = E‖Δw_∥‖² / E‖Δw_⊥‖², ∥ and ⊥ relative to the true gradient J_w. Closed forms for weight
// perturbation, and a Monte Carlo estimator so each closed form is checked by sampling.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>

#include <Eigen/Core>

#include "heave/learning/sampler.hpp"

namespace heave::learning::snr {

// Eq. 4.11: isotropic Gaussian, deterministic cost, linearised: 3 / (N − 1).
double gaussian(std::size_t n);

// Eq. 4.14: with additive noise, φ = ((J − b)² + σ_v²) / (σ² ‖J_w‖²): (φ + 3) / ((N − 1)(φ + 1)).
double gaussian_noisy(std::size_t n, double phi);

// Eq. 4.15: a random walk (update uncorrelated with the cost): 1 / (N − 1).
double random_walk(std::size_t n);

// Eq. 4.16: per-axis σ_i, deterministic cost, linearised. Depends only on the directions.
double anisotropic(const Eigen::VectorXd& sigmas, const Eigen::VectorXd& gradient);

// Eq. A.24, derived again from appendix A.2 (the OCR'd derivation is garbled). With
// Δw = −η (J_wᵀz + ξ) z, ξ independent of z, E[ξ²] = ψ = (J(w) − b(w))² + σ_ζ², z ~ N(0, σ² I):
//   E‖Δw_∥‖² = η² (3σ⁴‖J_w‖² + ψσ²),   E‖Δw‖² = η² ((N + 2)σ⁴‖J_w‖² + Nψσ²),
//   E‖Δw_⊥‖² = η² (N − 1)(σ⁴‖J_w‖² + ψσ²),  so SNR = (χ + 3) / ((N − 1)(χ + 1)),
// χ = ψ / (σ² ‖J_w‖²). It equals eq. 4.14 (χ = φ); this form takes the physical quantities.
double appendix_a24(std::size_t n, double baseline_error, double noise_sd, double sigma, double gradient_norm);

// Eqs. 4.16 and A.24 together (derived the same way, per-axis σ_i and additive noise ψ):
// SNR = (3S₁² + ψS₁) / (G(2S₂ + S₁V + ψV) − 3S₁² − ψS₁), with a_i = J_i², v_i = σ_i²,
// G = Σa_i, S₁ = Σa_i v_i, S₂ = Σa_i v_i², V = Σv_i.
double anisotropic_noisy(const Eigen::VectorXd& sigmas, const Eigen::VectorXd& gradient, double psi);

using Cost = std::function<double(const Eigen::VectorXd&)>;

struct MonteCarloOptions {
  std::size_t samples = 100000;
  double noise_sd = 0.0;  // σ_v of additive Gaussian noise on each cost evaluation
  std::uint64_t seed = 1;
  bool baseline_is_cost = true;  // b = J(w) (the episodic baseline); else b = `baseline`
  double baseline = 0.0;
};

struct MonteCarloResult {
  double snr = 0.0;
  double standard_error = 0.0;  // delta-method SE of the ratio
  double signal_power = 0.0;    // mean ‖Δw_∥‖² (η = 1)
  double noise_power = 0.0;     // mean ‖Δw_⊥‖²
  std::size_t samples = 0;
};

// Δw = −(J(w + z) + v − b) z for z from `sampler`, projected on the true gradient `gradient`.
// Throws std::invalid_argument on size mismatch, zero gradient or samples < 2.
MonteCarloResult monte_carlo(const Cost& cost, const Eigen::VectorXd& w, const Eigen::VectorXd& gradient,
                             const Sampler& sampler, const MonteCarloOptions& options);

}  // namespace heave::learning::snr
