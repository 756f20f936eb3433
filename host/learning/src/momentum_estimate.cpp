#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

#include "heave/learning/gradient_estimate.hpp"
#include "heave/learning/random.hpp"

namespace heave::learning {

MomentumEstimate::MomentumEstimate(std::size_t n, double decay)
    : decay_(decay), momentum_(Eigen::VectorXd::Zero(static_cast<Eigen::Index>(n))) {
  if (n == 0) throw std::invalid_argument("MomentumEstimate: dimension must be ≥ 1");
  if (!(decay >= 0.0 && decay < 1.0))
    throw std::invalid_argument("MomentumEstimate: decay = " + std::to_string(decay) + " must be in [0, 1)");
}

void MomentumEstimate::observe(const Eigen::VectorXd& /*z*/, double /*reward*/, const Eigen::VectorXd& update) {
  if (update.size() != momentum_.size())
    throw std::invalid_argument("MomentumEstimate: update has " + std::to_string(update.size()) +
                                " components, expected " + std::to_string(momentum_.size()));
  if (!update.allFinite() || update.squaredNorm() == 0.0) return;  // no information in this trial
  // The first update seeds the average so the estimate is not biased towards zero.
  if (updates_ == 0) {
    momentum_ = update;
  } else {
    momentum_ = decay_ * momentum_ + (1.0 - decay_) * update;  // in place: no allocation per trial
  }
  ++updates_;
}

std::string MomentumEstimate::save_state() const {
  std::ostringstream os;
  os << updates_ << ' ' << momentum_.size();
  for (Eigen::Index i = 0; i < momentum_.size(); ++i) os << ' ' << hex_double(momentum_[i]);
  return os.str();
}

void MomentumEstimate::restore_state(const std::string& text) {
  std::istringstream is(text);
  Eigen::Index n = 0;
  if (!(is >> updates_ >> n) || n != momentum_.size())
    throw std::invalid_argument("MomentumEstimate::restore_state: expected " + std::to_string(momentum_.size()) +
                                " components in '" + text.substr(0, 32) + "'");
  for (Eigen::Index i = 0; i < n; ++i) {
    std::string tok;
    is >> tok;
    momentum_[i] = parse_hex_double(tok, "MomentumEstimate component " + std::to_string(i));
  }
}

}  // namespace heave::learning
