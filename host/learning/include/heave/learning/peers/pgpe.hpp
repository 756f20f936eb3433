// Policy gradients with parameter-based exploration (Sehnke et al. 2010, "Parameter-exploring
// policy gradients", Neural Networks 23), symmetric sampling with reward normalisation, for a
// reward to maximise. Iteration: ε ~ N(0, diag σ²), two flaps on μ ± ε, then
//   μ_i ← μ_i + α_μ ε_i (r₊ − r₋) / (2m − r₊ − r₋)
//   σ_i ← σ_i + α_σ ((ε_i² − σ_i²) / σ_i) (r̄ − b) / (m − b),   r̄ = (r₊ + r₋)/2,
// where m is the best reward seen and b a moving-average baseline of r̄ (the paper's normalised
// form: the μ factor lies in [−1, 1] because m ≥ r₊, r₋; the σ factor is clipped to [−1, 1]).
// σ adapts per parameter and is kept within [sigma_min, sigma_max].
#pragma once

#include "heave/learning/peers/optimizer.hpp"
#include "heave/learning/random.hpp"

namespace heave::learning::peers {

struct PgpeConfig {
  double sigma0 = 0.05;         // initial σ per parameter
  double mean_rate = 0.1;       // α_μ (a step of at most α_μ |ε|)
  double sigma_rate = 0.05;     // α_σ
  double baseline_decay = 0.9;  // b ← γ b + (1 − γ) r̄
  double sigma_min = 1e-3, sigma_max = 0.5;
  std::uint64_t seed = 1;
};

class Pgpe final : public AskTellOptimizer {
 public:
  Pgpe(const Eigen::VectorXd& x0, Box box, const PgpeConfig& config);  // throws std::invalid_argument
  std::string_view name() const override { return "pgpe"; }
  Eigen::VectorXd ask() override;
  void tell(const Eigen::VectorXd& x, double reward) override;
  const Eigen::VectorXd& mean() const override { return mu_; }
  std::uint64_t iterations() const override { return iterations_; }
  const Eigen::VectorXd& sigma() const { return sigma_; }

 private:
  void update(double r_plus, double r_minus);

  PgpeConfig config_;
  Box box_;
  Eigen::VectorXd mu_, sigma_, eps_, asked_;
  Rng rng_;
  AskTellGuard guard_;
  bool plus_done_ = false;
  double r_plus_ = 0.0, best_ = 0.0, baseline_ = 0.0;
  bool has_best_ = false, has_baseline_ = false;
  std::uint64_t iterations_ = 0;
};

}  // namespace heave::learning::peers
