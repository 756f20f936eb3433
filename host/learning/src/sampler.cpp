#include "heave/learning/sampler.hpp"

#include <cmath>
#include <stdexcept>

namespace heave::learning {

double expected_gaussian_norm(std::size_t n, double sigma) {
  if (n == 0) throw std::invalid_argument("expected_gaussian_norm: dimension must be ≥ 1");
  const double nd = static_cast<double>(n);
  // lgamma keeps Γ((N+1)/2)/Γ(N/2) finite for large N.
  return sigma * std::sqrt(2.0) * std::exp(std::lgamma((nd + 1.0) / 2.0) - std::lgamma(nd / 2.0));
}

}  // namespace heave::learning
