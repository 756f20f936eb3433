// Mean-zero Gaussian perturbations, z_i ~ N(0, σ_i²) independently (thesis eq. 4.1, §4.3.1).
#pragma once

#include "heave/learning/sampler.hpp"

namespace heave::learning {

class GaussianSampler final : public Sampler {
 public:
  GaussianSampler(std::size_t n, double sigma);             // isotropic; throws on n = 0 or σ ≤ 0
  explicit GaussianSampler(const Eigen::VectorXd& sigmas);  // per-axis; throws on σ_i < 0 or all zero

  std::string_view name() const override { return "gaussian"; }
  std::size_t dim() const override { return static_cast<std::size_t>(sigmas_.size()); }
  void sample(Rng& rng, Eigen::Ref<Eigen::VectorXd> z) const override;
  Eigen::VectorXd sigmas() const override { return sigmas_; }
  std::unique_ptr<Sampler> clone() const override { return std::make_unique<GaussianSampler>(*this); }

 private:
  Eigen::VectorXd sigmas_;
};

}  // namespace heave::learning
