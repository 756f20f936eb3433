// Shell perturbations (thesis §4.3.2): direction uniform on the sphere, fixed magnitude. By
// default the radius is E‖z‖ of the isotropic Gaussian with the same σ,
// σ √2 Γ((N+1)/2)/Γ(N/2), which is what the thesis ran on the flapping plate.
#pragma once

#include "heave/learning/sampler.hpp"

namespace heave::learning {

class ShellSampler final : public Sampler {
 public:
  ShellSampler(std::size_t n, double sigma);  // radius = expected_gaussian_norm(n, σ)
  static ShellSampler with_radius(std::size_t n, double radius);

  std::string_view name() const override { return "shell"; }
  std::size_t dim() const override { return n_; }
  void sample(Rng& rng, Eigen::Ref<Eigen::VectorXd> z) const override;
  Eigen::VectorXd sigmas() const override { return Eigen::VectorXd::Constant(static_cast<Eigen::Index>(n_), sigma_); }
  double radius() const { return radius_; }
  std::unique_ptr<Sampler> clone() const override { return std::make_unique<ShellSampler>(*this); }

 private:
  ShellSampler(std::size_t n, double sigma, double radius);
  std::size_t n_;
  double sigma_;
  double radius_;
};

}  // namespace heave::learning
