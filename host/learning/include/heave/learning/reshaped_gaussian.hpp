// Gaussian perturbations with per-axis variances re-solved from each gradient estimate
// (reshape_variances, eq. 4.16). Until the first estimate arrives it samples isotropically with
// the same total variance C = N σ². The learner decides when estimates start to arrive (warm-up).
#pragma once

#include "heave/learning/reshape.hpp"
#include "heave/learning/sampler.hpp"

namespace heave::learning {

class ReshapedGaussian final : public Sampler {
 public:
  // C = n σ² (the matching isotropic Gaussian's trace); floor = floor_fraction · C / n.
  ReshapedGaussian(std::size_t n, double sigma, double floor_fraction = 0.05, std::size_t max_dims = 20);

  std::string_view name() const override { return "reshaped"; }
  std::size_t dim() const override { return static_cast<std::size_t>(variances_.size()); }
  void sample(Rng& rng, Eigen::Ref<Eigen::VectorXd> z) const override;
  Eigen::VectorXd sigmas() const override { return variances_.cwiseSqrt(); }
  void set_gradient_estimate(const Eigen::VectorXd& gradient) override;
  std::string save_state() const override;
  void restore_state(const std::string& text) override;
  std::unique_ptr<Sampler> clone() const override { return std::make_unique<ReshapedGaussian>(*this); }

  const ReshapeOptions& options() const { return options_; }
  const ReshapeResult& last_result() const { return last_; }

 private:
  ReshapeOptions options_;
  Eigen::VectorXd variances_;
  ReshapeResult last_;
};

}  // namespace heave::learning
