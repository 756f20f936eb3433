// Augmented random search V1-t (ars.hpp).
#include "heave/learning/peers/ars.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace heave::learning::peers {

Ars::Ars(const Eigen::VectorXd& x0, Box box, const ArsConfig& config)
    : config_(config), box_(std::move(box)), theta_(x0), rng_(config.seed) {
  if (x0.size() == 0) throw std::invalid_argument("ars: the start point is empty");
  if (!(config.step > 0.0) || !(config.noise > 0.0)) throw std::invalid_argument("ars: need step > 0 and noise > 0");
  if (config.directions < 1 || config.top < 1 || config.top > config.directions)
    throw std::invalid_argument("ars: need 1 <= top <= directions");
  box_.check(x0.size(), "ars");
  box_.project(theta_);
  deltas_.resize(x0.size(), config.directions);
  r_plus_.assign(static_cast<std::size_t>(config.directions), 0.0);
  r_minus_ = r_plus_;
}

void Ars::draw_directions() {
  for (Eigen::Index k = 0; k < deltas_.cols(); ++k) rng_.fill_normal(deltas_.col(k));
}

// Flaps within an iteration: 2k is θ + ν δ_k, 2k+1 is θ − ν δ_k.
Eigen::VectorXd Ars::ask() {
  guard_.on_ask(name());
  if (next_ == 0) draw_directions();
  const Eigen::Index k = next_ / 2;
  const double sign = next_ % 2 == 0 ? 1.0 : -1.0;
  asked_ = theta_ + sign * config_.noise * deltas_.col(k);
  box_.project(asked_);
  return asked_;
}

void Ars::tell(const Eigen::VectorXd& x, double reward) {
  guard_.on_tell(name(), x, asked_, reward);
  const auto k = static_cast<std::size_t>(next_ / 2);
  (next_ % 2 == 0 ? r_plus_ : r_minus_)[k] = reward;
  if (++next_ == 2 * config_.directions) {
    next_ = 0;
    update();
  }
}

void Ars::update() {
  const auto n = static_cast<std::size_t>(config_.directions);
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return std::max(r_plus_[a], r_minus_[a]) > std::max(r_plus_[b], r_minus_[b]);
  });
  const auto b = static_cast<std::size_t>(config_.top);
  double sum = 0.0, sum2 = 0.0;
  for (std::size_t i = 0; i < b; ++i) {
    for (double r : {r_plus_[order[i]], r_minus_[order[i]]}) {
      sum += r;
      sum2 += r * r;
    }
  }
  const double m = sum / (2.0 * static_cast<double>(b));
  const double sigma_r = std::sqrt(std::max(0.0, sum2 / (2.0 * static_cast<double>(b)) - m * m));
  ++iterations_;
  if (!(sigma_r > 1e-12)) return;  // all rewards equal: no direction to prefer
  Eigen::VectorXd step = Eigen::VectorXd::Zero(theta_.size());
  for (std::size_t i = 0; i < b; ++i) {
    const std::size_t k = order[i];
    step += (r_plus_[k] - r_minus_[k]) * deltas_.col(static_cast<Eigen::Index>(k));
  }
  theta_ += config_.step / (static_cast<double>(b) * sigma_r) * step;
  box_.project(theta_);
}

}  // namespace heave::learning::peers
