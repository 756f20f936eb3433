#include "heave/learning/shell_sampler.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace heave::learning {

ShellSampler::ShellSampler(std::size_t n, double sigma, double radius) : n_(n), sigma_(sigma), radius_(radius) {
  if (n == 0) throw std::invalid_argument("ShellSampler: dimension must be ≥ 1");
  if (!(radius > 0.0) || !std::isfinite(radius))
    throw std::invalid_argument("ShellSampler: radius = " + std::to_string(radius) + " must be finite and > 0");
}

ShellSampler::ShellSampler(std::size_t n, double sigma)
    : ShellSampler(n, sigma, (n > 0 && sigma > 0.0) ? expected_gaussian_norm(n, sigma) : -1.0) {}

ShellSampler ShellSampler::with_radius(std::size_t n, double radius) {
  // The Gaussian twin has E‖z‖ = radius.
  const double sigma = (n > 0) ? radius / expected_gaussian_norm(n, 1.0) : 0.0;
  return ShellSampler(n, sigma, radius);
}

void ShellSampler::sample(Rng& rng, Eigen::Ref<Eigen::VectorXd> z) const {
  // A standard normal vector has uniform direction; redraw in the (measure-zero) case of zero.
  double norm2 = 0.0;
  do {
    for (std::size_t i = 0; i < n_; ++i) z[static_cast<Eigen::Index>(i)] = rng.normal();
    norm2 = z.squaredNorm();
  } while (norm2 == 0.0);
  z *= radius_ / std::sqrt(norm2);
}

}  // namespace heave::learning
