// The reshaped Gaussian's direction at the shell's fixed magnitude: z = R · s/‖s‖ with
// s_i ~ N(0, σ_i²) from the reshaped variances and R = E‖z‖ of the isotropic Gaussian with the
// same σ (thesis §4.3.1 and §4.3.2 combined).
#pragma once

#include "heave/learning/reshaped_gaussian.hpp"

namespace heave::learning {

class ReshapedShell final : public Sampler {
 public:
  ReshapedShell(std::size_t n, double sigma, double floor_fraction = 0.05, std::size_t max_dims = 20);

  std::string_view name() const override { return "reshaped-shell"; }
  std::size_t dim() const override { return gaussian_.dim(); }
  void sample(Rng& rng, Eigen::Ref<Eigen::VectorXd> z) const override;
  Eigen::VectorXd sigmas() const override { return gaussian_.sigmas(); }
  void set_gradient_estimate(const Eigen::VectorXd& gradient) override { gaussian_.set_gradient_estimate(gradient); }
  std::string save_state() const override { return gaussian_.save_state(); }
  void restore_state(const std::string& text) override { gaussian_.restore_state(text); }
  std::unique_ptr<Sampler> clone() const override { return std::make_unique<ReshapedShell>(*this); }
  double radius() const { return radius_; }

 private:
  ReshapedGaussian gaussian_;
  double radius_;
};

}  // namespace heave::learning
