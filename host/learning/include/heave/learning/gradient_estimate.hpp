// Gradient estimates that drive reshaping (thesis §4.3.1.2): momentum (decaying average of past
// updates) and a robust regression of reward on perturbation over a window (Ceres).
#pragma once

#include <cstddef>
#include <deque>
#include <memory>
#include <string>

#include <Eigen/Core>

namespace heave::learning {

class GradientEstimate {
 public:
  virtual ~GradientEstimate() = default;
  // One finished trial: perturbation z, reward r, and the update it caused rescaled by the
  // inverse sampling variances, Σ⁻¹Δw (an unbiased gradient sample; see WeightPerturbation).
  virtual void observe(const Eigen::VectorXd& z, double reward, const Eigen::VectorXd& update) = 0;
  virtual bool ready() const = 0;                // enough data for a meaningful estimate
  virtual Eigen::VectorXd gradient() const = 0;  // direction of the reward's gradient (sign irrelevant)
  virtual std::string save_state() const = 0;    // exact text
  virtual void restore_state(const std::string& text) = 0;
  virtual std::unique_ptr<GradientEstimate> clone() const = 0;
};

// m ← β m + (1 − β) u for each observed update u. Ready after the first nonzero one.
class MomentumEstimate final : public GradientEstimate {
 public:
  MomentumEstimate(std::size_t n, double decay = 0.8);  // β in [0, 1)
  void observe(const Eigen::VectorXd& z, double reward, const Eigen::VectorXd& update) override;
  bool ready() const override { return updates_ > 0; }
  Eigen::VectorXd gradient() const override { return momentum_; }
  std::string save_state() const override;
  void restore_state(const std::string& text) override;
  std::unique_ptr<GradientEstimate> clone() const override { return std::make_unique<MomentumEstimate>(*this); }

 private:
  double decay_;
  Eigen::VectorXd momentum_;
  long updates_ = 0;
};

enum class RobustLoss { Huber, Cauchy, None };

struct RegressionFit {
  double intercept = 0.0;       // a
  Eigen::VectorXd gradient;     // g in r ≈ a + gᵀz
  Eigen::MatrixXd covariance;   // of g (M-estimator sandwich; least squares with no loss)
  double residual_scale = 0.0;  // effective residual sd of the fit
  std::size_t samples = 0;
};

// Robust least squares r_i ≈ a + gᵀz_i with Ceres (Huber k = 1.345 or Cauchy c = 2.385 on residuals
// divided by a MAD scale; both give ~95 % efficiency on Gaussian noise). Throws
// std::invalid_argument on size mismatch or fewer than n + 2 samples.
RegressionFit fit_linear_reward(const Eigen::MatrixXd& z_rows, const Eigen::VectorXd& rewards,
                                RobustLoss loss = RobustLoss::Huber);

// Keeps the last `window` trials and fits them. Ready once window ≥ n + 2 trials are held.
class RegressionEstimate final : public GradientEstimate {
 public:
  RegressionEstimate(std::size_t n, std::size_t window, RobustLoss loss = RobustLoss::Huber);
  void observe(const Eigen::VectorXd& z, double reward, const Eigen::VectorXd& update) override;
  bool ready() const override { return samples_.size() >= n_ + 2; }
  Eigen::VectorXd gradient() const override { return fit().gradient; }
  RegressionFit fit() const;
  std::string save_state() const override;
  void restore_state(const std::string& text) override;
  std::unique_ptr<GradientEstimate> clone() const override { return std::make_unique<RegressionEstimate>(*this); }

 private:
  std::size_t n_;
  std::size_t window_;
  RobustLoss loss_;
  std::deque<std::pair<Eigen::VectorXd, double>> samples_;
};

}  // namespace heave::learning
