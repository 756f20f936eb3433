#include "heave/learning/reshaped_shell.hpp"

#include <cmath>

namespace heave::learning {

ReshapedShell::ReshapedShell(std::size_t n, double sigma, double floor_fraction, std::size_t max_dims)
    : gaussian_(n, sigma, floor_fraction, max_dims), radius_(expected_gaussian_norm(n, sigma)) {}

void ReshapedShell::sample(Rng& rng, Eigen::Ref<Eigen::VectorXd> z) const {
  double norm2 = 0.0;
  do {
    gaussian_.sample(rng, z);
    norm2 = z.squaredNorm();
  } while (norm2 == 0.0);
  z *= radius_ / std::sqrt(norm2);
}

}  // namespace heave::learning
