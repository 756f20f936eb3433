#include "heave/learning/gaussian_sampler.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace heave::learning {

GaussianSampler::GaussianSampler(std::size_t n, double sigma) {
  if (n == 0) throw std::invalid_argument("GaussianSampler: dimension must be ≥ 1");
  if (!(sigma > 0.0) || !std::isfinite(sigma))
    throw std::invalid_argument("GaussianSampler: sigma = " + std::to_string(sigma) + " must be finite and > 0");
  sigmas_ = Eigen::VectorXd::Constant(static_cast<Eigen::Index>(n), sigma);
}

GaussianSampler::GaussianSampler(const Eigen::VectorXd& sigmas) : sigmas_(sigmas) {
  if (sigmas.size() == 0) throw std::invalid_argument("GaussianSampler: sigma vector is empty (need one per axis)");
  for (Eigen::Index i = 0; i < sigmas.size(); ++i) {
    if (!(sigmas[i] >= 0.0) || !std::isfinite(sigmas[i]))
      throw std::invalid_argument("GaussianSampler: sigma[" + std::to_string(i) + "] = " + std::to_string(sigmas[i]) +
                                  " must be finite and ≥ 0");
  }
  if (sigmas.maxCoeff() <= 0.0) throw std::invalid_argument("GaussianSampler: all sigmas are zero (need one > 0)");
}

void GaussianSampler::sample(Rng& rng, Eigen::Ref<Eigen::VectorXd> z) const {
  for (Eigen::Index i = 0; i < sigmas_.size(); ++i) z[i] = sigmas_[i] * rng.normal();
}

}  // namespace heave::learning
