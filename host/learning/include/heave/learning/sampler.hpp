// Perturbation samplers for weight perturbation (thesis ch. 4). One interface, one file each:
// GaussianSampler (isotropic or per-axis σ), ShellSampler (uniform direction, fixed radius),
// ReshapedGaussian (σ_i² maximising eq. 4.16 for a gradient estimate), ReshapedShell (the
// reshaped Gaussian's direction at the shell radius).
#pragma once

#include <cstddef>
#include <iosfwd>
#include <memory>
#include <string>
#include <string_view>

#include <Eigen/Core>

#include "heave/learning/random.hpp"

namespace heave::learning {

class Sampler {
 public:
  virtual ~Sampler() = default;
  virtual std::string_view name() const = 0;
  virtual std::size_t dim() const = 0;

  // Draws one perturbation z (size dim()). Does not allocate.
  virtual void sample(Rng& rng, Eigen::Ref<Eigen::VectorXd> z) const = 0;

  // Per-axis standard deviations of the Gaussian behind this sampler (the shell's Gaussian twin).
  virtual Eigen::VectorXd sigmas() const = 0;

  // A new estimate of the gradient of the objective (sign irrelevant). Reshaping samplers re-solve
  // their variances from it; the others ignore it. Throws std::invalid_argument on a wrong size.
  virtual void set_gradient_estimate(const Eigen::VectorXd& /*gradient*/) {}

  // Exact text form of the mutable state (reshaped variances); configuration is not included.
  virtual std::string save_state() const { return {}; }
  virtual void restore_state(const std::string& /*text*/) {}

  virtual std::unique_ptr<Sampler> clone() const = 0;
};

// E‖z‖ for z ~ N(0, σ² I_N): σ √2 Γ((N+1)/2) / Γ(N/2) (the shell radius of the thesis, §4.3.2.1).
double expected_gaussian_norm(std::size_t n, double sigma);

}  // namespace heave::learning
