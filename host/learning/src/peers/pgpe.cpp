// PGPE with symmetric sampling and reward normalisation (pgpe.hpp).
#include "heave/learning/peers/pgpe.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace heave::learning::peers {

Pgpe::Pgpe(const Eigen::VectorXd& x0, Box box, const PgpeConfig& config)
    : config_(config), box_(std::move(box)), mu_(x0), eps_(x0.size()), rng_(config.seed) {
  if (x0.size() == 0) throw std::invalid_argument("pgpe: the start point is empty");
  if (!(config.sigma0 > 0.0) || !(config.mean_rate > 0.0) || !(config.sigma_rate >= 0.0))
    throw std::invalid_argument("pgpe: need sigma0 > 0, mean_rate > 0 and sigma_rate >= 0");
  if (!(config.baseline_decay >= 0.0 && config.baseline_decay < 1.0))
    throw std::invalid_argument("pgpe: baseline_decay must lie in [0, 1)");
  if (!(config.sigma_min > 0.0 && config.sigma_min <= config.sigma0 && config.sigma0 <= config.sigma_max))
    throw std::invalid_argument("pgpe: need 0 < sigma_min <= sigma0 <= sigma_max");
  box_.check(x0.size(), "pgpe");
  box_.project(mu_);
  sigma_ = Eigen::VectorXd::Constant(x0.size(), config.sigma0);
}

Eigen::VectorXd Pgpe::ask() {
  guard_.on_ask(name());
  if (!plus_done_) {
    rng_.fill_normal(eps_);
    eps_ = eps_.cwiseProduct(sigma_);
  }
  asked_ = plus_done_ ? Eigen::VectorXd(mu_ - eps_) : Eigen::VectorXd(mu_ + eps_);
  box_.project(asked_);
  return asked_;
}

void Pgpe::tell(const Eigen::VectorXd& x, double reward) {
  guard_.on_tell(name(), x, asked_, reward);
  best_ = has_best_ ? std::max(best_, reward) : reward;
  has_best_ = true;
  if (!plus_done_) {
    r_plus_ = reward;
    plus_done_ = true;
    return;
  }
  plus_done_ = false;
  update(r_plus_, reward);
}

void Pgpe::update(double r_plus, double r_minus) {
  const double r_mean = 0.5 * (r_plus + r_minus);
  if (!has_baseline_) {
    baseline_ = r_mean;  // the first pair only sets the baseline's level for the σ step
    has_baseline_ = true;
  }
  const double mean_norm = 2.0 * best_ - r_plus - r_minus;
  if (mean_norm > 1e-12) mu_ += config_.mean_rate * (r_plus - r_minus) / mean_norm * eps_;
  box_.project(mu_);
  const double sigma_norm = best_ - baseline_;
  if (sigma_norm > 1e-12) {
    const double rs = std::clamp((r_mean - baseline_) / sigma_norm, -1.0, 1.0);
    const Eigen::VectorXd s = (eps_.array().square() - sigma_.array().square()) / sigma_.array();
    sigma_ = (sigma_ + config_.sigma_rate * rs * s).cwiseMax(config_.sigma_min).cwiseMin(config_.sigma_max);
  }
  baseline_ = config_.baseline_decay * baseline_ + (1.0 - config_.baseline_decay) * r_mean;
  ++iterations_;
}

}  // namespace heave::learning::peers
